#include "gaze_daemon.h"

#include "display_gaze.h"

#include <stdexcept>

#ifdef FOVEA_VIEW_HAVE_LIBFOVEA
#include <fovea/fovea.h>

#include <cmath>
#include <string>
#include <time.h>

namespace fovea::render {

namespace {

// Mean of the valid eyes of a sample; false when neither eye has gaze.
bool cyclopean(const fovea_gaze_sample& s, glm::vec2& out) {
    glm::vec2 sum(0);
    int n = 0;
    for (const auto& e : s.eye)
        if (e.valid & FOVEA_EYE_GAZE) {
            sum += glm::vec2(e.x_norm, e.y_norm);
            ++n;
        }
    if (n) out = sum / static_cast<float>(n);
    return n > 0;
}

// Mean pupil diameter of the eyes that report one; -1 when none does.
float mean_pupil(const fovea_gaze_sample& s) {
    float sum = 0;
    int n = 0;
    for (const auto& e : s.eye)
        if ((e.valid & FOVEA_EYE_PUPIL) && std::isfinite(e.pupil_mm) && e.pupil_mm > 0) {
            sum += e.pupil_mm;
            ++n;
        }
    return n ? sum / static_cast<float>(n) : -1.0f;
}

int64_t mono_ns() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return int64_t(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

class DaemonGaze final : public GazeSource {
public:
    explicit DaemonGaze(const DaemonGazeOptions& o) : opt_(o) {
        try {
            open();
        } catch (...) {
            close();
            throw;
        }
    }
    ~DaemonGaze() override { close(); }
    DaemonGaze(const DaemonGaze&) = delete;
    DaemonGaze& operator=(const DaemonGaze&) = delete;

    void open() {
        check(fovea_open(&client_, opt_.runtime_dir.empty() ? nullptr : opt_.runtime_dir.c_str()), "fovea_open");
        check(fovea_subscribe(client_, FOVEA_STREAM_GAZE_FILTERED), "fovea_subscribe(gaze.filtered)");
        fovea_subscribe(client_, FOVEA_STREAM_EVENTS);  // optional: older daemons may lack them
        fovea_subscribe(client_, FOVEA_STREAM_METRICS);
        fovea_subscribe(client_, FOVEA_STREAM_GAZE_3D); // vergence depth for the observer view
        check(fovea_reader_open(client_, FOVEA_STREAM_GAZE, &raw_), "fovea_reader_open(gaze)");
        check(fovea_reader_open(client_, FOVEA_STREAM_GAZE_FILTERED, &filt_), "fovea_reader_open(gaze.filtered)");
        if (fovea_reader_open(client_, FOVEA_STREAM_EVENTS, &events_) != FOVEA_OK) events_ = nullptr;
        if (fovea_reader_open(client_, FOVEA_STREAM_METRICS, &metrics_) != FOVEA_OK) metrics_ = nullptr;
        if (fovea_reader_open(client_, FOVEA_STREAM_GAZE_3D, &g3d_) != FOVEA_OK) g3d_ = nullptr;
        if (opt_.predict_ms > 0 || opt_.log) open_stream("gaze.predicted", pred_);
        if (opt_.log) open_stream(opt_.truth_stream.c_str(), truth_);
    }
    // A 1.1 stream by name, subscribed (it is computed only while needed).
    void open_stream(const char* name, fovea_reader*& r) {
        uint32_t id = 0;
        check(fovea_stream_find(client_, name, &id), (std::string("fovea_stream_find(") + name + ")").c_str());
        check(fovea_subscribe(client_, id), (std::string("fovea_subscribe(") + name + ")").c_str());
        check(fovea_reader_open(client_, id, &r), (std::string("fovea_reader_open(") + name + ")").c_str());
    }
    // The gaze at this frame's scan-out, and what the error log needs.
    void poll_display(GazeState& g, const fovea_gaze_sample& raw, bool have_raw) {
        const int64_t now = mono_ns();
        DisplayFrame f;
        f.poll_ns = now;
        f.filtered = g.filtered;
        f.raw = g.raw;
        f.have_pred = pred_ && fovea_latest(pred_, &f.pred, sizeof f.pred) == FOVEA_OK;
        g.display_predicted = false;
        fovea_gaze_estimate e{};
        if (opt_.predict_ms > 0 && f.have_pred &&
            fovea_predict_gaze(&f.pred, now + int64_t(std::llround(opt_.predict_ms * 1e6)), &e) == FOVEA_OK && e.valid) {
            g.display = {e.x_norm, e.y_norm};
            g.display_predicted = true;
        }
        if (!opt_.log) return;
        if (have_raw) opt_.log->add_clock_pair(raw.h.t_host_ns, raw.h.t_device_ns);
        if (g.valid) opt_.log->add_frame(f);
        fovea_gaze_sample ts[64];
        size_t n = 0;
        uint64_t lost = 0;
        while (fovea_read_new(truth_, ts, sizeof ts, &n, &lost) == FOVEA_OK && n > 0) {
            for (size_t i = 0; i < n; ++i) {
                glm::vec2 p;
                if (cyclopean(ts[i], p)) opt_.log->add_truth({ts[i].h.t_device_ns, p});
            }
            if (n < 64) break;
        }
    }
    void close() {
        for (fovea_reader* r : {raw_, filt_, events_, metrics_, g3d_, pred_, truth_})
            if (r) fovea_reader_close(r);
        raw_ = filt_ = events_ = metrics_ = g3d_ = pred_ = truth_ = nullptr;
        if (client_) fovea_close(client_);
        client_ = nullptr;
    }

    GazeState poll(double t) override {
        fovea_gaze_sample s{};
        if (fovea_latest(filt_, &s, sizeof s) == FOVEA_OK && cyclopean(s, state_.filtered)) state_.valid = true;
        const bool have_raw = fovea_latest(raw_, &s, sizeof s) == FOVEA_OK;
        if (have_raw) {
            cyclopean(s, state_.raw);
            state_.pupil_mm = mean_pupil(s);
        }
        if (pred_) poll_display(state_, s, have_raw);
        fovea_gaze3d g3{};
        if (g3d_ && fovea_latest(g3d_, &g3, sizeof g3) == FOVEA_OK)
            state_.vergence_m = (g3.h.flags & FOVEA_G3D_VALID) && std::isfinite(g3.depth_m) ? g3.depth_m : -1.0f;
        if (events_) {
            fovea_event ev[32];
            size_t n = 0;
            uint64_t lost = 0;
            while (fovea_read_new(events_, ev, sizeof ev, &n, &lost) == FOVEA_OK && n > 0) {
                state_.events_known = true;
                for (size_t i = 0; i < n; ++i) {
                    if (ev[i].phase == FOVEA_PHASE_ONSET) state_.event_type = ev[i].event_type;
                    if (ev[i].event_type == FOVEA_EVENT_SACCADE) {
                        state_.in_saccade = ev[i].phase == FOVEA_PHASE_ONSET;
                        if (state_.in_saccade) saccade_since_ = t;
                    } else if (ev[i].event_type == FOVEA_EVENT_FIXATION && ev[i].phase == FOVEA_PHASE_ONSET) {
                        state_.in_saccade = false;
                    }
                }
                if (n < 32) break;
            }
        }
        // A lost saccade offset must not freeze focus for good: saccades last
        // well under kMaxSaccadeS.
        if (state_.in_saccade && t - saccade_since_ > kMaxSaccadeS) {
            state_.in_saccade = false;
            state_.event_type = 0; // unknown until the next onset
        }
        fovea_metrics m{};
        if (metrics_ && fovea_latest(metrics_, &m, sizeof m) == FOVEA_OK && (m.valid & FOVEA_MET_CONCENTRATION))
            state_.concentration = m.concentration;
        return state_;
    }
    std::string describe() const override { return "daemon"; }

private:
    static void check(int rc, const char* what) {
        if (rc != FOVEA_OK)
            throw std::runtime_error(std::string(what) + " failed: " + fovea_result_name(rc) + ": " +
                                     fovea_last_error());
    }
    fovea_client* client_ = nullptr;
    DaemonGazeOptions opt_;
    fovea_reader *raw_ = nullptr, *filt_ = nullptr, *events_ = nullptr, *metrics_ = nullptr, *g3d_ = nullptr;
    fovea_reader *pred_ = nullptr, *truth_ = nullptr;
    GazeState state_;
    double saccade_since_ = 0;
    static constexpr double kMaxSaccadeS = 0.3;
};

} // namespace

std::unique_ptr<GazeSource> make_daemon_gaze_source(const DaemonGazeOptions& o) {
    return std::make_unique<DaemonGaze>(o);
}

} // namespace fovea::render

#else

namespace fovea::render {

std::unique_ptr<GazeSource> make_daemon_gaze_source(const DaemonGazeOptions&) {
    throw std::runtime_error("--gaze daemon: fovea-view was built without libfovea (fovea::client)");
}

} // namespace fovea::render

#endif

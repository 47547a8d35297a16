#include "xdf_replay.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "adaptor_util.h"
#include "config_error.h"
#include "foundation/clock.h"
#include "xdf_replay/codec.h"

namespace fovea {
namespace {

struct ReplayOptions {
    std::string path;
    double speed = 1; // 0: as fast as possible
    bool loop = false;
    bool paused = false; // wait for the text command "play" (control: {"cmd":"device","name":..,"send":"play"})
};

ReplayOptions parse(const DeviceConfig& cfg) {
    const toml::table& t = *cfg.table;
    const std::string& f = cfg.source;
    reject_unknown_keys(t, f, {"name", "driver", "path", "speed", "loop", "paused"}, "an xdf_replay [[device]]");
    ReplayOptions o;
    o.path = get_or<std::string>(t, f, "path", "");
    if (o.path.empty()) config_fail(f, t.get("path"), "path", "the recording to replay (an .xdf file)");
    if (o.path[0] != '/' && f.find('/') != std::string::npos) o.path = f.substr(0, f.rfind('/') + 1) + o.path;
    o.speed = get_or<double>(t, f, "speed", 1.0, 0.0, 1000.0);
    o.loop = get_or<bool>(t, f, "loop", false);
    o.paused = get_or<bool>(t, f, "paused", false);
    return o;
}

class XdfReplay final : public Adaptor {
public:
    XdfReplay(const DeviceConfig& cfg, ReplayOptions o, std::unique_ptr<replay::ReplayReader> r)
        : cfg_(cfg), o_(std::move(o)), r_(std::move(r)) {}

    Capabilities capabilities() const override {
        Capabilities c;
        if (r_->gaze_count() > 0) {
            c.roles.bits |= kRoleEye;
            c.flags |= FOVEA_CAP_GAZE | FOVEA_CAP_BINOCULAR | FOVEA_CAP_PUPIL | FOVEA_CAP_RAW_MEASURE |
                       FOVEA_CAP_DEVICE_TIME;
        }
        if (r_->head_count() > 0) {
            c.roles.bits |= kRoleHead;
            c.flags |= FOVEA_CAP_HEAD_POSE;
        }
        c.nominal_rate_hz = rate();
        c.model = "XDF replay of " + o_.path;
        c.text_commands = true; // "play" starts a paused replay
        return c;
    }

    void open() override {}
    void close() noexcept override {}

    // Each record keeps the recording's spacing: t_host_ns = start + (t - t0),
    // so the derived streams come out the same at every speed; at N× it is
    // sent when the wall clock reaches start + (t - t0) / N.
    void run(SampleSink& sink, const std::atomic<bool>& stop) override {
        if (o_.paused && !wait_for_play(sink, stop)) return;
        sink.status(FOVEA_DEV_STREAMING, 0, "replaying");
        try {
            play(sink, stop);
        } catch (const std::runtime_error& e) { // the file could not be read on
            throw DeviceError(e.what());
        }
        if (stop.load()) return;
        sink.status(FOVEA_DEV_STOPPED, 0, "replay finished");
        while (!stop.load()) sleep_for_ns(50'000'000); // done: the device loop must not reopen it
    }

private:
    void play(SampleSink& sink, const std::atomic<bool>& stop) {
        for (bool again = false;; again = true) {
            if (again) r_->rewind(); // the first pass plays what the reader queued when it opened
            const int64_t start = mono_ns();
            replay::Timeline tl; // t - t0, checked: a wild stamp in the file cannot overflow it
            replay::ReplayRecord r;
            bool have = r_->next(r);
            while (have && !stop.load(std::memory_order_relaxed)) {
                const int64_t off = tl.offset(r.t_host_ns());
                if (o_.speed > 0) { // |off| <= 2^62 and start is an uptime: the sums stay in range
                    const int64_t due = start + int64_t(std::clamp(double(off) / o_.speed, -4e18, 4e18));
                    if (due - mono_ns() > 50'000'000) { // a long pause in the recording: keep noticing stop
                        sleep_until_ns(mono_ns() + 50'000'000);
                        continue;
                    }
                    sleep_until_ns(due);
                }
                if (r.is_gaze) {
                    r.gaze.h.device_id = cfg_.device_id;
                    r.gaze.h.t_host_ns = start + off;
                    sink.gaze(r.gaze);
                } else {
                    r.head.h.device_id = cfg_.device_id;
                    r.head.h.t_host_ns = start + off;
                    sink.head_pose(r.head);
                }
                have = r_->next(r);
            }
            report(sink, tl);
            if (!o_.loop || stop.load()) return;
        }
    }

    // What a pass found odd in the file, once per pass, naming the file.
    void report(SampleSink& sink, const replay::Timeline& tl) {
        std::string m;
        if (r_->late() > 0)
            m += fmt::format("; {} records came more than 2 s of recorded time late in the file and were played "
                             "when read", r_->late());
        if (r_->early() > 0)
            m += fmt::format("; {} records played before 2 s of recorded time lay ahead ({} records queued: the "
                             "times do not advance)", r_->early(), replay::kMaxQueued);
        if (tl.jumps() > 0)
            m += fmt::format("; {} time stamps jumped by more than a day and were closed up (damaged?)", tl.jumps());
        if (m.empty()) return;
        m = r_->path() + m;
        sink.device_message(m);
        sink.status(FOVEA_DEV_STREAMING, 0, m);
    }

    bool wait_for_play(SampleSink& sink, const std::atomic<bool>& stop) {
        sink.status(FOVEA_DEV_STREAMING, 0, "paused: send \"play\"");
        DeviceCommand c;
        while (!stop.load()) {
            while (sink.next_command(c)) {
                if (c.op == DeviceCommand::Text && std::string_view(c.text) == "play") return true;
                sink.device_message("unknown command (this replay takes \"play\")");
            }
            sleep_for_ns(5'000'000);
        }
        return false;
    }

    // From the file's time stamps (the recorder's are t_host_ns in seconds).
    double rate() const {
        const xdf::StreamOutline* g = r_->outline().find("gaze");
        if (!g || g->samples < 2 || g->t_max <= g->t_min) return 0;
        return double(g->samples - 1) / (g->t_max - g->t_min);
    }

    DeviceConfig cfg_;
    ReplayOptions o_;
    std::unique_ptr<replay::ReplayReader> r_;
};

} // namespace

std::unique_ptr<Adaptor> make_xdf_replay(const DeviceConfig& cfg) {
    ReplayOptions o = parse(cfg);
    std::unique_ptr<replay::ReplayReader> r;
    try {
        r = std::make_unique<replay::ReplayReader>(o.path);
    } catch (const std::exception& e) {
        config_fail(cfg.source, cfg.table->get("path"), "path", e.what());
    }
    return std::make_unique<XdfReplay>(cfg, std::move(o), std::move(r));
}

} // namespace fovea

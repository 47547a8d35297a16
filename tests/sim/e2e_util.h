// Helpers for the emulator end-to-end tests: unique pty links, ground truth
// readers, and an adaptor running on its own thread the way fovead's device
// thread runs it (open/run/retry).
#pragma once

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include <fmt/format.h>

#include "config_error.h"
#include "harness.h"
#include "foundation/clock.h"

namespace fovea::test {

inline std::string unique_path(const std::string& tag) {
    static std::atomic<int> n{0};
    return "/tmp/fovea-e2e-" + std::to_string(getpid()) + "-" + tag + "-" + std::to_string(n++);
}

inline std::vector<nlohmann::json> read_jsonl(const std::string& path) {
    std::vector<nlohmann::json> v;
    std::ifstream f(path);
    for (std::string l; std::getline(f, l);)
        if (!l.empty()) v.push_back(nlohmann::json::parse(l));
    return v;
}

// How published ISCAN samples match the emulator's ground truth.
struct TruthMatch {
    size_t matched = 0, blinks = 0;
    size_t first = SIZE_MAX, last = 0; // truth indices of the first and last match
    size_t first_skipped = SIZE_MAX;   // the first truth record after `first` that no sample matched
    std::string unmatched;             // the first sample that matched no truth record ("" if none)
};

// Every published sample must equal a truth record, in order, each record at
// most once: both eyes' x, y and pupil, BLINK where the eye was closed (drops
// and resyncs may skip records, never invent, repeat, swap or corrupt one).
// Stops at the first sample that matches none.
inline TruthMatch match_iscan_truth(const std::vector<fovea_gaze_sample>& got, const std::vector<nlohmann::json>& truth) {
    TruthMatch m;
    auto eye_ok = [](const nlohmann::json& te, const fovea_eye& ge) {
        if (!te["open"].get<bool>()) return ge.valid == FOVEA_EYE_BLINK;
        return (ge.valid & FOVEA_EYE_GAZE) &&
               // quantised to whole units (truth is printed to 1e-3)
               std::abs(ge.x_px - te["x_px"].get<double>()) <= 0.501 &&
               std::abs(ge.y_px - te["y_px"].get<double>()) <= 0.501 &&
               std::abs(ge.pupil_mm - te["pupil_mm"].get<double>()) <= 0.0501;
    };
    size_t ti = 0;
    for (const auto& s : got) {
        while (ti < truth.size() && !(eye_ok(truth[ti]["left"], s.eye[0]) && eye_ok(truth[ti]["right"], s.eye[1]))) ++ti;
        if (ti == truth.size()) {
            m.unmatched = sim::gaze_json(s);
            return m;
        }
        if (m.matched && ti > m.last + 1 && m.first_skipped == SIZE_MAX) m.first_skipped = m.last + 1;
        ++m.matched;
        if (!truth[ti]["left"]["open"].get<bool>()) ++m.blinks;
        m.first = std::min(m.first, ti);
        m.last = ti++;
    }
    return m;
}

// An adaptor on a thread, collecting what it publishes.
struct Running {
    std::unique_ptr<Adaptor> a;
    sim::JsonSink sink;
    std::atomic<bool> stop{false};
    std::atomic<int> lost{0};
    std::mutex m;
    std::vector<fovea_gaze_sample> gaze;
    std::vector<fovea_head_pose> poses;
    std::thread th;

    // configure sets more of the sink's callbacks before the thread starts
    // (set later, they race with the device thread's reads of them).
    explicit Running(std::unique_ptr<Adaptor> ad, const std::function<void(sim::JsonSink&)>& configure = {})
        : a(std::move(ad)) {
        sink.record_lines = true;
        sink.on_gaze = [this](const fovea_gaze_sample& s) {
            std::lock_guard<std::mutex> l(m);
            gaze.push_back(s);
        };
        sink.on_pose = [this](const fovea_head_pose& p) {
            std::lock_guard<std::mutex> l(m);
            poses.push_back(p);
        };
        if (configure) configure(sink);
        th = std::thread([this] { lost = sim::run_with_retry(*a, sink, stop); });
    }
    ~Running() { finish(); }
    // Until n gaze samples arrived or timeout_ms passed (after the device
    // stopped sending: what is still in flight is not lost).
    bool wait_for_gaze(size_t n, int timeout_ms) {
        for (int waited = 0;; waited += 10) {
            {
                std::lock_guard<std::mutex> l(m);
                if (gaze.size() >= n) return true;
            }
            if (waited >= timeout_ms) return false;
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
    }
    void finish() {
        stop = true;
        if (th.joinable()) th.join();
    }
    size_t lost_events() const {
        size_t n = 0;
        for (auto& l : sink.lines()) n += l.find("\"lost\"") != std::string::npos;
        return n;
    }
    bool has_status(const std::string& needle) const {
        for (auto& l : sink.lines())
            if (l.find("\"status\"") != std::string::npos && l.find(needle) != std::string::npos) return true;
        return false;
    }
};

// Runs f on a thread with its own stop flag (an emulator or replayer).
struct Background {
    std::atomic<bool> stop{false};
    std::thread th;
    template <typename F>
    explicit Background(F f) : th([this, f]() mutable { f(stop); }) {}
    ~Background() { finish(); }
    void finish() {
        stop = true;
        if (th.joinable()) th.join();
    }
};

inline void sleep_ms(int ms) { sleep_for_ns(int64_t(ms) * 1000000); }

} // namespace fovea::test

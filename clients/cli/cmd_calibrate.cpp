// fovea calibrate | fovea validate: runs the target sequence against the
// daemon. Each target is announced on stdout (for whatever shows it to the
// observer: a renderer, an operator's screen), held for --dwell-ms, and its
// window after --settle-ms is sent to the daemon, which takes the samples from
// its own gaze ring. Then the daemon fits (and applies) or validates.
#include <time.h>

#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "fovea/fovea.hpp"
#include "fovea_os.h"
#include "options.h"

namespace fovea::cli {

namespace {

using nlohmann::json;

// Target layouts in normalised screen units, 20 % margins.
std::vector<std::pair<double, double>> layout(int points) {
    std::vector<std::pair<double, double>> t;
    const double g[3] = {0.2, 0.5, 0.8};
    if (points == 5) return {{0.5, 0.5}, {0.2, 0.2}, {0.8, 0.2}, {0.2, 0.8}, {0.8, 0.8}};
    for (int i = 0; i < 9; ++i) t.push_back({g[i % 3], g[i / 3]});
    if (points == 13)
        for (double y : {0.35, 0.65})
            for (double x : {0.35, 0.65}) t.push_back({x, y});
    return t;
}

json request(Client& c, const json& req) { return json::parse(c.control(req.dump())); }

int run(const Args& a, bool calibration) {
    Options o(a);
    const char* cmd = calibration ? "calibrate" : "validate";
    try {
        Client c(o.runtime_dir());
        if (calibration && o.flag("--clear")) {
            request(c, {{"cmd", cmd}, {"action", "clear"}});
            std::printf("calibration cleared: the device's own gaze is published again\n");
            return 0;
        }
        const int points = int(o.number("--points", 9));
        if (points != 5 && points != 9 && points != 13) throw std::invalid_argument("--points is 5, 9 or 13");
        const double dwell_ms = o.number("--dwell-ms", 1500), settle_ms = o.number("--settle-ms", 500);
        if (!(settle_ms >= 0 && dwell_ms > settle_ms + 100)) throw std::invalid_argument("--dwell-ms must exceed --settle-ms by 100 ms");
        const bool json_out = o.flag("--json");
        request(c, {{"cmd", cmd}, {"action", "reset"}});
        auto targets = layout(points);
        for (size_t i = 0; i < targets.size(); ++i) {
            auto [x, y] = targets[i];
            const int64_t shown = fovea_mono_ns();
            if (json_out) std::printf("%s\n", json({{"target", i}, {"x", x}, {"y", y}, {"t_ns", shown}}).dump().c_str());
            else std::printf("target %zu/%zu at (%.2f, %.2f): look at it\n", i + 1, targets.size(), x, y);
            std::fflush(stdout);
            std::this_thread::sleep_for(std::chrono::microseconds(int64_t(dwell_ms * 1000)));
            json r = request(c, {{"cmd", cmd}, {"action", "add"}, {"x", x}, {"y", y},
                                 {"from_ns", shown + int64_t(settle_ms * 1e6)}, {"to_ns", shown + int64_t(dwell_ms * 1e6)}});
            if (!json_out) std::printf("  samples: left %d, right %d\n", r["samples"]["left"].get<int>(), r["samples"]["right"].get<int>());
        }
        json result = request(c, calibration ? json{{"cmd", cmd}, {"action", "compute"}, {"apply", !o.flag("--no-apply")}}
                                             : json{{"cmd", cmd}, {"action", "compute"}});
        if (json_out) {
            std::printf("%s\n", result.dump().c_str());
            return 0;
        }
        for (auto& [eye, e] : result["eyes"].items()) {
            if (!e["ok"].get<bool>()) {
                std::printf("%s eye: failed: %s\n", eye.c_str(), e["error"].get<std::string>().c_str());
            } else if (calibration) {
                std::printf("%s eye: residual mean %.3f deg, max %.3f deg, condition %.0f, dropped %s\n", eye.c_str(),
                            e["residual_mean_deg"].get<double>(), e["residual_max_deg"].get<double>(),
                            e["condition"].get<double>(), e["dropped"].dump().c_str());
            } else {
                std::printf("%s eye: accuracy mean %.3f deg, max %.3f deg; precision RMS-S2S %.3f deg, SD %.3f deg: %s\n",
                            eye.c_str(), e["accuracy_mean_deg"].get<double>(), e["accuracy_max_deg"].get<double>(),
                            e["rms_s2s_mean_deg"].get<double>(), e["sd_mean_deg"].get<double>(),
                            e["grade"].get<std::string>().c_str());
            }
        }
        if (calibration) std::printf("%s\n", result["applied"].get<bool>() ? "applied" : "not applied (--no-apply)");
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea %s: %s\n", cmd, e.what());
        return 1;
    }
}

} // namespace

int cmd_calibrate(const Args& a) { return run(a, true); }
int cmd_validate(const Args& a) { return run(a, false); }

} // namespace fovea::cli

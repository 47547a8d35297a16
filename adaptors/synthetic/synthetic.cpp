#include "synthetic.h"

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "config_error.h"
#include "foundation/clock.h"
#include "observer.h"

namespace fovea {
namespace {

struct SyntheticOptions {
    sim::ObserverParams observer;
    double rate_hz = 250;
    double noise_deg = 0.0;
    bool binocular = true;
    bool raw_only = false; // output = "raw": pupil-CR only, no screen gaze
};

sim::Target parse_target(const toml::table& t, const std::string& file, std::string_view ctx) {
    reject_unknown_keys(t, file, {"x", "y", "depth_m", "dwell_ms"}, ctx);
    sim::Target g;
    g.x_norm = get_or<double>(t, file, "x", 0.5, -1.0, 2.0);
    g.y_norm = get_or<double>(t, file, "y", 0.5, -1.0, 2.0);
    g.depth_m = get_or<double>(t, file, "depth_m", 0.0, 0.0, 100.0);
    g.dwell_ms = get_or<double>(t, file, "dwell_ms", 500.0, 1.0, 3.6e6);
    return g;
}

// A script file: one target per line, "x y dwell_ms [depth_m]" (normalised
// screen units, ms, m); '#' starts a comment. Relative paths are relative to
// the configuration file.
std::vector<sim::Target> load_script_file(std::string path, const std::string& cfg_file, const toml::node* at) {
    if (!path.empty() && path[0] != '/' && cfg_file.find('/') != std::string::npos)
        path = cfg_file.substr(0, cfg_file.rfind('/') + 1) + path;
    std::ifstream in(path);
    if (!in) config_fail(cfg_file, at, "script_file", fmt::format("cannot open '{}'", path));
    std::vector<sim::Target> out;
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
        line = line.substr(0, line.find('#'));
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        std::istringstream ls(line);
        sim::Target g;
        ls >> g.x_norm >> g.y_norm >> g.dwell_ms;
        if (!ls) throw ConfigError(fmt::format("{}:{}: expected 'x y dwell_ms [depth_m]'", path, n));
        if (!(ls >> g.depth_m)) g.depth_m = 0;
        if (g.x_norm < -1 || g.x_norm > 2 || g.y_norm < -1 || g.y_norm > 2 || g.dwell_ms < 1 || g.dwell_ms > 3.6e6 ||
            g.depth_m < 0 || g.depth_m > 100)
            throw ConfigError(fmt::format("{}:{}: value out of range", path, n));
        if (out.size() >= 100000) throw ConfigError(fmt::format("{}:{}: more than 100000 targets", path, n));
        out.push_back(g);
    }
    if (out.empty()) config_fail(cfg_file, at, "script_file", fmt::format("'{}' holds no targets", path));
    return out;
}

SyntheticOptions parse(const DeviceConfig& cfg) {
    const toml::table& t = *cfg.table;
    const std::string& f = cfg.source;
    reject_unknown_keys(t, f,
                        {"name", "driver", "mode", "rate_hz", "seed", "noise_deg", "binocular",
                         "output", "ipd_m", "vergence_depth_m", "x", "y", "script", "script_file", "loop", "blink_rate_hz",
                         "fixation_mean_ms", "saccade_max_deg", "pso", "pupil_mm"},
                        "a synthetic [[device]]");
    SyntheticOptions o;
    sim::ObserverParams& p = o.observer;
    p.screen = cfg.screen;
    std::string mode = get_or<std::string>(t, f, "mode", "random");
    bool ok;
    p.mode = sim::parse_mode(mode.c_str(), &ok);
    if (!ok) config_fail(f, t.get("mode"), "mode", "expected \"constant\", \"random\" or \"scripted\"");
    o.rate_hz = get_or<double>(t, f, "rate_hz", 250.0, 1.0, 10000.0);
    p.seed = uint64_t(get_or<int64_t>(t, f, "seed", 1, 0, INT64_MAX));
    o.noise_deg = get_or<double>(t, f, "noise_deg", 0.0, 0.0, 10.0);
    o.binocular = get_or<bool>(t, f, "binocular", true);
    std::string output = get_or<std::string>(t, f, "output", "gaze");
    if (output != "gaze" && output != "raw")
        config_fail(f, t.get("output"), "output", "expected \"gaze\" (screen gaze and raw) or \"raw\" (raw only)");
    o.raw_only = output == "raw";
    p.ipd_m = get_or<double>(t, f, "ipd_m", 0.063, 0.0, 0.1);
    p.vergence_depth_m = get_or<double>(t, f, "vergence_depth_m", 0.0, 0.0, 100.0);
    p.constant.x_norm = get_or<double>(t, f, "x", 0.5, -1.0, 2.0);
    p.constant.y_norm = get_or<double>(t, f, "y", 0.5, -1.0, 2.0);
    p.loop = get_or<bool>(t, f, "loop", true);
    p.blink_rate_hz = get_or<double>(t, f, "blink_rate_hz", p.blink_rate_hz, 0.0, 5.0);
    p.fixation_mean_ms = get_or<double>(t, f, "fixation_mean_ms", p.fixation_mean_ms, 120.0, 10000.0);
    p.saccade_max_deg = get_or<double>(t, f, "saccade_max_deg", p.saccade_max_deg, 1.0, 40.0);
    p.pso = get_or<bool>(t, f, "pso", p.pso);
    p.pupil_mm = get_or<double>(t, f, "pupil_mm", p.pupil_mm, 1.0, 9.0);
    if (const toml::node* s = t.get("script")) {
        const toml::array* arr = s->as_array();
        if (!arr || arr->empty()) config_fail(f, s, "script", "expected a non-empty array of {x, y, dwell_ms}");
        for (const toml::node& e : *arr) {
            const toml::table* et = e.as_table();
            if (!et) config_fail(f, &e, "script", "each entry must be an inline table {x=.., y=.., dwell_ms=..}");
            p.script.push_back(parse_target(*et, f, "a script entry"));
        }
    }
    if (const toml::node* sf = t.get("script_file")) {
        if (!p.script.empty()) config_fail(f, sf, "script_file", "give either 'script' or 'script_file', not both");
        p.script = load_script_file(get_or<std::string>(t, f, "script_file", ""), f, sf);
    }
    if (p.mode == sim::ObserverParams::Mode::Scripted && p.script.empty())
        config_fail(f, t.get("mode"), "mode", "\"scripted\" needs a 'script' array or a 'script_file'");
    return o;
}

class Synthetic final : public Adaptor {
public:
    Synthetic(const DeviceConfig& cfg, SyntheticOptions o)
        : cfg_(cfg), o_(std::move(o)), rng_(o_.observer.seed ^ 0x5eedull) {}

    Capabilities capabilities() const override {
        Capabilities c;
        c.flags = FOVEA_CAP_GAZE | FOVEA_CAP_PUPIL | FOVEA_CAP_DEVICE_TIME | FOVEA_CAP_RAW_MEASURE |
                  (o_.binocular ? FOVEA_CAP_BINOCULAR : 0);
        c.roles = {kRoleEye};
        c.nominal_rate_hz = o_.rate_hz;
        c.model = "synthetic observer model";
        return c;
    }

    void open() override {}
    void close() noexcept override {}

    void run(SampleSink& sink, const std::atomic<bool>& stop) override {
        sim::Observer obs(o_.observer); // restart = fresh, reproducible path
        // A timer-paced device: the default 50 µs timer slack would make a
        // 2 kHz tracker's samples jitter by a tenth of a period.
        fovea_precise_timers();
        const int64_t period = int64_t(std::llround(1e9 / o_.rate_hz));
        int64_t start = mono_ns();
        uint64_t k = 0;
        sink.status(FOVEA_DEV_STREAMING, 0, "streaming");
        while (!stop.load(std::memory_order_relaxed)) {
            int64_t due = start + int64_t(k) * period;
            sleep_until_ns(due);
            int64_t now = mono_ns();
            if (now - due > 100'000'000) { // host stalled >100 ms: resync, as a device buffer would overflow
                uint64_t skip = uint64_t((now - start) / period);
                k = std::max(k, skip);
                due = start + int64_t(k) * period;
            }
            const sim::Truth& tr = obs.at(int64_t(k) * period);
            fovea_gaze_sample s = sample(tr, k, obs.params().raw);
            s.h.t_host_ns = mono_ns(); // "read" the sample as it leaves the device
            sink.gaze(s);
            ++k;
        }
    }

private:
    // One sample as the device reports it: the truth plus noise in degrees,
    // and the device's raw measure (pupil-CR) of that same noisy eye angle.
    fovea_gaze_sample sample(const sim::Truth& tr, uint64_t k, const sim::RawMeasureModel& raw) {
        fovea_gaze_sample s{};
        s.h.type = FOVEA_REC_GAZE;
        s.h.size = sizeof s;
        s.h.device_id = cfg_.device_id;
        s.h.t_device_ns = tr.t_ns;
        s.source_seq = k;
        const Screen& sc = cfg_.screen;
        for (int e = 0; e < 2; ++e) {
            fovea_eye& out = s.eye[e];
            const sim::EyeTruth& in = tr.eye[e];
            out = fovea_eye{NAN, NAN, NAN, NAN, NAN, {NAN, NAN, NAN}, NAN, {NAN, NAN}, 0};
            if (!o_.binocular && e == FOVEA_EYE_LEFT) continue;
            if (!in.open) {
                out.valid = FOVEA_EYE_BLINK;
                continue;
            }
            const double xd = in.x_deg + o_.noise_deg * gauss(), yd = in.y_deg + o_.noise_deg * gauss();
            double rx, ry;
            raw.raw(e, xd, yd, rx, ry);
            out.raw[0] = float(rx);
            out.raw[1] = float(ry);
            out.pupil_mm = float(in.pupil_mm);
            out.valid = FOVEA_EYE_RAW | FOVEA_EYE_PUPIL;
            if (o_.raw_only) continue; // an uncalibrated device: Fovea's calibration maps raw[]
            const double x = sc.x_px(xd), y = sc.y_px(yd);
            out.x_px = float(x);
            out.y_px = float(y);
            out.x_norm = float(x / sc.width_px);
            out.y_norm = float(y / sc.height_px);
            out.valid |= FOVEA_EYE_GAZE;
        }
        return s;
    }
    double gauss() { return normal_(rng_); }

    DeviceConfig cfg_;
    SyntheticOptions o_;
    std::mt19937_64 rng_;
    std::normal_distribution<double> normal_{0.0, 1.0};
};

} // namespace

std::unique_ptr<Adaptor> make_synthetic(const DeviceConfig& cfg) {
    return std::make_unique<Synthetic>(cfg, parse(cfg));
}

} // namespace fovea

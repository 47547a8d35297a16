#include "probe.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "config_error.h"
#include "device_loop.h"
#include "harness.h"
#include "probe_rate.h"
#include "foundation/clock.h"

namespace fovea::sim {
namespace {

struct Observed {
    uint64_t gaze = 0, poses = 0, gaze_valid = 0, both_eyes = 0, pupil = 0, position = 0, distance = 0,
             raw = 0, device_time = 0, blink = 0;
    int lost = 0;
    // One stream's stamps for the rate (gaze, or the first head-pose sensor
    // seen: the rate is per sensor); device time where every record has it.
    std::vector<int64_t> host_ns, device_ns;
    bool all_device_time = true;
    int64_t rate_sensor = -1; // -1: none seen yet
    void stamp(const fovea_record_header& h) {
        host_ns.push_back(h.t_host_ns);
        device_ns.push_back(h.t_device_ns);
        all_device_time &= h.t_device_ns != FOVEA_TIME_NONE;
    }
};

struct Verdict {
    const char* name;
    bool claimed, delivered;
};

std::string verdict_text(const Verdict& v, bool any_data) {
    if (!any_data) return "no data";
    if (v.claimed && v.delivered) return "ok";
    if (v.claimed) return "claimed, not delivered";
    if (v.delivered) return "delivered, not claimed";
    return "absent (not claimed)";
}

} // namespace

int probe_main(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
    std::string config, device;
    double seconds = 3;
    bool json = false;
    std::string kv;
    try {
        for (size_t i = 0; i < args.size(); ++i) {
            const std::string& a = args[i];
            if (a == "--config" && i + 1 < args.size()) config = args[++i];
            else if (a == "--seconds" && i + 1 < args.size()) seconds = std::stod(args[++i]);
            else if (a == "--json") json = true;
            else if (device.empty() && a.find('=') == std::string::npos) device = a;
            else if (a.find('=') != std::string::npos) kv += a + "\n";
            else throw std::invalid_argument("unexpected argument " + a);
        }
        if (device.empty()) throw std::invalid_argument("missing DEVICE");
        if (seconds <= 0 || seconds > 600) throw std::invalid_argument("--seconds must be in (0, 600]");
    } catch (const std::exception& e) {
        err << "fovea probe: " << e.what()
            << "\nusage: fovea probe [--config FILE] [--seconds S] [--json] DEVICE [key=value ...]\n";
        return 2;
    }
    toml::table table;
    try {
        if (!config.empty()) {
            toml::table root = toml::parse_file(config);
            const toml::array* devs = root["device"].as_array();
            bool found = false;
            for (size_t i = 0; devs && i < devs->size(); ++i) {
                const toml::table* t = (*devs)[i].as_table();
                if (t && (*t)["name"].value_or(std::string()) == device) table = *t, found = true;
            }
            if (!found) throw std::runtime_error(fmt::format("{}: no [[device]] named '{}'", config, device));
            table.erase("log");
        } else {
            table = toml::parse(kv);
            table.insert_or_assign("driver", device);
        }
    } catch (const toml::parse_error& e) {
        err << "fovea probe: bad key=value: " << e.description() << "\n";
        return 2;
    } catch (const std::exception& e) {
        err << "fovea probe: " << e.what() << "\n";
        return 2;
    }
    std::unique_ptr<Adaptor> a;
    try {
        a = make_adaptor(table);
    } catch (const std::exception& e) {
        err << "fovea probe: " << e.what() << "\n";
        return 2;
    }
    Observed o;
    JsonSink sink;
    sink.record_lines = false;
    sink.on_gaze = [&](const fovea_gaze_sample& s) {
        ++o.gaze;
        bool any = false;
        int n = 0;
        for (const fovea_eye& e : s.eye) {
            any |= e.valid & FOVEA_EYE_GAZE;
            n += (e.valid & FOVEA_EYE_GAZE) != 0;
            o.pupil += (e.valid & FOVEA_EYE_PUPIL) != 0;
            o.position += (e.valid & FOVEA_EYE_POSITION) != 0;
            o.distance += (e.valid & FOVEA_EYE_DISTANCE) != 0;
            o.raw += (e.valid & FOVEA_EYE_RAW) != 0;
            o.blink += (e.valid & FOVEA_EYE_BLINK) != 0;
        }
        o.gaze_valid += any;
        o.both_eyes += n == 2;
        o.device_time += s.h.t_device_ns != FOVEA_TIME_NONE;
        o.stamp(s.h);
    };
    sink.on_pose = [&](const fovea_head_pose& p) {
        ++o.poses;
        if (o.rate_sensor < 0) o.rate_sensor = p.sensor;
        if (!o.gaze && int64_t(p.sensor) == o.rate_sensor) o.stamp(p.h);
        o.device_time += p.h.t_device_ns != FOVEA_TIME_NONE;
    };
    o.host_ns.reserve(size_t(seconds * 2000) + 16); // the probe's own rate stamps: no hot path here
    o.device_ns.reserve(o.host_ns.capacity());
    std::atomic<bool> stop{false};
    std::string open_error;
    // The daemon's own device loop; keep the first failure for the report.
    struct FirstError final : DeviceLoopObserver {
        const JsonSink& sink;
        std::string& first;
        int& lost;
        FirstError(const JsonSink& s, std::string& f, int& l) : sink(s), first(f), lost(l) {}
        uint64_t delivered() const override { return sink.gazes() + sink.poses(); }
        void retrying(Failure f, uint32_t, std::string_view what, int64_t) override {
            if (first.empty()) first = std::string(what);
            lost += f == Failure::Device;
        }
    } obs(sink, open_error, o.lost);
    std::thread th([&] { run_device_loop(*a, sink, stop, obs); });
    sleep_for_ns(int64_t(seconds * 1e9));
    stop = true;
    th.join();
    Capabilities c = a->capabilities(); // after open: includes what the device reported
    uint64_t records = o.gaze + o.poses;
    const bool device_clock = o.all_device_time && o.device_ns.size() > 1;
    const Rate measured = streaming_rate(device_clock ? o.device_ns : o.host_ns, device_clock, c.nominal_rate_hz);
    const double rate = measured.hz;
    bool any = records > 0;
    const Verdict v[] = {
        {"gaze", bool(c.flags & FOVEA_CAP_GAZE), o.gaze_valid > 0},
        {"binocular", bool(c.flags & FOVEA_CAP_BINOCULAR), o.both_eyes > 0},
        {"pupil", bool(c.flags & FOVEA_CAP_PUPIL), o.pupil > 0},
        {"eye_position", bool(c.flags & FOVEA_CAP_EYE_POSITION), o.position > 0},
        {"eye_distance", bool(c.flags & FOVEA_CAP_EYE_DISTANCE), o.distance > 0},
        {"raw_measure", bool(c.flags & FOVEA_CAP_RAW_MEASURE), o.raw > 0},
        {"device_time", bool(c.flags & FOVEA_CAP_DEVICE_TIME), o.device_time > 0},
        {"head_pose", bool(c.flags & FOVEA_CAP_HEAD_POSE), o.poses > 0},
    };
    bool rate_ok = c.nominal_rate_hz > 0 && std::abs(rate - c.nominal_rate_hz) <= 0.2 * c.nominal_rate_hz;
    if (json) {
        nlohmann::ordered_json j;
        j["device"] = device;
        j["model"] = c.model;
        j["observed_s"] = seconds;
        j["records"] = records;
        j["lost"] = o.lost;
        if (!open_error.empty()) j["error"] = open_error;
        j["rate"] = {{"claimed_hz", c.nominal_rate_hz}, {"measured_hz", std::round(rate * 100) / 100},
                     {"clock", measured.clock}, {"outages", measured.outages},
                     {"outage_s", std::round(measured.outage_s * 1000) / 1000},
                     {"verdict", !any ? "no data" : rate_ok ? "ok" : "off by more than 20%"}};
        j["lag_ms"] = double(c.lag_ns) / 1e6;
        for (const Verdict& x : v)
            j["capabilities"][x.name] = {{"claimed", x.claimed}, {"delivered", x.delivered}, {"verdict", verdict_text(x, any)}};
        out << j.dump(2) << "\n";
    } else {
        out << fmt::format("{}: {}\nobserved {:.1f} s: {} records, device lost {} time(s){}\n", device, c.model, seconds,
                           records, o.lost, open_error.empty() ? "" : " (first error: " + open_error + ")");
        out << fmt::format("  {:<13} {:>8} {:>10}  {}\n", "capability", "claimed", "delivered", "verdict");
        for (const Verdict& x : v)
            out << fmt::format("  {:<13} {:>8} {:>10}  {}\n", x.name, x.claimed ? "yes" : "no", x.delivered ? "yes" : "no",
                               verdict_text(x, any));
        out << fmt::format("  {:<13} {:>8.1f} {:>10.1f}  {}\n", "rate_hz", c.nominal_rate_hz, rate,
                           !any ? "no data" : rate_ok ? "ok" : "off by more than 20%");
        if (measured.outages)
            out << fmt::format("  {:<13} {:>8} {:>10.3f}  s in {} outage(s), not in the rate ({} clock)\n", "outages", "",
                               measured.outage_s, measured.outages, measured.clock);
        out << fmt::format("  {:<13} {:>8.2f}\n", "lag_ms", double(c.lag_ns) / 1e6);
    }
    return any ? 0 : 1;
}

} // namespace fovea::sim

// fovea status | devices | streams: the daemon's control answers, readable.
#include <cstdio>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "fovea/fovea.hpp"
#include "options.h"

namespace fovea::cli {

namespace {

int query(const Args& a, const char* cmd, void (*print)(const nlohmann::json&)) {
    Options o(a);
    try {
        Client c(o.runtime_dir());
        auto reply = nlohmann::json::parse(c.control(fmt::format("{{\"cmd\":\"{}\"}}", cmd)));
        if (o.flag("--json")) std::printf("%s\n", reply.dump(2).c_str());
        else print(reply);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea %s: %s\n", cmd, e.what());
        return 1;
    }
}

void print_devices(const nlohmann::json& devs) {
    for (const auto& d : devs) {
        std::string caps;
        for (const auto& c : d["capabilities"]) caps += (caps.empty() ? "" : ",") + c.get<std::string>();
        std::printf("  %-12s %-10s %-10s %7.1f/%-7.1f Hz  samples %-9llu losses %llu  [%s]  %s\n",
                    d["name"].get<std::string>().c_str(), d["driver"].get<std::string>().c_str(),
                    d["state"].get<std::string>().c_str(), d["measured_rate_hz"].get<double>(),
                    d["nominal_rate_hz"].get<double>(), (unsigned long long)d["samples"].get<uint64_t>(),
                    (unsigned long long)d["losses"].get<uint64_t>(), caps.c_str(),
                    d["message"].get<std::string>().c_str());
    }
}

void print_streams(const nlohmann::json& ss) {
    for (const auto& s : ss)
        std::printf("  %2d %-14s %-8s published %-10llu demand %d\n", s["id"].get<int>(),
                    s["name"].get<std::string>().c_str(), s["active"].get<bool>() ? "active" : "idle",
                    (unsigned long long)s["published"].get<uint64_t>(), s["demand"].get<int>());
}

// [daemon] cpu_wake_latency_us (absent from daemons that predate it).
void print_cpu_latency(const nlohmann::json& d) {
    if (!d.contains("cpu_wake_latency") || d["cpu_wake_latency"]["requested_us"].is_null()) return;
    const auto& c = d["cpu_wake_latency"];
    if (c["held"].get<bool>())
        std::printf("cpu wake latency: %d us held (%s)\n", c["requested_us"].get<int>(),
                    c["device"].get<std::string>().c_str());
    else
        std::printf("cpu wake latency: %d us requested, NOT held: %s\n", c["requested_us"].get<int>(),
                    c.value("error", std::string()).c_str());
}

} // namespace

int cmd_status(const Args& a) {
    return query(a, "status", [](const nlohmann::json& r) {
        const auto& d = r["daemon"];
        std::printf("fovead %s (protocol %d) pid %d, up %.1f s\n  runtime %s  shm %s  config %s\n",
                    d["version"].get<std::string>().c_str(), d["protocol"].get<int>(), d["pid"].get<int>(),
                    d["uptime_s"].get<double>(), d["runtime_dir"].get<std::string>().c_str(),
                    d["shm"].get<std::string>().c_str(), d["config"].get<std::string>().c_str());
        std::printf("devices:\n");
        print_devices(r["devices"]);
        std::printf("streams:\n");
        print_streams(r["streams"]);
        std::printf("stages:\n");
        for (const auto& s : r["stages"]) {
            std::string in, out;
            for (const auto& x : s["inputs"]) in += (in.empty() ? "" : ",") + x.get<std::string>();
            for (const auto& x : s["outputs"]) out += (out.empty() ? "" : ",") + x.get<std::string>();
            std::printf("  %-18s %s -> %s  %-6s processed %llu\n", s["name"].get<std::string>().c_str(),
                        in.c_str(), out.c_str(), s["active"].get<bool>() ? "active" : "idle",
                        (unsigned long long)s["processed"].get<uint64_t>());
        }
        const auto& u = r["udp"];
        if (u.contains("port"))
            std::printf("udp: %s:%d, %d subscriber(s), %llu datagrams sent, %llu bad received\n",
                        u["bind"].get<std::string>().c_str(), u["port"].get<int>(), u["subscribers"].get<int>(),
                        (unsigned long long)u["datagrams_sent"].get<uint64_t>(),
                        (unsigned long long)u["bad_datagrams"].get<uint64_t>());
        else
            std::printf("udp: disabled\n");
        print_cpu_latency(d);
    });
}

int cmd_devices(const Args& a) {
    return query(a, "devices", [](const nlohmann::json& r) { print_devices(r["devices"]); });
}


} // namespace fovea::cli

// fovea streams: every stream of the daemon, read from its segment through
// libfovea's listing (name, record type and size, active, published), with
// the demand the control socket reports; or, with --udp HOST[:PORT], from the
// daemon's stream table over UDP (another host: name, record, active only).
// --json for scripts.
#include <cstdio>
#include <map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "fovea/fovea.hpp"
#include "fovea_seat.h"
#include "options.h"

namespace fovea::cli {

namespace {

const char* type_name(uint32_t t) {
    switch (t) {
    case FOVEA_REC_GAZE: return "gaze";
    case FOVEA_REC_GAZE_FILTERED: return "gaze.filtered";
    case FOVEA_REC_GAZE_3D: return "gaze3d";
    case FOVEA_REC_HEAD_POSE: return "head_pose";
    case FOVEA_REC_HEAD_WORLD: return "head_world";
    case FOVEA_REC_EVENT: return "event";
    case FOVEA_REC_METRICS: return "metrics";
    case FOVEA_REC_DEVICE_STATUS: return "device_status";
    case FOVEA_REC_GAZE_PREDICTION: return "gaze_prediction";
    case FOVEA_REC_SEAT_STATE: return "seat_state";
    default: return nullptr;
    }
}

// Demand by stream name, from the control socket (empty if it does not answer).
std::map<std::string, int> demands(Client& c) {
    std::map<std::string, int> out;
    try {
        auto reply = nlohmann::json::parse(c.control(R"({"cmd":"streams"})"));
        for (const auto& s : reply["streams"]) out[s["name"].get<std::string>()] = s["demand"].get<int>();
    } catch (const std::exception&) {
    }
    return out;
}

nlohmann::json row(const fovea_stream_info& s, nlohmann::json slot_count, nlohmann::json published,
                   nlohmann::json demand) {
    const char* tn = type_name(s.record_type);
    return {{"id", s.id},
            {"name", s.name},
            {"record_type", s.record_type},
            {"record_type_name", tn ? nlohmann::json(tn) : nlohmann::json(nullptr)},
            {"record_size", s.record_size},
            {"known_size", s.known_size},
            {"slot_count", std::move(slot_count)},
            {"active", s.active != 0},
            {"published", std::move(published)},
            {"demand", std::move(demand)}};
}

// Over UDP the listing has no ring size, no count and no demand.
nlohmann::json udp_rows(const std::string& where, uint64_t& generation) {
    const auto [host, port] = udp_address(where);
    nlohmann::json out = nlohmann::json::array();
    for (const auto& s : udp_streams(host, port, &generation)) out.push_back(row(s, nullptr, nullptr, nullptr));
    return out;
}

nlohmann::json shm_rows(const std::string& runtime_dir, uint64_t& generation) {
    Client c(runtime_dir);
    generation = c.generation();
    auto list = c.streams();
    auto demand = demands(c);
    nlohmann::json out = nlohmann::json::array();
    for (const auto& s : list) {
        auto d = demand.find(s.name);
        out.push_back(row(s, s.slot_count, s.published,
                          d == demand.end() ? nlohmann::json(nullptr) : nlohmann::json(d->second)));
    }
    return out;
}

std::string dash_or(const nlohmann::json& v) { return v.is_null() ? "-" : v.dump(); }

} // namespace

int cmd_streams(const Args& a) {
    Options o(a);
    try {
        auto udp = o.value("--udp");
        uint64_t generation = 0;
        const nlohmann::json out = udp ? udp_rows(*udp, generation) : shm_rows(o.runtime_dir(), generation);
        if (o.flag("--json")) {
            std::printf("%s\n",
                        nlohmann::json({{"ok", true}, {"generation", generation}, {"streams", out}}).dump(2).c_str());
            return 0;
        }
        std::printf("  %2s %-20s %-14s %6s %-6s %12s %6s\n", "id", "name", "record", "bytes", "state", "published",
                    "demand");
        for (const auto& s : out) {
            std::string type = s["record_type_name"].is_null()
                                   ? fmt::format("type {} (?)", s["record_type"].get<uint32_t>())
                                   : s["record_type_name"].get<std::string>();
            std::printf("  %2u %-20s %-14s %6u %-6s %12s %6s\n", s["id"].get<uint32_t>(),
                        s["name"].get<std::string>().c_str(), type.c_str(), s["record_size"].get<uint32_t>(),
                        s["active"].get<bool>() ? "active" : "idle", dash_or(s["published"]).c_str(),
                        dash_or(s["demand"]).c_str());
        }
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea streams: %s\n", e.what());
        return 1;
    }
}

} // namespace fovea::cli

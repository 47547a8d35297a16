#include "device_set.h"

#include <fmt/format.h>

#include "fovea_seat.h"

namespace fovea {

namespace {

[[noreturn]] void fail_at(const std::string& file, const toml::source_region& r, std::string_view key,
                          std::string_view problem) {
    throw ConfigError(fmt::format("{}: key '{}': {}", where(file, r), key, problem), r.begin);
}

// The slot count of a derived stream, like its classic twin's.
uint32_t classic_slots(const std::vector<StreamSpec>& classic, StreamId id) { return classic[id].slot_count; }

// The primary of one role: the device with primary = true (at most one), else
// the first of that role in the file whose primary is not false.
const BuiltDevice* pick_primary(const DaemonConfig& cfg, const std::vector<BuiltDevice>& devs, DeviceRole role,
                                const char* what) {
    const BuiltDevice* chosen = nullptr;
    for (const BuiltDevice& d : devs) {
        if (!d.caps.roles.has(role) || !d.entry->primary.value_or(false)) continue;
        if (chosen)
            fail_at(cfg.source, d.entry->primary_at, "primary",
                        fmt::format("\"{}\" and \"{}\" are both marked primary {} sources; mark one", chosen->entry->name,
                                    d.entry->name, what));
        chosen = &d;
    }
    if (chosen) return chosen;
    for (const BuiltDevice& d : devs)
        if (d.caps.roles.has(role) && d.entry->primary.value_or(true)) return &d;
    return nullptr;
}

std::string stream_name(const std::string& kind, const std::string& device, const DaemonConfig& cfg,
                        const DeviceEntry& e) {
    std::string n = kind + "@" + device;
    if (std::string why = stream_name_error(n); !why.empty())
        config_fail(cfg.source, e.table->get("name") ? e.table->get("name") : e.table, "name",
                    fmt::format("device \"{}\" gets KIND@{} streams, but {}; {}", device, device, why,
                                n.size() >= FOVEA_STREAM_NAME_MAX ? "shorten the device name"
                                                                  : "give the device a lowercase name"));
    return n;
}

} // namespace

DevicePlan build_devices(const DaemonConfig& cfg) {
    DevicePlan plan;
    uint16_t id = 1;
    for (const DeviceEntry& d : cfg.devices) {
        DeviceConfig dc;
        dc.name = d.name;
        dc.driver = d.driver;
        dc.device_id = id;
        dc.table = d.table;
        dc.source = cfg.source;
        dc.screen = cfg.screen;
        BuiltDevice b{&d, id++, find_driver(d.driver)->create(dc), {}, {}, nullptr};
        b.caps = b.adaptor->capabilities();
        if (is_seat(b.caps))
            b.seat = std::make_shared<SeatConfig>(parse_seat_config(d.seat.get(), cfg.source, d.name, b.caps));
        else if (d.seat)
            throw ConfigError(fmt::format("{}: device \"{}\": [device.seat] given, but driver \"{}\" is not a seat "
                                          "(no pitch/roll axes and seat.state output)",
                                          cfg.source, d.name, d.driver));
        if (b.caps.roles.bits == 0 && b.caps.outputs.empty())
            throw ConfigError(fmt::format("{}: device \"{}\": driver \"{}\" declares no role and no output", cfg.source,
                                          d.name, d.driver));
        plan.devices.push_back(std::move(b));
    }

    const BuiltDevice* eye = pick_primary(cfg, plan.devices, kRoleEye, "eye");
    const BuiltDevice* head = pick_primary(cfg, plan.devices, kRoleHead, "head");
    plan.primary_eye = eye ? eye->entry->name : "";
    plan.primary_head = head ? head->entry->name : "";
    // The primary seat: primary = true, else the first seat not marked false.
    const BuiltDevice* seat = nullptr;
    for (const BuiltDevice& d : plan.devices)
        if (d.seat && d.entry->primary.value_or(false) && !seat) seat = &d;
    for (const BuiltDevice& d : plan.devices)
        if (d.seat && d.entry->primary.value_or(true) && !seat) seat = &d;
    plan.primary_seat = seat ? seat->entry->name : "";
    if (eye) plan.eye_rate_hz = eye->caps.nominal_rate_hz;

    plan.streams = classic_streams();
    const auto classic = classic_streams();
    // Every stream has a slot in the wait file, where its sleeping readers announce themselves.
    constexpr size_t kMaxStreams = FOVEA_WAIT_SLOTS;
    auto add = [&](StreamSpec s) {
        if (plan.streams.size() >= kMaxStreams)
            throw ConfigError(fmt::format("{}: the devices need more than {} streams (stream \"{}\")", cfg.source,
                                          kMaxStreams, s.name));
        plan.streams.push_back(std::move(s));
        return StreamId(plan.streams.size() - 1);
    };
    auto like = [&](StreamId classic_id, const std::string& name) {
        return StreamSpec{name, classic[classic_id].record_type, classic[classic_id].record_size,
                          classic_slots(classic, classic_id)};
    };
    const StreamId primary_head_stream = head ? StreamId(FOVEA_STREAM_HEAD_POSE) : kNoStream;
    // Gaze at display time: a 1.1 stream (id >= 7), the primary's by default.
    auto predicted = [](std::string name) {
        return StreamSpec{std::move(name), FOVEA_REC_GAZE_PREDICTION, sizeof(fovea_gaze_prediction), 8192};
    };

    for (BuiltDevice& b : plan.devices) {
        const DeviceEntry& e = *b.entry;
        const std::string& n = e.name;
        DeviceRoute& r = b.route;
        r.primary_eye = &b == eye;
        r.primary_head = &b == head;
        bool want_world = false; // a non-primary head source's head.world@NAME
        for (const std::string& k : e.derived) {
            if (k == "head.world") {
                if (!b.caps.roles.has(kRoleHead) || r.primary_head)
                    fail_at(cfg.source, e.derived_at, "derived",
                            r.primary_head ? fmt::format("\"{}\" is the primary head source: its head.world exists already", n)
                                           : fmt::format("\"{}\" is not a head source: head.world comes from a head pose", n));
                want_world = true;
            } else if (!b.caps.roles.has(kRoleEye) || r.primary_eye) {
                fail_at(cfg.source, e.derived_at, "derived",
                        r.primary_eye ? fmt::format("\"{}\" is the primary eye source: it feeds every classic derived "
                                                    "stream already",
                                                    n)
                                      : fmt::format("\"{}\" is not an eye source: derived streams come from gaze", n));
            }
        }
        if (b.caps.roles.has(kRoleEye)) {
            r.gaze = r.primary_eye ? StreamId(FOVEA_STREAM_GAZE) : add(like(FOVEA_STREAM_GAZE, stream_name("gaze", n, cfg, e)));
            DerivedRoute dr;
            dr.source = n;
            dr.rate_hz = b.caps.nominal_rate_hz;
            dr.gaze = r.gaze;
            dr.head = primary_head_stream;
            if (r.primary_eye) {
                dr.filtered = FOVEA_STREAM_GAZE_FILTERED;
                dr.gaze3d = FOVEA_STREAM_GAZE_3D;
                dr.events = FOVEA_STREAM_EVENTS;
                dr.metrics = FOVEA_STREAM_METRICS;
                dr.predicted = add(predicted("gaze.predicted"));
            }
            for (const std::string& k : e.derived) {
                if (k == "head.world") continue; // the head role's
                if (k == "gaze.predicted") {
                    dr.predicted = add(predicted(stream_name(k, n, cfg, e)));
                    continue;
                }
                StreamId cid = k == "gaze.filtered" ? FOVEA_STREAM_GAZE_FILTERED
                               : k == "gaze.3d"     ? FOVEA_STREAM_GAZE_3D
                               : k == "events"      ? FOVEA_STREAM_EVENTS
                                                    : FOVEA_STREAM_METRICS;
                StreamId sid = add(like(cid, stream_name(k, n, cfg, e)));
                (cid == FOVEA_STREAM_GAZE_FILTERED ? dr.filtered
                 : cid == FOVEA_STREAM_GAZE_3D     ? dr.gaze3d
                 : cid == FOVEA_STREAM_EVENTS      ? dr.events
                                                   : dr.metrics) = sid;
            }
            if (dr.filtered != kNoStream || dr.gaze3d != kNoStream || dr.events != kNoStream ||
                dr.metrics != kNoStream || dr.predicted != kNoStream) {
                if (r.primary_eye) plan.derived.insert(plan.derived.begin(), dr);
                else plan.derived.push_back(dr);
            }
        }
        if (b.caps.roles.has(kRoleHead)) {
            r.head = r.primary_head ? StreamId(FOVEA_STREAM_HEAD_POSE)
                                    : add(like(FOVEA_STREAM_HEAD_POSE, stream_name("head_pose", n, cfg, e)));
            // The primary's head.world always, another source's when its derived asks.
            if (r.primary_head || want_world) {
                StreamSpec w = like(FOVEA_STREAM_HEAD_POSE, r.primary_head ? "head.world" : stream_name("head.world", n, cfg, e));
                w.record_type = FOVEA_REC_HEAD_WORLD;
                r.head_world = add(std::move(w));
                plan.head_world.push_back({r.head, r.head_world, kNoStream, n});
            }
        }
        r.primary_seat = &b == seat;
        for (const OutputDecl& o : b.caps.outputs) {
            const bool seat_state = b.seat && o.kind == "seat.state" && r.seat_output < 0;
            std::string sn = seat_state && r.primary_seat ? o.kind : stream_name(o.kind, n, cfg, e);
            for (const StreamSpec& s : plan.streams)
                if (s.name == sn)
                    throw ConfigError(fmt::format("{}: device \"{}\" declares stream \"{}\" twice", cfg.source, n, sn));
            r.outputs.push_back(add({sn, o.record_type, o.record_size, o.slot_count}));
            if (seat_state) {
                r.seat_output = int(r.outputs.size() - 1);
                if (r.primary_seat) plan.primary_seat_stream = r.outputs.back();
            }
        }
    }
    if (cfg.vergence.transmitter == "seat") {
        if (plan.primary_seat_stream == kNoStream)
            throw ConfigError(fmt::format("{}: [vergence] transmitter = \"seat\" needs a seat device (none is configured)",
                                          cfg.source));
        for (DerivedRoute& dr : plan.derived) dr.seat = plan.primary_seat_stream;
        for (HeadWorldRoute& hw : plan.head_world) hw.seat = plan.primary_seat_stream;
    }
    return plan;
}

bool same_streams(const std::vector<StreamSpec>& a, const std::vector<StreamSpec>& b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (a[i].name != b[i].name || a[i].record_type != b[i].record_type || a[i].record_size != b[i].record_size ||
            a[i].slot_count != b[i].slot_count)
            return false;
    return true;
}

} // namespace fovea

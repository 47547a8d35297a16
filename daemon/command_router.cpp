#include "command_router.h"

#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "foundation/clock.h"
#include "log.h"
#include "request_fields.h"
#include "seat/seat_link.h"
#include "seat/seat_service.h"

namespace fovea {

namespace {

nlohmann::json error(std::string m) { return {{"ok", false}, {"error", std::move(m)}}; }

fovea_command_reply blank_reply(const fovea_command& c) {
    fovea_command_reply r{};
    r.magic = FOVEA_CMD_MAGIC;
    r.version = FOVEA_CMD_VERSION;
    r.size = sizeof r;
    r.client_seq = c.client_seq;
    return r;
}

void set_reason(fovea_command_reply& r, const std::string& s) {
    std::snprintf(r.reason, sizeof r.reason, "%s", s.c_str());
}

std::string axis_names(const std::vector<AxisSpec>& axes) {
    std::string out;
    for (const AxisSpec& a : axes) out += (out.empty() ? "" : ", ") + a.name;
    return out;
}

} // namespace

const char* command_status_name(uint32_t s) {
    switch (s) {
    case FOVEA_CMD_ACCEPTED: return "accepted";
    case FOVEA_CMD_CLAMPED: return "clamped";
    default: return "refused";
    }
}

const char* command_error_name(uint32_t e) {
    switch (e) {
    case FOVEA_CMD_OK: return "ok";
    case FOVEA_CMD_EMALFORMED: return "malformed";
    case FOVEA_CMD_EUNKNOWN: return "unknown_device";
    case FOVEA_CMD_EUNSUPPORTED: return "unsupported";
    case FOVEA_CMD_EPERMISSION: return "permission";
    case FOVEA_CMD_EBUSY: return "busy";
    case FOVEA_CMD_EDEVICE: return "device_down";
    case FOVEA_CMD_EQUEUE: return "queue_full";
    default: return "error";
    }
}

const char* command_op_name(uint32_t op) {
    switch (op) {
    case FOVEA_CMD_SET_TARGET: return "set_target";
    case FOVEA_CMD_STOP: return "stop";
    case FOVEA_CMD_NEUTRAL: return "neutral";
    case FOVEA_CMD_RELEASE: return "release";
    default: {
        const char* n = seat_op_name(op);
        return n ? n : "unknown";
    }
    }
}

DeviceRunner* CommandRouter::find(std::string_view name) const {
    for (auto& d : devices_)
        if (d->name() == name) return d.get();
    return nullptr;
}

fovea_command_reply CommandRouter::refuse(const fovea_command& c, uint32_t err, std::string reason) {
    fovea_command_reply r = blank_reply(c);
    r.status = FOVEA_CMD_REFUSED;
    r.error = err;
    set_reason(r, reason);
    return r;
}

fovea_command_reply CommandRouter::execute(const fovea_command& c, const Peer& peer, uint64_t session) {
    const char* op = command_op_name(c.op);
    if (c.op < FOVEA_CMD_SET_TARGET || c.op > FOVEA_CMD_CUE)
        return refuse(c, FOVEA_CMD_EMALFORMED, fmt::format("unknown op {} (known: 1 set_target, 2 stop, 3 neutral, "
                                                            "4 release; seats: 5 acquire, 6 burst, 7 cue)", c.op));
    std::string denied = access_->check(op, Role::Operator, peer);
    if (!denied.empty()) return refuse(c, FOVEA_CMD_EPERMISSION, denied);
    if (!std::memchr(c.device, 0, sizeof c.device)) return refuse(c, FOVEA_CMD_EMALFORMED, "device name is not NUL-terminated");
    const std::string name = c.device;
    DeviceRunner* dev = find(name);
    if (!dev) return refuse(c, FOVEA_CMD_EUNKNOWN, fmt::format("no device named \"{}\"", name));
    const Capabilities& caps = dev->declared();
    if (!caps.roles.has(kRoleActuator))
        return refuse(c, FOVEA_CMD_EUNSUPPORTED, fmt::format("device \"{}\" is not an actuator (roles: {})", name,
                                                              role_names(caps.roles)));
    if (dev->seat() && seats_) {
        if (!dev->streaming() || !dev->seat()->shaping.load())
            return refuse(c, FOVEA_CMD_EDEVICE, fmt::format("seat \"{}\" is not streaming: {} not sent", name, op));
        return seats_->execute(c, *dev, peer, session, blank_reply(c));
    }
    if (c.op > FOVEA_CMD_RELEASE)
        return refuse(c, FOVEA_CMD_EUNSUPPORTED, fmt::format("device \"{}\" is not a seat: it does not take {}", name, op));
    const auto& axes = caps.axes;
    DeviceCommand cmd;
    cmd.op = DeviceCommand::Op(c.op);
    fovea_command_reply r = blank_reply(c);
    std::string clamp_note;
    if (c.op == FOVEA_CMD_SET_TARGET) {
        if (c.axis_count != axes.size())
            return refuse(c, FOVEA_CMD_EMALFORMED, fmt::format("set_target for \"{}\" needs {} value(s) ({}), got {}",
                                                                name, axes.size(), axis_names(axes), c.axis_count));
        cmd.axis_count = c.axis_count;
        for (uint32_t i = 0; i < c.axis_count; ++i) {
            const double v = c.target[i];
            if (!std::isfinite(v))
                return refuse(c, FOVEA_CMD_EMALFORMED, fmt::format("target for axis {} is not a finite number", axes[i].name));
            const double cl = std::clamp(v, axes[i].min, axes[i].max);
            if (cl != v && clamp_note.size() < 60)
                clamp_note += fmt::format("{}{} {:g} -> {:g} {}", clamp_note.empty() ? "" : "; ", axes[i].name, v, cl,
                                          axes[i].unit);
            cmd.target[i] = cl;
        }
    }
    // One controller per actuator; stop is an emergency stop, open to every
    // operator. A controller silent past idle_ns_ has lapsed: a connection
    // that hangs open must not hold the actuator for ever.
    const int64_t now = mono_ns();
    auto owner = owners_.find(name);
    bool lapsed = false;
    if (c.op != FOVEA_CMD_STOP && owner != owners_.end() && owner->second.session != session) {
        if (idle_ns_ <= 0 || now - owner->second.last_ns < idle_ns_)
            return refuse(c, FOVEA_CMD_EBUSY,
                          idle_ns_ > 0 ? fmt::format("\"{}\" is controlled by another connection ({}); {:g} s idle "
                                                     "frees it", name, owner->second.who, double(idle_ns_) / 1e9)
                                       : fmt::format("\"{}\" is controlled by another connection ({}) until it "
                                                     "releases or disconnects", name, owner->second.who));
        lapsed = true; // taken over only once this command is queued: a refused one changes nothing
    }
    if (!dev->streaming())
        return refuse(c, FOVEA_CMD_EDEVICE, fmt::format("device \"{}\" is not streaming: {} not sent", name, op));
    // Release: the device holds, as after a stop.
    if (c.op == FOVEA_CMD_RELEASE) cmd.op = DeviceCommand::Stop;
    cmd.seq = dev->next_command_seq();
    if (!dev->submit(cmd)) {
        dev->unuse_command_seq();
        return refuse(c, FOVEA_CMD_EQUEUE, fmt::format("device \"{}\" is not taking commands (queue full)", name));
    }
    if (lapsed) {
        log_info("actuator {}: control by {} lapsed after {:.1f} s without a command", name, owner->second.who,
                 double(now - owner->second.last_ns) / 1e9);
        owners_.erase(owner);
        owner = owners_.end();
    }
    if (c.op == FOVEA_CMD_SET_TARGET || c.op == FOVEA_CMD_NEUTRAL) {
        if (owner == owners_.end()) owners_.emplace(name, Owner{session, peer.describe(), now});
    } else if (c.op == FOVEA_CMD_RELEASE && owner != owners_.end() && owner->second.session == session) {
        owners_.erase(owner);
        owner = owners_.end();
    }
    if (owner != owners_.end() && owner->second.session == session) owner->second.last_ns = now; // any command feeds it
    r.status = clamp_note.empty() ? FOVEA_CMD_ACCEPTED : FOVEA_CMD_CLAMPED;
    r.command_seq = cmd.seq;
    r.axis_count = cmd.axis_count;
    for (uint32_t i = 0; i < cmd.axis_count; ++i) r.applied[i] = cmd.target[i];
    if (!clamp_note.empty()) set_reason(r, "clamped to the limits: " + clamp_note);
    return r;
}

nlohmann::json CommandRouter::actuator_json(const nlohmann::json& req, const Peer& peer, uint64_t session) {
    try {
        return actuator_fields(req, peer, session);
    } catch (const fields::BadField& e) {
        return error(e.what());
    }
}

nlohmann::json CommandRouter::actuator_fields(const nlohmann::json& req, const Peer& peer, uint64_t session) {
    fovea_command c{};
    c.magic = FOVEA_CMD_MAGIC;
    c.version = FOVEA_CMD_VERSION;
    c.size = sizeof c;
    if (!req.contains("device") || !req["device"].is_string())
        return error("\"device\" must be the name of a device (a string)");
    const std::string dev = req["device"];
    if (dev.empty() || dev.size() >= sizeof c.device) return error(fmt::format("no device named \"{}\"", dev));
    std::memcpy(c.device, dev.data(), dev.size());
    if (!req.contains("op") || !req["op"].is_string())
        return error("\"op\" must be one of \"set_target\", \"stop\", \"neutral\", \"release\", \"acquire\", "
                     "\"burst\", \"cue\"");
    const std::string op = req["op"];
    c.op = op == "set_target" ? uint16_t(FOVEA_CMD_SET_TARGET)
           : op == "stop"     ? uint16_t(FOVEA_CMD_STOP)
           : op == "neutral"  ? uint16_t(FOVEA_CMD_NEUTRAL)
           : op == "release"  ? uint16_t(FOVEA_CMD_RELEASE)
           : op == "acquire"  ? FOVEA_CMD_ACQUIRE
           : op == "burst"    ? FOVEA_CMD_BURST
           : op == "cue"      ? FOVEA_CMD_CUE
                              : 0;
    if (!c.op)
        return error(fmt::format("unknown op \"{}\" (known: set_target, stop, neutral, release, acquire, burst, cue)", op));
    // Numbers from JSON: fixed-length arrays of finite numbers.
    auto numbers = [&](const char* key, size_t n, double* out, bool required) -> std::string {
        if (!req.contains(key)) return required ? fmt::format("\"{}\" is required", key) : "";
        const auto& a = req[key];
        if (!a.is_array() || a.size() != n) return fmt::format("\"{}\" must be an array of {} numbers", key, n);
        for (size_t i = 0; i < n; ++i) {
            if (!a[i].is_number()) return fmt::format("\"{}\"[{}] is not a number", key, i);
            out[i] = a[i].get<double>();
        }
        return "";
    };
    if (c.op == FOVEA_CMD_BURST) {
        if (std::string bad = numbers("target", 2, c.target, true); !bad.empty()) return error(bad);
        c.target[2] = fields::optional_number(req, "peak_accel").value_or(0);
        c.target[3] = fields::optional_number(req, "duration").value_or(0);
        c.axis_count = 4;
    } else if (c.op == FOVEA_CMD_CUE) {
        std::string bad = numbers("specific_force", 3, c.target, true);
        if (bad.empty()) bad = numbers("angular_velocity", 3, c.target + 3, false);
        if (!bad.empty()) return error(bad);
        c.axis_count = 6;
    }
    if (c.op == FOVEA_CMD_SET_TARGET) {
        const auto& t = req.contains("target") ? req["target"] : nlohmann::json();
        if (!t.is_array() || t.empty() || t.size() > FOVEA_CMD_MAX_AXES)
            return error(fmt::format("\"target\" must be an array of 1 to {} numbers, one per axis", FOVEA_CMD_MAX_AXES));
        for (size_t i = 0; i < t.size(); ++i) {
            if (!t[i].is_number()) return error(fmt::format("\"target\"[{}] is not a number", i));
            c.target[i] = t[i].get<double>();
        }
        c.axis_count = uint32_t(t.size());
    }
    c.client_seq = fields::count(req, "client_seq", 0);
    fovea_command_reply r = execute(c, peer, session);
    nlohmann::json out{{"ok", r.status != FOVEA_CMD_REFUSED}, {"status", command_status_name(r.status)}};
    if (r.status == FOVEA_CMD_REFUSED) {
        out["error"] = r.reason;
        out["code"] = command_error_name(r.error);
        return out;
    }
    out["command_seq"] = r.command_seq;
    nlohmann::json applied = nlohmann::json::array();
    for (uint32_t i = 0; i < r.axis_count; ++i) applied.push_back(r.applied[i]);
    out["applied"] = applied;
    if (r.reason[0]) out["reason"] = r.reason;
    return out;
}

nlohmann::json CommandRouter::text_json(const nlohmann::json& req) {
    try {
        return text_fields(req);
    } catch (const fields::BadField& e) {
        return error(e.what());
    }
}

nlohmann::json CommandRouter::text_fields(const nlohmann::json& req) {
    const std::string name = fields::text(req, "name", "");
    DeviceRunner* dev = find(name);
    if (!dev) return error(fmt::format("no device named \"{}\"", name));
    if (!dev->declared().text_commands) return error(fmt::format("device \"{}\" has no command channel", name));
    if (req.contains("send")) {
        std::string line = fields::text(req, "send", "");
        DeviceCommand c;
        if (line.empty() || line.size() >= sizeof c.text - 1 || line.size() > 1024 ||
            line.find_first_of("\r\n") != std::string::npos || line.find('\0') != std::string::npos)
            return error("\"send\" must be one line of 1 to 1024 characters");
        if (!dev->streaming()) return error(fmt::format("device \"{}\" is not streaming: line not sent", name));
        c.op = DeviceCommand::Text;
        std::memcpy(c.text, line.data(), line.size());
        c.seq = dev->next_command_seq();
        if (!dev->submit(c)) {
            dev->unuse_command_seq();
            return error(fmt::format("device \"{}\" is not taking commands (queue full)", name));
        }
        return {{"ok", true}, {"command_seq", c.seq}};
    }
    nlohmann::json msgs = nlohmann::json::array();
    for (auto& m : dev->take_messages(DeviceRunner::kMaxMessages)) msgs.push_back(std::move(m));
    return {{"ok", true}, {"messages", msgs}, {"dropped", dev->messages_dropped()}};
}

void CommandRouter::session_closed(uint64_t session) {
    for (auto it = owners_.begin(); it != owners_.end();) {
        if (it->second.session != session) {
            ++it;
            continue;
        }
        if (DeviceRunner* dev = find(it->first)) {
            DeviceCommand hold;
            hold.op = DeviceCommand::Stop;
            hold.seq = dev->next_command_seq();
            if (!dev->submit(hold)) dev->unuse_command_seq();
            log_info("actuator {}: its controller ({}) went away; holding", it->first, it->second.who);
        }
        it = owners_.erase(it);
    }
}

} // namespace fovea

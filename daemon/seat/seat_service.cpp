#include "seat_service.h"

#include <sys/epoll.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <thread>

#include <fmt/format.h>

#include "../device_runner.h"
#include "../log.h"
#include "burst_profile.h"
#include "envelope.h"
#include "foundation/clock.h"
#include "seat_link.h"

namespace fovea {

namespace {
constexpr double kMaxCueForce = 100.0; // m/s^2: beyond this a cue is garbage, not a vehicle
constexpr double kMaxCueRate = 20.0;   // rad/s

void set_reason(fovea_command_reply& r, const std::string& s) {
    std::snprintf(r.reason, sizeof r.reason, "%s", s.c_str());
}
fovea_command_reply refused(fovea_command_reply r, uint32_t err, const std::string& why) {
    r.status = FOVEA_CMD_REFUSED;
    r.error = err;
    r.command_seq = 0;
    r.axis_count = 0;
    set_reason(r, why);
    return r;
}
} // namespace

const char* seat_op_name(uint32_t op) {
    switch (op) {
    case FOVEA_CMD_ACQUIRE: return "acquire";
    case FOVEA_CMD_BURST: return "burst";
    case FOVEA_CMD_CUE: return "cue";
    default: return nullptr;
    }
}

SeatService::Slot& SeatService::slot(DeviceRunner& dev) {
    auto it = slots_.find(dev.name());
    if (it != slots_.end() && it->second.dev == &dev) return it->second;
    if (it != slots_.end()) { // a runner of a previous configuration
        loop_.remove(it->second.timer_fd);
        close(it->second.timer_fd);
        slots_.erase(it);
    }
    Slot& s = slots_[dev.name()];
    s.dev = &dev;
    s.timer_fd = timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK);
    if (s.timer_fd < 0) throw std::runtime_error(fmt::format("seat {}: timerfd_create: {}", dev.name(), strerror(errno)));
    const std::string name = dev.name();
    loop_.add(s.timer_fd, EPOLLIN, [this, name](uint32_t) {
        auto it = slots_.find(name);
        if (it == slots_.end()) return;
        uint64_t n;
        if (read(it->second.timer_fd, &n, sizeof n) != ssize_t(sizeof n) || !it->second.owner) return;
        ++it->second.watchdog_trips;
        end_lease(it->second, true, "fell silent");
    });
    return s;
}

// Any command from the controller re-arms its watchdog.
void SeatService::feed(Slot& s) {
    const double ms = s.dev->seat()->cfg.watchdog_ms;
    itimerspec t{};
    t.it_value.tv_sec = time_t(ms / 1000);
    t.it_value.tv_nsec = long(std::fmod(ms, 1000.0) * 1e6);
    timerfd_settime(s.timer_fd, 0, &t, nullptr);
}

void SeatService::end_lease(Slot& s, bool watchdog, const char* why) {
    SeatLink& link = *s.dev->seat();
    itimerspec off{};
    timerfd_settime(s.timer_fd, 0, &off, nullptr);
    if (watchdog)
        log_warn("seat {}: its controller ({}) {}: returning to neutral", s.dev->name(), s.who, why);
    s.owner = 0;
    s.who.clear();
    link.neutral_seq.store(s.dev->next_command_seq());
    link.neutral_epoch.fetch_add(1); // never lost, even with a full queue
    uint32_t f = link.daemon_flags.load() & ~uint32_t(FOVEA_SEAT_CONTROLLED | FOVEA_SEAT_LIMIT);
    if (watchdog) f |= FOVEA_SEAT_WATCHDOG;
    link.daemon_flags.store(f);
}

bool SeatService::push(DeviceRunner& dev, SeatLink& link, uint32_t kind, const double* v, double duration,
                       uint64_t seq) {
    SeatIntent in;
    in.kind = SeatIntent::Kind(kind);
    in.seq = seq;
    if (v) std::memcpy(in.v, v, sizeof in.v);
    in.duration_s = duration;
    in.epoch = link.neutral_epoch.load();
    (void)dev;
    if (in.kind == SeatIntent::Target || in.kind == SeatIntent::Cue) {
        link.put_latest(in);
        return true;
    }
    return link.intents.push(in);
}

fovea_command_reply SeatService::execute(const fovea_command& c, DeviceRunner& dev, const Peer& peer,
                                         uint64_t session, fovea_command_reply r) {
    SeatLink& link = *dev.seat();
    Slot& s = slot(dev);
    const std::string& name = dev.name();
    // Stop is an emergency stop: any operator, lease or not.
    if (c.op != FOVEA_CMD_STOP && s.owner && s.owner != session)
        return refused(r, FOVEA_CMD_EBUSY, fmt::format("seat \"{}\" is controlled by another connection ({}) until it "
                                                        "releases, disconnects or falls silent",
                                                        name, s.who));
    double v[6] = {0, 0, 0, 0, 0, 0};
    uint32_t kind = SeatIntent::Stop;
    double duration = 0;
    std::string note;
    bool limited = false;
    switch (c.op) {
    case FOVEA_CMD_ACQUIRE:
    case FOVEA_CMD_RELEASE: break;
    case FOVEA_CMD_STOP: kind = SeatIntent::Stop; break;
    case FOVEA_CMD_NEUTRAL: kind = SeatIntent::Neutral; break;
    case FOVEA_CMD_SET_TARGET:
    case FOVEA_CMD_BURST: {
        const uint32_t need = c.op == FOVEA_CMD_SET_TARGET ? 2 : 4;
        if (c.axis_count != need && !(c.op == FOVEA_CMD_BURST && c.axis_count == 2))
            return refused(r, FOVEA_CMD_EMALFORMED,
                           c.op == FOVEA_CMD_SET_TARGET
                               ? fmt::format("set_target for seat \"{}\" needs 2 values (pitch, roll), got {}", name,
                                             c.axis_count)
                               : fmt::format("burst needs pitch, roll[, peak_accel, duration], got {} values",
                                             c.axis_count));
        double att[2];
        if (c.op == FOVEA_CMD_SET_TARGET) { // in the device's axis order
            att[0] = c.target[link.axes.pitch];
            att[1] = c.target[link.axes.roll];
        } else {
            att[0] = c.target[0], att[1] = c.target[1];
        }
        EnvelopeCheck e = check_attitude(link.cfg, att);
        if (e.verdict == EnvelopeVerdict::Refused) return refused(r, FOVEA_CMD_EMALFORMED, e.reason);
        v[0] = e.applied[0], v[1] = e.applied[1];
        limited = e.verdict == EnvelopeVerdict::Clamped;
        note = e.reason;
        kind = SeatIntent::Target;
        if (c.op == FOVEA_CMD_BURST) {
            const double peak = c.axis_count > 2 ? c.target[2] : 0, dur = c.axis_count > 3 ? c.target[3] : 0;
            if (!std::isfinite(peak) || !std::isfinite(dur) || peak < 0 || dur < 0 || dur > kMaxBurstS)
                return refused(r, FOVEA_CMD_EMALFORMED,
                               fmt::format("burst peak_accel must be >= 0 deg/s^2 and duration 0..{} s", kMaxBurstS));
            const double from[2] = {link.setpoint[0].load(), link.setpoint[1].load()};
            BurstPlan b = plan_burst(link.cfg, from, v, peak, dur);
            if (!b.refused.empty()) return refused(r, FOVEA_CMD_EMALFORMED, b.refused);
            if (b.bounded) note += (note.empty() ? "" : "; ") + b.note;
            duration = b.duration_s;
            v[2] = duration; // echoed in applied[]
            kind = SeatIntent::Burst;
        }
        break;
    }
    case FOVEA_CMD_CUE: {
        for (int i = 0; i < 6; ++i) {
            const double x = c.target[i], lim = i < 3 ? kMaxCueForce : kMaxCueRate;
            if (!std::isfinite(x) || std::fabs(x) > lim)
                return refused(r, FOVEA_CMD_EMALFORMED,
                               fmt::format("cue value {} ({}) is not a finite number within +-{:g} {}", i,
                                           i < 3 ? "specific force" : "angular velocity", lim,
                                           i < 3 ? "m/s^2" : "rad/s"));
            v[i] = x;
        }
        kind = SeatIntent::Cue;
        break;
    }
    default:
        return refused(r, FOVEA_CMD_EMALFORMED, fmt::format("unknown op {} for seat \"{}\"", c.op, name));
    }

    const uint64_t seq = dev.next_command_seq();
    const bool moves = c.op != FOVEA_CMD_ACQUIRE && c.op != FOVEA_CMD_RELEASE;
    if (c.op == FOVEA_CMD_RELEASE) {
        if (s.owner == session) end_lease(s, false, "released");
    } else if (moves && !push(dev, link, kind, v, duration, seq)) {
        dev.unuse_command_seq();
        return refused(r, FOVEA_CMD_EQUEUE, fmt::format("seat \"{}\" is not taking commands (queue full)", name));
    }
    if (c.op != FOVEA_CMD_STOP && c.op != FOVEA_CMD_RELEASE) {
        if (!s.owner) {
            s.owner = session;
            s.who = peer.describe();
            log_info("seat {}: controlled by {}", name, s.who);
        }
        feed(s);
        uint32_t f = (link.daemon_flags.load() | FOVEA_SEAT_CONTROLLED) & ~uint32_t(FOVEA_SEAT_WATCHDOG);
        if (c.op == FOVEA_CMD_SET_TARGET || c.op == FOVEA_CMD_BURST)
            f = limited ? (f | FOVEA_SEAT_LIMIT) : (f & ~uint32_t(FOVEA_SEAT_LIMIT));
        link.daemon_flags.store(f);
    }
    r.status = note.empty() ? FOVEA_CMD_ACCEPTED : FOVEA_CMD_CLAMPED;
    r.command_seq = seq;
    r.axis_count = c.op == FOVEA_CMD_BURST ? 3 : c.op == FOVEA_CMD_SET_TARGET ? 2 : c.op == FOVEA_CMD_CUE ? 6 : 0;
    for (uint32_t i = 0; i < r.axis_count; ++i) r.applied[i] = v[i];
    if (c.op == FOVEA_CMD_SET_TARGET) { // back in the device's axis order
        r.applied[link.axes.pitch] = v[0];
        r.applied[link.axes.roll] = v[1];
    }
    set_reason(r, note);
    return r;
}

void SeatService::session_closed(uint64_t session) {
    for (auto& [name, s] : slots_)
        if (s.owner && s.owner == session) end_lease(s, true, "disconnected");
}

void SeatService::devices_replaced() {
    for (auto& [name, s] : slots_) {
        loop_.remove(s.timer_fd);
        close(s.timer_fd);
    }
    slots_.clear();
}

void SeatService::all_to_neutral(const std::vector<std::unique_ptr<DeviceRunner>>& devices, const char* why,
                                 const std::function<void()>& keep_alive) {
    double wait_s = 0;
    for (const auto& d : devices) {
        SeatLink* link = d->seat();
        if (!link) continue;
        Slot& s = slot(*d);
        if (s.owner) log_info("seat {}: {}: the lease of {} ends", d->name(), why, s.who);
        end_lease(s, false, why);
        if (link->shaping.load() && d->streaming()) wait_s = std::max(wait_s, link->cfg.exit_timeout_s);
    }
    if (wait_s <= 0) return;
    const int64_t deadline = mono_ns() + int64_t(wait_s * 1e9);
    for (;;) {
        bool all = true;
        for (const auto& d : devices)
            if (SeatLink* l = d->seat(); l && l->shaping.load() && d->streaming() && !l->at_neutral.load())
                all = false; // a lost seat has no ticks to wait for
        if (all) return;
        if (mono_ns() > deadline) {
            log_warn("{}: a seat did not reach neutral within its exit_timeout_s; stopping anyway", why);
            return;
        }
        if (keep_alive) keep_alive();
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
}

nlohmann::json SeatService::describe(const DeviceRunner& dev) const {
    const SeatLink* link = dev.seat();
    if (!link) return nullptr;
    auto it = slots_.find(dev.name());
    const bool owned = it != slots_.end() && it->second.dev == &dev && it->second.owner;
    nlohmann::json env = nlohmann::json::object();
    for (int i = 0; i < 2; ++i) {
        const SeatAxisLimit& a = link->cfg.axis[i];
        env[kSeatAxisName[i]] = {{"min_deg", a.min}, {"max_deg", a.max}, {"max_rate_dps", a.max_rate},
                                 {"max_accel_dps2", a.max_accel}, {"neutral_deg", a.neutral}};
    }
    return {{"controller", owned ? it->second.who : ""},
            {"controlled", owned},
            {"watchdog_ms", link->cfg.watchdog_ms},
            {"watchdog_trips", it != slots_.end() ? it->second.watchdog_trips : 0},
            {"out_of_envelope", link->cfg.out_of_envelope == OutOfEnvelope::Clamp ? "clamp" : "refuse"},
            {"envelope", env},
            {"setpoint_deg", {link->setpoint[0].load(), link->setpoint[1].load()}},
            {"at_neutral", link->at_neutral.load()},
            {"shaping", link->shaping.load()}}; // taking setpoints (false until its first measured attitude)
}

} // namespace fovea

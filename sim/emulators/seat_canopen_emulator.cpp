#include "seat_canopen_emulator.h"

#include <poll.h>

#include <algorithm>
#include <cmath>

#include "fovea_seat.h"
#include "foundation/clock.h"

namespace fovea::sim {

using namespace seat_canopen;

namespace {
constexpr uint32_t key(uint16_t index, uint8_t sub) { return (uint32_t(index) << 8) | sub; }

// Abort codes (CiA 301).
constexpr uint32_t kNoObject = 0x06020000, kReadOnly = 0x06010002, kCannotMap = 0x06040041, kRange = 0x06090030,
                   kLength = 0x06070010, kState = 0x08000022;

int size_of(uint32_t k) {
    switch (k) {
    case key(0x1001, 0): case key(kModesOfOperation, 0): case key(kModesDisplay, 0): case key(kInterpolationPeriod, 1):
    case key(kInterpolationPeriod, 2): case key(kRpdo1Map, 0): case key(kTpdo1Map, 0): case key(kRpdo1Comm, 2):
    case key(kTpdo1Comm, 2): case key(0x1016, 0):
        return 1;
    case key(kControlword, 0): case key(kStatusword, 0): case key(kProducerHeartbeat, 0): case key(kTpdo1Comm, 5):
        return 2;
    default: return 4;
    }
}

bool read_only(uint32_t k) {
    return k == key(0x1000, 0) || k == key(kStatusword, 0) || k == key(kPositionActual, 0) ||
           k == key(kModesDisplay, 0) || k == key(0x6502, 0) || k == key(0x1001, 0);
}
} // namespace

SeatCanopenEmulator::SeatCanopenEmulator(const SeatCanopenEmuOptions& o) : o_(o), dev_(o.seat) {
    for (int i = 0; i < 2; ++i) {
        Node& n = nodes_[i];
        n.id = uint8_t(o_.node + i);
        const int32_t lim = int32_t(std::lround(60 * o_.counts_per_deg));
        n.od = {{key(0x1000, 0), 0x00020192u}, {key(0x1001, 0), 0}, {key(kProducerHeartbeat, 0), 0},
                {key(0x1016, 0), 1}, {key(kConsumerHeartbeat, 1), 0}, {key(0x6502, 0), 0x81u},
                {key(kModesOfOperation, 0), 0}, {key(kInterpolationPeriod, 1), 10}, {key(kInterpolationPeriod, 2), 0xFDu},
                {key(kSoftwareLimit, 1), uint32_t(-lim)}, {key(kSoftwareLimit, 2), uint32_t(lim)},
                {key(kRpdo1Comm, 1), kRpdo1 + n.id}, {key(kRpdo1Comm, 2), 255}, {key(kRpdo1Map, 0), 2},
                {key(kRpdo1Map, 1), 0x60400010u}, {key(kRpdo1Map, 2), 0x607A0020u},
                {key(kTpdo1Comm, 1), kTpdo1 + n.id}, {key(kTpdo1Comm, 2), 255}, {key(kTpdo1Comm, 5), 0},
                {key(kTpdo1Map, 0), 2}, {key(kTpdo1Map, 1), 0x60410010u}, {key(kTpdo1Map, 2), 0x60640020u},
                {key(kControlword, 0), 0}, {key(kTargetPosition, 0), 0}};
    }
}

SeatCanopenEmulator::~SeatCanopenEmulator() = default;

void SeatCanopenEmulator::start() { listen_ = std::make_unique<UnixCanListener>(o_.bus); }

uint32_t SeatCanopenEmulator::od(const Node& n, uint16_t index, uint8_t sub) const {
    auto it = n.od.find(key(index, sub));
    return it == n.od.end() ? 0 : it->second;
}

void SeatCanopenEmulator::send(const CanFrame& f) {
    if (!host_) return;
    try {
        host_->send(f);
    } catch (const std::exception&) {
        host_.reset(); // the host went; wait for the next one
    }
}

uint16_t SeatCanopenEmulator::statusword(const Node& n, int axis) const {
    const SeatModelState& s = dev_.model().state();
    uint16_t w = statusword_bits(n.state);
    if (std::fabs(s.pos[axis] - s.target[axis]) < 0.2) w |= kSwTargetReached;
    if (s.limit) w |= kSwInternalLimit;
    if (n.ack) w |= kSwSetpointAck;
    if (s.estop) w |= 1u << 14;
    if (s.homed) w |= 1u << 15;
    return w;
}

void SeatCanopenEmulator::send_tpdo(Node& n, int axis) {
    if (n.nmt != kOperational || (od(n, kTpdo1Comm, 1) & 0x80000000u)) return;
    const int32_t pos = int32_t(std::lround(dev_.model().state().pos[axis] * o_.counts_per_deg));
    const CanFrame f = tpdo1(n.id, {statusword(n, axis), pos});
    const SeatFaults& fl = o_.seat.faults;
    if (dev_.drop_this()) return;
    if (fl.reply_delay_ms > 0) late_.emplace_back(mono_ns() + int64_t(fl.reply_delay_ms) * 1'000'000, f);
    else send(f);
}

void SeatCanopenEmulator::fault(Node& n, uint16_t code) {
    n.state = State402::Fault;
    n.od[key(0x1001, 0)] = 0x01; // generic error
    send(emcy(n.id, code, 0x01));
    dev_.model().fault(code);
    dev_.model().set_enabled(false);
}

void SeatCanopenEmulator::controlword(Node& n, int, uint16_t cw) {
    n.od[key(kControlword, 0)] = cw;
    const bool rising_reset = (cw & kCwFaultReset) && !(n.last_cw & kCwFaultReset);
    if (n.state == State402::Fault) {
        if (rising_reset) {
            n.state = State402::SwitchOnDisabled;
            n.od[key(0x1001, 0)] = 0;
            send(emcy(n.id, 0x0000, 0)); // error reset
            if (nodes_[0].state != State402::Fault && nodes_[1].state != State402::Fault) dev_.model().fault(0);
            watchdog_fired_ = false;
        }
    } else if (n.state != State402::FaultReactionActive) {
        n.state = next_state(n.state, cw);
        if (n.state == State402::OperationEnabled && dev_.model().state().estop) n.state = State402::QuickStopActive;
    }
    // PP: a rising edge on bit 4 takes the new set-point (acknowledged on bit 12).
    const bool pp = int8_t(od(n, kModesOfOperation, 0)) == kModePP;
    if (pp && n.state == State402::OperationEnabled && (cw & kCwNewSetpoint) && !(n.last_cw & kCwNewSetpoint)) {
        n.ack = true;
        n.od[key(kTargetPosition, 0)] = uint32_t(n.rpdo_target);
        const double p = int32_t(od(nodes_[0], kTargetPosition, 0)) / o_.counts_per_deg;
        const double r = int32_t(od(nodes_[1], kTargetPosition, 0)) / o_.counts_per_deg;
        dev_.model().set_target(p, r);
    }
    if (!(cw & kCwNewSetpoint)) n.ack = false;
    n.last_cw = cw;
    dev_.model().set_enabled(nodes_[0].state == State402::OperationEnabled && nodes_[1].state == State402::OperationEnabled);
}

void SeatCanopenEmulator::sdo(Node& n, const Sdo& s, int64_t now) {
    const uint32_t k = key(s.index, s.sub);
    auto reply = [&](const CanFrame& f) {
        if (dev_.drop_this()) return;
        const int d = o_.seat.faults.reply_delay_ms;
        if (d > 0) late_.emplace_back(now + int64_t(d) * 1'000'000, f);
        else send(f);
    };
    auto abort = [&](uint32_t code) { reply(sdo_abort(n.id, s.index, s.sub, code, true)); };
    if (s.kind == Sdo::Upload) {
        uint32_t v = 0;
        if (k == key(kStatusword, 0)) v = statusword(n, n.id - o_.node);
        else if (k == key(kPositionActual, 0))
            v = uint32_t(int32_t(std::lround(dev_.model().state().pos[n.id - o_.node] * o_.counts_per_deg)));
        else if (k == key(kModesDisplay, 0)) v = od(n, kModesOfOperation, 0);
        else if (auto it = n.od.find(k); it != n.od.end()) v = it->second;
        else return abort(kNoObject);
        return reply(sdo_upload_reply(n.id, s.index, s.sub, v, size_of(k)));
    }
    if (s.kind != Sdo::Download) return;
    if (k == key(kModesDisplay, 0) || k == key(kStatusword, 0) || k == key(kPositionActual, 0) || read_only(k))
        return abort(n.od.count(k) || k == key(kModesDisplay, 0) ? kReadOnly : kNoObject);
    if (!n.od.count(k)) return abort(kNoObject);
    if (s.size && s.size != size_of(k)) return abort(kLength);
    const uint32_t v = s.value;
    const bool rpdo_on = !(od(n, kRpdo1Comm, 1) & 0x80000000u), tpdo_on = !(od(n, kTpdo1Comm, 1) & 0x80000000u);
    if (s.index == kModesOfOperation && int8_t(v) != kModePP && int8_t(v) != kModeCSP) return abort(kRange);
    if (s.index == kRpdo1Map || s.index == kTpdo1Map) {
        // Mapping changes only while the PDO is off (CiA 301), and only the
        // objects this drive can map, in the seat's order.
        if ((s.index == kRpdo1Map && rpdo_on) || (s.index == kTpdo1Map && tpdo_on)) return abort(kState);
        const uint32_t want[2][3] = {{0, 0x60400010u, 0x607A0020u}, {0, 0x60410010u, 0x60640020u}};
        if (s.sub == 0 && v > 2) return abort(kRange);
        if (s.sub > 0 && v != want[s.index == kTpdo1Map][s.sub]) return abort(kCannotMap);
    }
    if ((s.index == kRpdo1Comm || s.index == kTpdo1Comm) && s.sub == 1 &&
        (v & 0x7FFu) != (s.index == kRpdo1Comm ? kRpdo1 : kTpdo1) + n.id)
        return abort(kRange);
    n.od[k] = v;
    if (s.index == kControlword) controlword(n, n.id - o_.node, uint16_t(v));
    reply(sdo_download_ack(n.id, s.index, s.sub));
}

void SeatCanopenEmulator::on_sync(int64_t) {
    for (int i = 0; i < 2; ++i) {
        Node& n = nodes_[i];
        const bool csp = int8_t(od(n, kModesOfOperation, 0)) == kModeCSP;
        if (csp && n.nmt == kOperational && n.state == State402::OperationEnabled) n.od[key(kTargetPosition, 0)] = uint32_t(n.rpdo_target);
    }
    const bool csp0 = int8_t(od(nodes_[0], kModesOfOperation, 0)) == kModeCSP;
    if (csp0 && nodes_[0].state == State402::OperationEnabled && nodes_[1].state == State402::OperationEnabled) {
        double t[2];
        for (int i = 0; i < 2; ++i) {
            // The drive's own software limits (0x607D) bound the target.
            const int32_t lo = int32_t(od(nodes_[i], kSoftwareLimit, 1)), hi = int32_t(od(nodes_[i], kSoftwareLimit, 2));
            t[i] = std::clamp(int32_t(od(nodes_[i], kTargetPosition, 0)), lo, hi) / o_.counts_per_deg;
        }
        dev_.model().set_target(t[0], t[1]);
    }
    for (int i = 0; i < 2; ++i)
        if (od(nodes_[i], kTpdo1Comm, 2) <= 240) send_tpdo(nodes_[i], i); // synchronous
}

void SeatCanopenEmulator::frame(const CanFrame& f, int64_t now) {
    ++frames_in_;
    if (log_.size() < 200000) log_.push_back(f);
    if (f.id == kNmt && f.len == 2) {
        for (Node& n : nodes_) {
            if (f.data[1] != 0 && f.data[1] != n.id) continue;
            switch (f.data[0]) {
            case kNmtStart: n.nmt = kOperational; break;
            case kNmtStop: n.nmt = kStopped; break;
            case kNmtPreOp: n.nmt = kPreOperational; break;
            case kNmtResetNode:
            case kNmtResetComm:
                send(heartbeat(n.id, kBootUp));
                n.nmt = kPreOperational;
                break;
            default: break;
            }
        }
        return;
    }
    if (f.id == kSync) {
        dev_.host_frame(now);
        on_sync(now);
        return;
    }
    if (auto h = parse_heartbeat(f)) {
        const uint32_t c = od(nodes_[0], kConsumerHeartbeat, 1);
        if (h->node == (c >> 16)) last_host_hb_ = now, host_hb_seen_ = true;
        return;
    }
    for (int i = 0; i < 2; ++i) {
        Node& n = nodes_[i];
        if (auto s = parse_sdo(f); s && f.id == kSdoRx + n.id && n.nmt != kStopped) {
            dev_.host_frame(now);
            return sdo(n, *s, now);
        }
        if (auto p = parse_rpdo1(f, n.id); p && n.nmt == kOperational && !(od(n, kRpdo1Comm, 1) & 0x80000000u)) {
            dev_.host_frame(now);
            n.rpdo_target = p->target;
            controlword(n, i, p->controlword);
            return;
        }
    }
}

void SeatCanopenEmulator::periodic(int64_t now) {
    const SeatModelState& s = dev_.model().state();
    for (int i = 0; i < 2; ++i) {
        Node& n = nodes_[i];
        const uint32_t hb = od(n, kProducerHeartbeat, 0);
        if (hb && now - n.last_heartbeat_sent >= int64_t(hb) * 1'000'000) {
            send(heartbeat(n.id, n.nmt));
            n.last_heartbeat_sent = now;
        }
        const uint32_t ev = od(n, kTpdo1Comm, 5);
        if (od(n, kTpdo1Comm, 2) > 240 && ev && now - n.last_event >= int64_t(ev) * 1'000'000) {
            send_tpdo(n, i);
            n.last_event = now;
        }
        if (s.estop && n.state == State402::OperationEnabled) n.state = State402::QuickStopActive;
        // The schedule's drive fault: EMCY once per node.
        if (s.fault && !n.fault_reported && n.state != State402::Fault && !watchdog_fired_) {
            n.fault_reported = true;
            fault(n, uint16_t(s.fault_code));
        }
        // Heartbeat-consumer fault reaction: at neutral, the drive faults.
        if (n.state == State402::FaultReactionActive && std::fabs(s.pos[0]) < 0.5 && std::fabs(s.pos[1]) < 0.5)
            fault(n, 0x8130);
    }
    // Heartbeat consumer: the host fell silent -> neutral, then Fault.
    const uint32_t c = od(nodes_[0], kConsumerHeartbeat, 1);
    const int64_t limit = int64_t(c & 0xFFFFu) * 1'000'000;
    if (limit > 0 && host_hb_seen_ && !watchdog_fired_ && now - last_host_hb_ > limit) {
        watchdog_fired_ = true;
        dev_.model().watchdog_trip();
        for (Node& n : nodes_) {
            send(emcy(n.id, 0x8130, 0x11)); // heartbeat error (communication)
            if (n.state != State402::Fault) n.state = State402::FaultReactionActive;
        }
    }
}

void SeatCanopenEmulator::run(const std::atomic<bool>& stop) {
    const int64_t t0 = mono_ns(), period = int64_t(1e9 / o_.seat.rate_hz);
    dev_.begin(t0);
    int64_t next = t0;
    while (!stop.load()) {
        if (!host_) {
            host_ = listen_->accept(20);
            if (host_)
                for (Node& n : nodes_) send(heartbeat(n.id, kBootUp)), n.nmt = kPreOperational;
        }
        if (host_) {
            CanFrame f;
            int64_t t = 0;
            const int wait = int(std::clamp<int64_t>((next - mono_ns()) / 1'000'000, 0, 5));
            try {
                while (host_ && host_->recv(f, wait, &t)) {
                    if (!dev_.comm_lost(t)) frame(f, t);
                    if (mono_ns() >= next) break;
                }
            } catch (const std::exception&) {
                host_.reset(); // hung up: the drives stay as they are (heartbeat consumer decides)
            }
        }
        const int64_t now = mono_ns();
        for (size_t i = 0; i < late_.size();)
            if (late_[i].first <= now) send(late_[i].second), late_.erase(late_.begin() + long(i));
            else ++i;
        if (now >= next) {
            if (!dev_.tick(now)) break;
            if (!dev_.comm_lost(now)) {
                periodic(now);
                if (dev_.garbage_now(now) && host_) {
                    // Malformed frames on the seat's own identifiers: a TPDO of
                    // the wrong length, an SDO answer with a bad command byte.
                    CanFrame g = tpdo1(nodes_[0].id, {0xFFFF, 0x7FFFFFFF});
                    g.len = 3;
                    send(g);
                    CanFrame h = sdo_upload_reply(nodes_[1].id, kStatusword, 0, 0, 2);
                    h.data[0] = 0xE1;
                    send(h);
                }
            }
            next += period;
            if (now - next > 100'000'000) next = now + period;
        }
    }
}

} // namespace fovea::sim

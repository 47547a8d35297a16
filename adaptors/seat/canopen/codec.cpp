#include "canopen/codec.h"

#include "fovea_seat.h"

namespace fovea::seat_canopen {

namespace {
void put16(uint8_t* p, uint16_t v) { p[0] = uint8_t(v), p[1] = uint8_t(v >> 8); }
void put32(uint8_t* p, uint32_t v) { put16(p, uint16_t(v)), put16(p + 2, uint16_t(v >> 16)); }
uint16_t get16(const uint8_t* p) { return uint16_t(p[0] | (p[1] << 8)); }
uint32_t get32(const uint8_t* p) { return get16(p) | (uint32_t(get16(p + 2)) << 16); }

CanFrame sdo_frame(uint32_t id, uint8_t cmd, uint16_t index, uint8_t sub, uint32_t value) {
    CanFrame f;
    f.id = id;
    f.len = 8;
    f.data[0] = cmd;
    put16(f.data + 1, index);
    f.data[3] = sub;
    put32(f.data + 4, value);
    return f;
}
uint32_t mask(uint32_t v, int size) { return size >= 4 ? v : v & ((1u << (8 * size)) - 1u); }
} // namespace

CanFrame nmt(NmtCommand cmd, uint8_t node) {
    CanFrame f;
    f.id = kNmt;
    f.len = 2;
    f.data[0] = cmd, f.data[1] = node;
    return f;
}

CanFrame sync() {
    CanFrame f;
    f.id = kSync;
    return f;
}

CanFrame heartbeat(uint8_t node, NmtState s) {
    CanFrame f;
    f.id = kHeartbeat + node;
    f.len = 1;
    f.data[0] = s;
    return f;
}

CanFrame emcy(uint8_t node, uint16_t code, uint8_t reg) {
    CanFrame f;
    f.id = kEmcy + node;
    f.len = 8;
    put16(f.data, code);
    f.data[2] = reg;
    return f;
}

// Expedited: command byte 0x23 | (4 - size) << 2 (0x2F, 0x2B, 0x27, 0x23).
CanFrame sdo_download(uint8_t node, uint16_t index, uint8_t sub, uint32_t value, int size) {
    return sdo_frame(kSdoRx + node, uint8_t(0x23 | ((4 - size) << 2)), index, sub, mask(value, size));
}
CanFrame sdo_upload(uint8_t node, uint16_t index, uint8_t sub) { return sdo_frame(kSdoRx + node, 0x40, index, sub, 0); }
CanFrame sdo_download_ack(uint8_t node, uint16_t index, uint8_t sub) {
    return sdo_frame(kSdoTx + node, 0x60, index, sub, 0);
}
CanFrame sdo_upload_reply(uint8_t node, uint16_t index, uint8_t sub, uint32_t value, int size) {
    return sdo_frame(kSdoTx + node, uint8_t(0x43 | ((4 - size) << 2)), index, sub, mask(value, size));
}
CanFrame sdo_abort(uint8_t node, uint16_t index, uint8_t sub, uint32_t code, bool from_server) {
    return sdo_frame((from_server ? kSdoTx : kSdoRx) + node, 0x80, index, sub, code);
}

std::optional<Sdo> parse_sdo(const CanFrame& f) {
    const bool request = f.id > kSdoRx && f.id <= kSdoRx + 127, reply = f.id > kSdoTx && f.id <= kSdoTx + 127;
    if ((!request && !reply) || f.len != 8) return std::nullopt;
    Sdo s{};
    s.node = uint8_t(f.id - (request ? kSdoRx : kSdoTx));
    s.index = get16(f.data + 1);
    s.sub = f.data[3];
    s.value = get32(f.data + 4);
    const uint8_t c = f.data[0];
    const int ccs = c >> 5;
    const bool expedited = (c & 0x02) != 0, sized = (c & 0x01) != 0;
    const int size = sized ? 4 - ((c >> 2) & 3) : 0;
    if (c == 0x80) {
        s.kind = Sdo::Abort;
        return s;
    }
    if (request && ccs == 1 && expedited) s.kind = Sdo::Download; // initiate download
    else if (request && ccs == 2) s.kind = Sdo::Upload;           // initiate upload
    else if (reply && ccs == 3) s.kind = Sdo::DownloadAck;
    else if (reply && ccs == 2 && expedited) s.kind = Sdo::UploadReply;
    else return std::nullopt; // segmented or block transfers: not the seat's
    // An upload request and a download acknowledge carry no data: their
    // last four bytes are reserved, not a value.
    const bool data = s.kind == Sdo::Download || s.kind == Sdo::UploadReply;
    s.size = data ? size : 0;
    if (!data) s.value = 0;
    else if (size) s.value = mask(s.value, size);
    return s;
}

std::optional<Emcy> parse_emcy(const CanFrame& f) {
    if (f.id <= kEmcy || f.id > kEmcy + 127 || f.len != 8) return std::nullopt;
    return Emcy{uint8_t(f.id - kEmcy), get16(f.data), f.data[2]};
}

std::optional<Heartbeat> parse_heartbeat(const CanFrame& f) {
    if (f.id <= kHeartbeat || f.id > kHeartbeat + 127 || f.len != 1) return std::nullopt;
    const uint8_t s = f.data[0] & 0x7F;
    if (s != kBootUp && s != kStopped && s != kOperational && s != kPreOperational) return std::nullopt;
    return Heartbeat{uint8_t(f.id - kHeartbeat), NmtState(s)};
}

CanFrame rpdo1(uint8_t node, const Rpdo1& p) {
    CanFrame f;
    f.id = kRpdo1 + node;
    f.len = 6;
    put16(f.data, p.controlword);
    put32(f.data + 2, uint32_t(p.target));
    return f;
}
std::optional<Rpdo1> parse_rpdo1(const CanFrame& f, uint8_t node) {
    if (f.id != kRpdo1 + node || f.len != 6) return std::nullopt;
    return Rpdo1{get16(f.data), int32_t(get32(f.data + 2))};
}
CanFrame tpdo1(uint8_t node, const Tpdo1& p) {
    CanFrame f;
    f.id = kTpdo1 + node;
    f.len = 6;
    put16(f.data, p.statusword);
    put32(f.data + 2, uint32_t(p.position));
    return f;
}
std::optional<Tpdo1> parse_tpdo1(const CanFrame& f, uint8_t node) {
    if (f.id != kTpdo1 + node || f.len != 6) return std::nullopt;
    return Tpdo1{get16(f.data), int32_t(get32(f.data + 2))};
}

const char* state_name(State402 s) {
    switch (s) {
    case State402::NotReady: return "not ready to switch on";
    case State402::SwitchOnDisabled: return "switch on disabled";
    case State402::ReadyToSwitchOn: return "ready to switch on";
    case State402::SwitchedOn: return "switched on";
    case State402::OperationEnabled: return "operation enabled";
    case State402::QuickStopActive: return "quick stop active";
    case State402::FaultReactionActive: return "fault reaction active";
    case State402::Fault: return "fault";
    }
    return "?";
}

// ros_canopen State402::read: mask 0x4F/0x6F (d=6 q=5 f=3 o=2 s=1 r=0).
State402 decode_statusword(uint16_t sw) {
    if ((sw & 0x4F) == 0x00) return State402::NotReady;
    if ((sw & 0x4F) == 0x40) return State402::SwitchOnDisabled;
    if ((sw & 0x6F) == 0x21) return State402::ReadyToSwitchOn;
    if ((sw & 0x6F) == 0x23) return State402::SwitchedOn;
    if ((sw & 0x6F) == 0x27) return State402::OperationEnabled;
    if ((sw & 0x6F) == 0x07) return State402::QuickStopActive;
    if ((sw & 0x4F) == 0x0F) return State402::FaultReactionActive;
    if ((sw & 0x4F) == 0x08) return State402::Fault;
    return State402::NotReady;
}

uint16_t statusword_bits(State402 s) {
    switch (s) {
    case State402::NotReady: return 0x00;
    case State402::SwitchOnDisabled: return 0x40;
    case State402::ReadyToSwitchOn: return 0x21;
    case State402::SwitchedOn: return 0x23;
    case State402::OperationEnabled: return 0x27;
    case State402::QuickStopActive: return 0x07;
    case State402::FaultReactionActive: return 0x0F;
    case State402::Fault: return 0x08;
    }
    return 0;
}

uint16_t controlword_toward_enabled(State402 s, bool previous_was_fault_reset) {
    switch (s) {
    case State402::Fault:
        // Bit 7 acts on its rising edge: 0 first if it is already high.
        return previous_was_fault_reset ? 0x0000 : kCwFaultReset;
    case State402::SwitchOnDisabled: return kCwShutdown;
    case State402::ReadyToSwitchOn: return kCwSwitchOn;
    case State402::SwitchedOn:
    case State402::OperationEnabled: return kCwEnableOperation;
    case State402::QuickStopActive: return kCwDisableVoltage; // -> switch on disabled, then up again
    case State402::NotReady:
    case State402::FaultReactionActive: return kCwDisableVoltage; // the drive moves on by itself
    }
    return 0;
}

// CiA 402 transitions 2..12, 15 on the controlword's command bits.
State402 next_state(State402 s, uint16_t cw) {
    const bool so = cw & 1, ev = cw & 2, qs = cw & 4, eo = cw & 8, fr = cw & 0x80;
    const bool shutdown = !so && ev && qs, switch_on = so && ev && qs && !eo, enable = so && ev && qs && eo;
    const bool disable_voltage = !ev, quick_stop = ev && !qs;
    switch (s) {
    case State402::Fault: return fr ? State402::SwitchOnDisabled : s; // (rising edge: the caller checks)
    case State402::SwitchOnDisabled: return shutdown ? State402::ReadyToSwitchOn : s;
    case State402::ReadyToSwitchOn:
        if (switch_on || enable) return State402::SwitchedOn;
        if (disable_voltage || quick_stop) return State402::SwitchOnDisabled;
        return s;
    case State402::SwitchedOn:
        if (enable) return State402::OperationEnabled;
        if (shutdown) return State402::ReadyToSwitchOn;
        if (disable_voltage || quick_stop) return State402::SwitchOnDisabled;
        return s;
    case State402::OperationEnabled:
        if (switch_on) return State402::SwitchedOn;
        if (shutdown) return State402::ReadyToSwitchOn;
        if (disable_voltage) return State402::SwitchOnDisabled;
        if (quick_stop) return State402::QuickStopActive;
        return s;
    case State402::QuickStopActive: return disable_voltage ? State402::SwitchOnDisabled : s;
    case State402::NotReady: return State402::SwitchOnDisabled;
    case State402::FaultReactionActive: return State402::Fault;
    }
    return s;
}

bool take_frame(DriveFeedback& d, uint8_t node, const CanFrame& f, int64_t t) {
    if (auto p = parse_tpdo1(f, node)) {
        d.statusword = p->statusword;
        d.state = decode_statusword(p->statusword);
        d.position = p->position;
        d.have_position = true;
        d.last_tpdo = t;
        d.fresh = true;
        // Back in Operation enabled without the fault bit: the EMCY is over.
        if (d.state == State402::OperationEnabled && d.emcy && !(p->statusword & 0x08)) d.emcy = 0;
        return true;
    }
    if (auto e = parse_emcy(f); e && e->node == node) {
        d.emcy = e->code; // 0x0000 = error reset / no error
        return true;
    }
    if (auto h = parse_heartbeat(f); h && h->node == node) {
        d.last_heartbeat = t;
        return true;
    }
    return false;
}

namespace {
bool sw_bit(uint16_t sw, int b) { return b >= 0 && b < 16 && ((sw >> b) & 1u); }
} // namespace

SeatStatus seat_status(const DriveFeedback (&drives)[2], int homed_bit, int estop_bit) {
    SeatStatus s;
    bool enabled = true, homed = true;
    for (const DriveFeedback& d : drives) {
        enabled = enabled && d.state == State402::OperationEnabled;
        if (d.state == State402::Fault || d.state == State402::FaultReactionActive || d.emcy) s.flags |= FOVEA_SEAT_FAULT;
        if (d.statusword & kSwInternalLimit) s.flags |= FOVEA_SEAT_LIMIT;
        if (d.state == State402::QuickStopActive || sw_bit(d.statusword, estop_bit)) s.flags |= FOVEA_SEAT_ESTOP;
        homed = homed && sw_bit(d.statusword, homed_bit);
        if (d.emcy && !s.fault_code) s.fault_code = d.emcy;
    }
    if (enabled) s.flags |= FOVEA_SEAT_ENABLED;
    if (homed) s.flags |= FOVEA_SEAT_HOMED;
    return s;
}

} // namespace fovea::seat_canopen

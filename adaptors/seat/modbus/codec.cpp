#include "modbus/codec.h"

#include <algorithm>
#include <cmath>

#include "fovea_seat.h"

namespace fovea::seat_modbus {

bool parse_value_type(std::string_view s, ValueType& t) {
    if (s == "int16") t = ValueType::Int16;
    else if (s == "uint16") t = ValueType::Uint16;
    else if (s == "int32") t = ValueType::Int32;
    else return false;
    return true;
}

seat::LinearScale RegisterMap::scale() const {
    seat::LinearScale s{counts_per_deg, counts_offset};
    switch (type) {
    case ValueType::Int16: s.lo = -32768, s.hi = 32767; break;
    case ValueType::Uint16: s.lo = 0, s.hi = 65535; break;
    case ValueType::Int32: s.lo = INT32_MIN, s.hi = INT32_MAX; break;
    }
    return s;
}

int encode_value(const RegisterMap& m, double deg, uint16_t* regs) {
    const int64_t c = m.scale().encode(deg);
    if (m.type == ValueType::Int32) {
        const uint32_t u = uint32_t(int32_t(c));
        regs[0] = uint16_t(u >> 16), regs[1] = uint16_t(u);
        return 2;
    }
    regs[0] = uint16_t(c); // int16 as two's complement
    return 1;
}

double decode_value(const RegisterMap& m, const uint16_t* regs) {
    int64_t c = 0;
    switch (m.type) {
    case ValueType::Int16: c = int16_t(regs[0]); break;
    case ValueType::Uint16: c = regs[0]; break;
    case ValueType::Int32: c = int32_t((uint32_t(regs[0]) << 16) | regs[1]); break;
    }
    return m.scale().decode(c);
}

Block feedback_block(const RegisterMap& m) {
    int lo = 1 << 30, hi = -1;
    auto add = [&](int a, int n) {
        if (a < 0) return;
        lo = std::min(lo, a), hi = std::max(hi, a + n - 1);
    };
    add(m.actual[0], registers_per_value(m.type));
    add(m.actual[1], registers_per_value(m.type));
    add(m.status, 1);
    add(m.alarm, 1);
    if (hi < 0) return {};
    return {lo, hi - lo + 1};
}

namespace {
bool bit(uint16_t w, int b) { return b >= 0 && b < 16 && (w >> b) & 1u; }
} // namespace

Feedback decode_feedback(const RegisterMap& m, const Block& b, const uint16_t* regs) {
    Feedback f;
    auto at = [&](int a) { return regs + (a - b.start); };
    f.pitch = m.actual[0] >= 0 ? decode_value(m, at(m.actual[0])) : NAN;
    f.roll = m.actual[1] >= 0 ? decode_value(m, at(m.actual[1])) : NAN;
    if (m.status >= 0) f.status = *at(m.status);
    if (m.alarm >= 0) f.alarm = *at(m.alarm);
    const StatusBits& s = m.bits;
    if (bit(f.status, s.enabled)) f.flags |= FOVEA_SEAT_ENABLED;
    if (bit(f.status, s.homed)) f.flags |= FOVEA_SEAT_HOMED;
    if (bit(f.status, s.fault) || f.alarm != 0) f.flags |= FOVEA_SEAT_FAULT;
    if (bit(f.status, s.limit)) f.flags |= FOVEA_SEAT_LIMIT;
    if (bit(f.status, s.estop)) f.flags |= FOVEA_SEAT_ESTOP;
    return f;
}

void fill_measured(const Feedback& fb, const seat::RateEstimator& r, fovea_seat_state& s) {
    s.flags |= fb.flags | (r.moving() ? FOVEA_SEAT_MOVING : 0);
    s.fault_code = fb.alarm;
    s.pitch_deg = float(fb.pitch), s.roll_deg = float(fb.roll);
    s.pitch_rate_dps = float(r.pitch_rate()), s.roll_rate_dps = float(r.roll_rate());
}

uint16_t status_word(const RegisterMap& m, uint32_t flags) {
    uint16_t w = 0;
    auto set = [&](uint32_t flag, int b) {
        if ((flags & flag) && b >= 0 && b < 16) w = uint16_t(w | (1u << b));
    };
    set(FOVEA_SEAT_ENABLED, m.bits.enabled);
    set(FOVEA_SEAT_HOMED, m.bits.homed);
    set(FOVEA_SEAT_FAULT, m.bits.fault);
    set(FOVEA_SEAT_LIMIT, m.bits.limit);
    set(FOVEA_SEAT_ESTOP, m.bits.estop);
    return w;
}

bool targets_adjacent(const RegisterMap& m) {
    return m.target[1] == m.target[0] + registers_per_value(m.type);
}

} // namespace fovea::seat_modbus

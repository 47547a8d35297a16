// The Modbus seat codec (adaptors/seat/modbus/codec.*): feedback register
// blocks as a drive answers them, to the measured half of seat.state, as the
// adaptor does each tick (libmodbus has parsed the reply; its register
// values are the drive's). The first 28 bytes are a register map the
// configuration accepts (seat_modbus.cpp's parse: addresses, status bits
// -1..15, |counts_per_deg| within 1e-3..1e9, offset within +-1e9, the
// feedback within 125 registers, the default +-30 deg axes within the
// value type): byte 0 the value type, 1-2 the block's base address, 3-6
// the actual pitch, roll, status and alarm registers from it (0xFF = none),
// 7-11 the five status bits + 1, 12-19 and 20-27 counts_per_deg and
// counts_offset (doubles). Then blocks: one byte of milliseconds since the
// last read, then the block's registers (little-endian).
// Checks: attitude NaN exactly where the map has no actual register, else
// finite and encoding back to the registers read; flags only those the
// status word and alarm give (+ MOVING); the alarm is the fault code.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fovea_seat.h"
#include "fuzz_check.h"
#include "modbus/codec.h"

using namespace fovea;
using namespace fovea::seat_modbus;

namespace {
constexpr size_t kHeader = 28;

double get_double(const uint8_t* p) {
    double d;
    std::memcpy(&d, p, sizeof d);
    return d;
}

// false where the configuration would refuse the map.
bool map_from(const uint8_t* h, RegisterMap& m) {
    m.type = ValueType(h[0] % 3);
    const int base = h[1] | (h[2] << 8);
    auto addr = [&](uint8_t off) { return off == 0xFF ? -1 : base + off % 125; };
    m.actual[0] = addr(h[3]), m.actual[1] = addr(h[4]), m.status = addr(h[5]), m.alarm = addr(h[6]);
    if (m.actual[0] > 65534 || m.actual[1] > 65534 || m.status > 65535 || m.alarm > 65535) return false;
    int* bits[] = {&m.bits.enabled, &m.bits.homed, &m.bits.fault, &m.bits.limit, &m.bits.estop};
    for (int i = 0; i < 5; ++i) *bits[i] = h[7 + i] % 17 - 1;
    m.counts_per_deg = get_double(h + 12), m.counts_offset = get_double(h + 20);
    if (!std::isfinite(m.counts_per_deg) || !seat::counts_per_deg_ok(m.counts_per_deg) || std::fabs(m.counts_per_deg) > 1e9)
        return false;
    if (!std::isfinite(m.counts_offset) || std::fabs(m.counts_offset) > 1e9) return false;
    if (feedback_block(m).count > 125) return false;
    const seat::LinearScale sc = m.scale();
    for (double d : {-30.0, 30.0}) {
        const double c = d * m.counts_per_deg + m.counts_offset;
        if (c < double(sc.lo) || c > double(sc.hi)) return false;
    }
    return true;
}

void check_attitude(const RegisterMap& m, const Block& b, const uint16_t* regs, int actual, double deg) {
    if (actual < 0) {
        FUZZ_CHECK(std::isnan(deg));
        return;
    }
    FUZZ_CHECK(std::isfinite(deg) && std::isfinite(float(deg)));
    uint16_t back[2] = {};
    const int n = encode_value(m, deg, back);
    FUZZ_CHECK(n == registers_per_value(m.type));
    FUZZ_CHECK(std::memcmp(back, regs + (actual - b.start), sizeof(uint16_t) * size_t(n)) == 0);
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    RegisterMap m;
    if (size < kHeader || !map_from(data, m)) return 0;
    const Block b = feedback_block(m);
    if (b.count == 0) return 0; // nothing read: the adaptor publishes no measured values
    FUZZ_CHECK(b.start >= 0 && b.count <= 125);
    seat::RateEstimator rates;
    int64_t t = 1'000'000'000;
    uint16_t regs[125];
    const uint32_t from_status = FOVEA_SEAT_ENABLED | FOVEA_SEAT_HOMED | FOVEA_SEAT_FAULT | FOVEA_SEAT_LIMIT |
                                 FOVEA_SEAT_ESTOP | FOVEA_SEAT_MOVING;
    for (size_t i = kHeader; i + 1 + 2 * size_t(b.count) <= size; i += 1 + 2 * size_t(b.count)) {
        t += int64_t(data[i]) * 1'000'000;
        for (int r = 0; r < b.count; ++r) regs[r] = uint16_t(data[i + 1 + 2 * r] | (data[i + 2 + 2 * r] << 8));
        const Feedback fb = decode_feedback(m, b, regs);
        rates.update(t, fb.pitch, fb.roll);
        fovea_seat_state s = seat::blank_state(7);
        fill_measured(fb, rates, s);
        check_attitude(m, b, regs, m.actual[0], fb.pitch);
        check_attitude(m, b, regs, m.actual[1], fb.roll);
        FUZZ_CHECK((s.flags & ~from_status) == 0);
        FUZZ_CHECK(s.fault_code == (m.alarm >= 0 ? regs[m.alarm - b.start] : 0));
        if (s.fault_code) FUZZ_CHECK(s.flags & FOVEA_SEAT_FAULT);
        FUZZ_CHECK(std::isnan(s.pitch_deg) == (m.actual[0] < 0) && std::isnan(s.roll_deg) == (m.actual[1] < 0));
    }
    return 0;
}

#include "seat_serial_emulator.h"

#include <algorithm>
#include <stdexcept>

#include "faults.h"
#include "fovea_seat.h"
#include "foundation/clock.h"

namespace fovea::sim {

namespace {
std::vector<seat_serial::Token> compile_or_throw(const std::string& s, const char* what, bool fb) {
    std::vector<seat_serial::Token> t;
    std::string err;
    if (!s.empty() && !seat_serial::compile(s, t, &err, fb)) throw std::runtime_error(std::string(what) + ": " + err);
    return t;
}
} // namespace

SeatSerialEmulator::SeatSerialEmulator(const SeatSerialEmuOptions& o)
    : o_(o), dev_(o.seat), pty_(o.link), fb_(compile_or_throw(o.feedback, "--feedback", true)),
      out_(compile_or_throw(o.output, "--output", false), o.enc),
      start_(compile_or_throw(o.start.empty() ? "<0><0><0><0>" : o.start, "--start", false), o.enc),
      stop_(compile_or_throw(o.stop.empty() ? "<0><0><0><0>" : o.stop, "--stop", false), o.enc) {}

void SeatSerialEmulator::send_feedback(int64_t now) {
    if (fb_.empty()) return;
    const SeatModelState& s = dev_.model().state();
    seat_serial::Frame f;
    f.axis[0] = s.pos[0], f.axis[1] = s.pos[1];
    const uint32_t fl = s.flags();
    f.status = uint8_t(((fl & FOVEA_SEAT_ENABLED) ? seat_serial::kStatusEnabled : 0) |
                       ((fl & FOVEA_SEAT_HOMED) ? seat_serial::kStatusHomed : 0) |
                       ((fl & FOVEA_SEAT_FAULT) ? seat_serial::kStatusFault : 0) |
                       ((fl & FOVEA_SEAT_LIMIT) ? seat_serial::kStatusLimit : 0) |
                       ((fl & FOVEA_SEAT_ESTOP) ? seat_serial::kStatusEstop : 0));
    f.fault = uint8_t(std::min<uint32_t>(s.fault_code, 255));
    std::vector<uint8_t> b(seat_serial::max_length(fb_, o_.enc));
    b.resize(seat_serial::encode(fb_, o_.enc, f, b));
    if (!garbage_sent_ && o_.seat.faults.garbage_start > 0) {
        std::vector<uint8_t> g;
        random_bytes(dev_.rng(), g, size_t(o_.seat.faults.garbage_start));
        b.insert(b.begin(), g.begin(), g.end());
    }
    garbage_sent_ = true;
    if (dev_.garbage_now(now)) { // a frame's worth of noise instead of the frame
        std::vector<uint8_t> g;
        random_bytes(dev_.rng(), g, b.size());
        b = std::move(g);
    }
    if (dev_.drop_this()) return;
    queue_.emplace_back(now + int64_t(o_.seat.faults.reply_delay_ms) * 1'000'000, std::move(b));
}

void SeatSerialEmulator::run(const std::atomic<bool>& stop) {
    if (!pty_.is_open()) pty_.open();
    const int64_t t0 = mono_ns(), period = int64_t(1e9 / o_.seat.rate_hz);
    dev_.begin(t0);
    int64_t next = t0;
    uint8_t buf[512];
    while (!stop.load()) {
        const int64_t now = mono_ns();
        const int wait = int(std::clamp<int64_t>((next - now) / 1'000'000, 0, 20));
        const size_t n = pty_.read_some(buf, sizeof buf, wait);
        const int64_t t = mono_ns();
        if (n && !dev_.comm_lost(t)) {
            const std::span<const uint8_t> in{buf, n};
            out_.feed(in, [&](const seat_serial::Frame& f) {
                dev_.model().set_target(f.axis[0], f.axis[1]);
                dev_.host_frame(t);
            });
            start_.feed(in, [&](const seat_serial::Frame&) { dev_.model().set_enabled(true); });
            stop_.feed(in, [&](const seat_serial::Frame&) {
                const SeatModelParams& p = dev_.model().params();
                dev_.model().set_target(p.neutral[0], p.neutral[1]); // park
            });
            frames_.store(out_.frames(), std::memory_order_relaxed);
            bad_.store(out_.bad(), std::memory_order_relaxed);
        }
        if (t >= next) {
            if (!dev_.tick(t)) break;
            if (!dev_.comm_lost(t)) send_feedback(t);
            next += period;
            if (t - next > 100'000'000) next = t + period;
        }
        while (!queue_.empty() && queue_.front().first <= mono_ns()) {
            if (!pty_.write_all(queue_.front().second.data(), queue_.front().second.size())) return;
            queue_.erase(queue_.begin());
        }
    }
}

} // namespace fovea::sim

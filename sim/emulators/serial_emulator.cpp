#include "serial_emulator.h"

#include <algorithm>

#include "foundation/clock.h"

namespace fovea::sim {

SerialEmulator::SerialEmulator(const SerialEmuOptions& o)
    : o_(o), rng_(o.seed), truth_(!o.truth_path.empty() ? o.truth_path
                                  : o.link.empty()      ? std::string()
                                                        : o.link + ".truth.jsonl"),
      pty_(o.link) {}

void SerialEmulator::start() { pty_.open(); }

int64_t SerialEmulator::now_model() const { return mono_ns() - t0_; }

// Bytes leave at the line rate, one at a time, as from a UART: byte i is
// complete on the host side at start + (i+1) * 10 bits / baud (8N1), so the
// host's first read of a record comes when its first byte has arrived, not
// its last. Bytes that fell due while the emulator slept go out together.
bool SerialEmulator::paced_write(std::vector<uint8_t>& b) {
    if (o_.faults.wrong_baud)
        for (auto& x : b) x = wrong_baud_byte(x);
    if (b.empty()) return true;
    // A record goes on the line when its tick was due, not when this thread
    // got the CPU: a late wake-up sends the bytes already due at once, as
    // the device's own UART would have, so host load does not slow the rate.
    const int64_t start = std::max(record_due_ ? record_due_ : mono_ns(), wire_free_);
    auto done_at = [&](size_t i) { return start + int64_t(i + 1) * 10'000'000'000LL / o_.baud; };
    last_first_byte_ns_ = done_at(0);
    for (size_t sent = 0; sent < b.size();) {
        sleep_until_ns(done_at(sent));
        size_t due = sent + 1;
        for (int64_t now = mono_ns(); due < b.size() && done_at(due) <= now;) ++due;
        if (!pty_.write_all(b.data() + sent, due - sent)) return false;
        sent = due;
    }
    wire_free_ = done_at(b.size() - 1);
    return true;
}

bool SerialEmulator::send_reply(std::vector<uint8_t> b) { return paced_write(b); }

bool SerialEmulator::send_record(std::vector<uint8_t> b) {
    const Faults& f = o_.faults;
    std::vector<uint8_t> out;
    int64_t now = mono_ns();
    if (!garbage_sent_ && f.garbage_start > 0) random_bytes(rng_, out, size_t(f.garbage_start));
    garbage_sent_ = true;
    if (f.garbage_every_s > 0 && now - last_garbage_ > int64_t(f.garbage_every_s * 1e9)) {
        if (last_garbage_) random_bytes(rng_, out, 16);
        last_garbage_ = now;
    }
    if (!out.empty() && !paced_write(out)) return false;
    ++records_;
    if (f.drop_every > 0 && records_ % uint64_t(f.drop_every) == 0 && b.size() > 1)
        b.erase(b.begin() + long(rng_() % b.size()));
    return paced_write(b);
}

void SerialEmulator::run(const std::atomic<bool>& stop) {
    if (!pty_.is_open()) pty_.open();
    t0_ = mono_ns();
    const int64_t period = int64_t(1e9 / o_.rate_hz);
    int64_t next = t0_;
    bool disconnected = false;
    const Faults& f = o_.faults;
    uint8_t buf[512];
    while (!stop.load()) {
        int64_t now = mono_ns();
        double ts = double(now - t0_) * 1e-9;
        if (o_.duration_s > 0 && ts >= o_.duration_s) break;
        if (!disconnected && f.disconnect_at_s >= 0 && ts >= f.disconnect_at_s) {
            disconnected = true;
            pty_.hangup();
            int64_t back = now + int64_t(f.reconnect_ms) * 1000000;
            while (!stop.load() && mono_ns() < back) sleep_for_ns(10'000'000);
            pty_.open();
            on_reconnect();
            next = mono_ns();
            continue;
        }
        bool stalled = f.stall_at_s >= 0 && ts >= f.stall_at_s && ts < f.stall_at_s + f.stall_ms / 1000.0;
        int wait = int(std::clamp<int64_t>((next - now) / 1000000, 0, 20));
        size_t n = pty_.read_some(buf, sizeof buf, wait);
        if (n && !stalled) {
            if (f.wrong_baud)
                for (size_t i = 0; i < n; ++i) buf[i] = wrong_baud_byte(buf[i]);
            on_host({buf, n}, mono_ns() - t0_);
        }
        now = mono_ns();
        if (now >= next) {
            record_due_ = now - next <= 100'000'000 ? next : 0; // past the burst bound below: sent as of now
            if (!stalled) tick(next - t0_);
            record_due_ = 0;
            next += period;
            if (now - next > 100'000'000) next = now + period; // host stalled us: do not burst
        }
    }
}

} // namespace fovea::sim

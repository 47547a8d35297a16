#include "seat_emulator.h"

#include <cmath>

namespace fovea::sim {

SeatDevice::SeatDevice(const SeatEmuOptions& o)
    : o_(o), m_(o.model), rng_(o.seed), watchdog_ms_(o.faults.device_watchdog_ms) {
    if (!o_.truth_path.empty()) truth_ = std::fopen(o_.truth_path.c_str(), "w");
}

SeatDevice::~SeatDevice() {
    if (truth_) std::fclose(truth_);
}

void SeatDevice::begin(int64_t t0) { t0_ = last_ = last_host_ = last_garbage_ = t0; }

bool SeatDevice::tick(int64_t now) {
    const SeatFaults& f = o_.faults;
    const double ts = seconds(now);
    if (o_.duration_s > 0 && ts >= o_.duration_s) return false;
    if (f.stall_at_s >= 0)
        m_.stall(ts >= f.stall_at_s && (f.stall_ms == 0 || ts < f.stall_at_s + f.stall_ms / 1000.0));
    if (f.estop_at_s >= 0) {
        const bool pressed = ts >= f.estop_at_s && (f.estop_ms == 0 || ts < f.estop_at_s + f.estop_ms / 1000.0);
        if (pressed != m_.state().estop) m_.estop(pressed);
    }
    if (f.fault_at_s >= 0 && ts >= f.fault_at_s && !m_.state().fault) m_.fault(f.fault_code);
    if (watchdog_ms_ > 0 && !m_.state().watchdog && now - last_host_ > int64_t(watchdog_ms_) * 1'000'000) m_.watchdog_trip();
    m_.step(double(now - last_) * 1e-9);
    last_ = now;
    if (truth_) {
        const SeatModelState& s = m_.state();
        std::fprintf(truth_,
                     "{\"t_ns\":%lld,\"pitch_deg\":%.4f,\"roll_deg\":%.4f,\"pitch_rate_dps\":%.4f,\"roll_rate_dps\":%.4f,"
                     "\"target_pitch_deg\":%.4f,\"target_roll_deg\":%.4f,\"flags\":%u,\"fault_code\":%u,"
                     "\"comm_loss\":%s,\"device_watchdog\":%s,\"requests\":%llu}\n",
                     (long long)now, s.pos[0], s.pos[1], s.vel[0], s.vel[1], s.target[0], s.target[1], s.flags(),
                     s.fault_code, comm_lost(now) ? "true" : "false", s.watchdog ? "true" : "false",
                     (unsigned long long)requests_.load(std::memory_order_relaxed));
        std::fflush(truth_);
    }
    return true;
}

void SeatDevice::host_frame(int64_t now) {
    last_host_ = now;
    requests_.fetch_add(1, std::memory_order_relaxed);
}

bool SeatDevice::comm_lost(int64_t now) const {
    const SeatFaults& f = o_.faults;
    const double ts = seconds(now);
    return f.comm_loss_at_s >= 0 && ts >= f.comm_loss_at_s && ts < f.comm_loss_at_s + f.comm_loss_ms / 1000.0;
}

bool SeatDevice::drop_this() {
    ++answers_;
    return o_.faults.drop_every > 0 && answers_ % uint64_t(o_.faults.drop_every) == 0;
}

bool SeatDevice::garbage_now(int64_t now) {
    if (o_.faults.garbage_every_s <= 0 || now - last_garbage_ < int64_t(o_.faults.garbage_every_s * 1e9)) return false;
    last_garbage_ = now;
    return true;
}

} // namespace fovea::sim

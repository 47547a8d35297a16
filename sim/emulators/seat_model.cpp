#include "seat_model.h"

#include <algorithm>
#include <cmath>

#include "fovea_seat.h"

namespace fovea::sim {

uint32_t SeatModelState::flags() const {
    uint32_t f = 0;
    if (enabled && !fault && !estop) f |= FOVEA_SEAT_ENABLED;
    if (homed) f |= FOVEA_SEAT_HOMED;
    if (fault) f |= FOVEA_SEAT_FAULT;
    if (limit) f |= FOVEA_SEAT_LIMIT;
    if (estop) f |= FOVEA_SEAT_ESTOP;
    if (std::fabs(vel[0]) > 0.05 || std::fabs(vel[1]) > 0.05) f |= FOVEA_SEAT_MOVING;
    return f;
}

SeatModel::SeatModel(const SeatModelParams& p) : p_(p) {
    for (int i = 0; i < 2; ++i) s_.pos[i] = s_.target[i] = p_.neutral[i];
    s_.enabled = p_.enabled_at_start;
}

double SeatModel::reach() const {
    return p_.range_deg * std::clamp(p_.supply_bar / p_.full_supply_bar, 0.0, 1.0);
}
double SeatModel::max_rate() const {
    return p_.max_rate_dps * std::clamp(p_.supply_bar / p_.full_supply_bar, 0.0, 1.0);
}

void SeatModel::set_target(double pitch, double roll) {
    if (!s_.enabled || s_.fault || s_.estop) return;
    s_.watchdog = false;
    s_.target[0] = pitch, s_.target[1] = roll;
}
void SeatModel::set_enabled(bool on) { s_.enabled = on; }
void SeatModel::estop(bool on) {
    s_.estop = on;
    if (on) s_.target[0] = p_.neutral[0], s_.target[1] = p_.neutral[1];
}
void SeatModel::fault(uint32_t code) {
    s_.fault = code != 0;
    s_.fault_code = code;
}
void SeatModel::stall(bool on) { s_.stalled = on; }
void SeatModel::watchdog_trip() {
    s_.watchdog = true;
    s_.target[0] = p_.neutral[0], s_.target[1] = p_.neutral[1];
}

void SeatModel::step(double dt) {
    if (dt <= 0) return;
    const double lim = reach(), vmax = max_rate();
    // A fault or a disabled drive holds (valves closed); an e-stop vents
    // toward neutral (target already neutral).
    const bool hold = s_.fault || (!s_.enabled && !s_.estop);
    s_.limit = false;
    for (int i = 0; i < 2; ++i) {
        double& x = s_.pos[i];
        double& v = s_.vel[i];
        if (s_.stalled || hold) {
            v = 0;
            continue;
        }
        const double goal = std::clamp(s_.target[i], -lim, lim);
        const double err = goal - x;
        if (std::fabs(err) < p_.deadband_deg && std::fabs(v) < 1.0) {
            v = 0; // inside the deadband the valve stays shut
            continue;
        }
        if (p_.overshoot > 0) {
            const double l = std::log(std::clamp(p_.overshoot, 1e-4, 0.95));
            const double zeta = -l / std::sqrt(M_PI * M_PI + l * l), wn = 1.0 / p_.tau_s;
            v += (wn * wn * err - 2 * zeta * wn * v) * dt;
        } else {
            v = err / std::max(p_.tau_s, dt); // first order: the rate that closes err in tau
        }
        v = std::clamp(v, -vmax, vmax);
        double nx = x + v * dt;
        if (p_.overshoot <= 0 && (goal - nx) * err < 0) nx = goal; // first order never crosses
        nx = std::clamp(nx, -lim, lim);
        if (p_.limit_switch_deg > 0 && std::fabs(nx) >= p_.limit_switch_deg) {
            nx = std::copysign(p_.limit_switch_deg, nx);
            s_.limit = true;
        }
        v = (nx - x) / dt;
        x = nx;
    }
}

} // namespace fovea::sim

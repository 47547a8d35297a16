// The synthetic actuator's plant, pure: per axis a position that follows its
// target at most max_rate units per second, inside [min, max]. Deterministic
// for a given sequence of (command, dt): the ground truth its tests check the
// whole command path against.
#pragma once

#include <cstdint>
#include <vector>

#include "adaptor.h"

namespace fovea {

class ActuatorPlant {
public:
    explicit ActuatorPlant(std::vector<AxisSpec> axes, double tolerance);
    void command(const DeviceCommand& c); // SetTarget, Stop, Neutral (the daemon turns Release into Stop)
    void step(double dt_s);               // advance the plant by dt
    // Fills position, velocity, target, axis_count, command_seq and h.flags.
    void state(fovea_actuator_state& s) const;
    const std::vector<double>& position() const { return pos_; }

private:
    std::vector<AxisSpec> axes_;
    double tol_;
    std::vector<double> pos_, vel_, target_;
    bool holding_ = false, controlled_ = false;
    uint64_t last_seq_ = 0;
};

} // namespace fovea

#include "plant.h"

#include <algorithm>
#include <cmath>

namespace fovea {

ActuatorPlant::ActuatorPlant(std::vector<AxisSpec> axes, double tolerance)
    : axes_(std::move(axes)), tol_(tolerance), pos_(axes_.size()), vel_(axes_.size()), target_(axes_.size()) {
    for (size_t i = 0; i < axes_.size(); ++i) pos_[i] = target_[i] = axes_[i].neutral;
}

void ActuatorPlant::command(const DeviceCommand& c) {
    switch (c.op) {
    case DeviceCommand::SetTarget:
        for (size_t i = 0; i < axes_.size() && i < c.axis_count; ++i)
            target_[i] = std::clamp(c.target[i], axes_[i].min, axes_[i].max); // the daemon clamped already
        holding_ = false, controlled_ = true;
        break;
    case DeviceCommand::Neutral:
        for (size_t i = 0; i < axes_.size(); ++i) target_[i] = axes_[i].neutral;
        holding_ = false, controlled_ = true;
        break;
    case DeviceCommand::Stop:
    case DeviceCommand::Release:
        target_ = pos_;
        holding_ = true, controlled_ = false;
        break;
    default: return; // text lines mean nothing to this plant
    }
    last_seq_ = c.seq;
}

void ActuatorPlant::step(double dt) {
    for (size_t i = 0; i < axes_.size(); ++i) {
        double want = target_[i] - pos_[i];
        double lim = axes_[i].max_rate > 0 ? axes_[i].max_rate * dt : std::fabs(want);
        double d = std::clamp(want, -lim, lim);
        pos_[i] = std::clamp(pos_[i] + d, axes_[i].min, axes_[i].max);
        vel_[i] = dt > 0 ? d / dt : 0;
    }
}

void ActuatorPlant::state(fovea_actuator_state& s) const {
    s.axis_count = uint32_t(axes_.size());
    s.command_seq = last_seq_;
    bool moving = false, at = true;
    for (size_t i = 0; i < axes_.size(); ++i) {
        s.position[i] = float(pos_[i]);
        s.velocity[i] = float(vel_[i]);
        s.target[i] = float(target_[i]);
        moving = moving || vel_[i] != 0;
        at = at && std::fabs(target_[i] - pos_[i]) <= tol_;
    }
    s.h.flags = uint16_t((moving ? FOVEA_ACT_MOVING : 0) | (holding_ ? FOVEA_ACT_HOLDING : 0) |
                         (at ? FOVEA_ACT_AT_TARGET : 0) | (controlled_ ? FOVEA_ACT_CONTROLLED : 0));
}

} // namespace fovea

// Shared set-up of the seat core tests: a seat's capabilities and config.
#pragma once

#include "seat/seat_config.h"
#include "fovea_seat.h"

namespace fovea::test {

inline Capabilities seat_caps(double lim = 60, double rate = 90) {
    Capabilities c;
    c.roles = {kRoleActuator};
    c.axes = {AxisSpec{"pitch", "deg", -lim, lim, rate, 0}, AxisSpec{"roll", "deg", -lim, lim, rate, 0}};
    c.outputs = {{"seat.state", FOVEA_REC_SEAT_STATE, sizeof(fovea_seat_state), 1024}};
    return c;
}

inline SeatConfig seat_config(const std::string& toml_text, const Capabilities& caps = seat_caps()) {
    toml::table t = toml::parse(toml_text);
    return parse_seat_config(&t, "test.toml", "seat", caps);
}

} // namespace fovea::test

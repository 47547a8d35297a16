// The safety envelope's check of one client target: finite, inside the
// configured limits, else clamped or refused as configured. The answer says
// which and why (the text goes into fovea_command_reply.reason).
#pragma once

#include <string>

#include "seat_config.h"

namespace fovea {

enum class EnvelopeVerdict { Inside, Clamped, Refused };

struct EnvelopeCheck {
    EnvelopeVerdict verdict = EnvelopeVerdict::Inside;
    double applied[2] = {0, 0}; // pitch, roll: what the shaper will steer to
    std::string reason;         // "" when inside
};

// in: pitch, roll in deg (untrusted).
EnvelopeCheck check_attitude(const SeatConfig& cfg, const double in[2]);

const char* const kSeatAxisName[2] = {"pitch", "roll"};

} // namespace fovea

// The seat's Modbus register map and its values, both ways (pure: no
// libmodbus here). Host side: targets -> holding registers, the feedback
// block -> attitude, status and alarm. Emulator side: the reverse, with the
// same functions. Register addresses are 0-based protocol addresses (what
// libmodbus and pymodbus take; "40001" in a manual is address 0).
//
// Default map (what `fovea-sim seat --transport modbus-*` serves):
//   holding 0, 1   pitch, roll target     int16, 0.01 deg per count
//   holding 2      heartbeat              the host counts up every tick
//   holding 3      comm timeout (ms)      the device goes neutral after this long without traffic
//   input   0, 1   actual pitch, roll     int16, 0.01 deg
//   input   2      status word            bits below
//   input   3      alarm code             0 = none
//   coil    0      enable
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/scale.h"
#include "common/seat_axes.h"

namespace fovea::seat_modbus {

enum class ValueType { Int16, Uint16, Int32 }; // Int32: two registers, high word first
bool parse_value_type(std::string_view s, ValueType& t);
inline int registers_per_value(ValueType t) { return t == ValueType::Int32 ? 2 : 1; }

// Bit positions in the status word; -1 = the device does not report it.
struct StatusBits {
    int enabled = 0, homed = 1, fault = 2, limit = 3, estop = 4;
};

struct RegisterMap {
    int target[2] = {0, 1};       // holding registers (first of two for Int32)
    int actual[2] = {0, 1};       // in the feedback table; -1 = none (measured = NaN)
    bool actual_in_input = true;  // feedback table: input registers (FC 04) or holding (FC 03)
    int status = 2, alarm = 3;    // in the feedback table; -1 = none
    int heartbeat = 2;            // holding; -1 = none
    int comm_timeout = 3;         // holding; -1 = none
    int enable_coil = 0;          // coil; -1 = none
    int enable_register = -1;     // holding, written enable_value / disable_value (AASD Pn003)
    uint16_t enable_value = 1, disable_value = 0;
    ValueType type = ValueType::Int16;
    double counts_per_deg = 100, counts_offset = 0;
    StatusBits bits;
    seat::LinearScale scale() const;
};

// Encodes deg into regs (1 or 2 registers); returns the count.
int encode_value(const RegisterMap& m, double deg, uint16_t* regs);
double decode_value(const RegisterMap& m, const uint16_t* regs);

// The one block read that covers actual, status and alarm.
struct Block {
    int start = 0, count = 0; // count 0: nothing to read
};
Block feedback_block(const RegisterMap& m);

struct Feedback {
    double pitch = 0, roll = 0; // NaN where the map has no actual register
    uint16_t status = 0, alarm = 0;
    uint32_t flags = 0; // FOVEA_SEAT_* from the status word and alarm
};
// regs holds b.count registers read from b.start.
Feedback decode_feedback(const RegisterMap& m, const Block& b, const uint16_t* regs);
// The measured half of a seat.state from one feedback block and the rates
// so far (the caller has updated r with fb's attitude): attitude, rates,
// flags (MOVING from r), the alarm as fault code. Pure, so the adaptor and
// the fuzz target (fuzz/fuzz_seat_modbus.cpp) run the same code.
void fill_measured(const Feedback& fb, const seat::RateEstimator& r, fovea_seat_state& s);
// The status word for FOVEA_SEAT_* flags (emulator side).
uint16_t status_word(const RegisterMap& m, uint32_t flags);

// True if the two targets are adjacent (one FC 16 write covers both).
bool targets_adjacent(const RegisterMap& m);

} // namespace fovea::seat_modbus

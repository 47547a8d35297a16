// CANopen (CiA 301) frames and the CiA 402 drive state machine, both ways
// (pure: no sockets). The host builds NMT, SYNC, SDO requests, RPDOs and its
// heartbeat and reads TPDOs, SDO replies, heartbeats and EMCY; the emulator
// does the reverse with the same functions. COB-IDs are the pre-defined
// connection set; values little-endian (docs/seat.md, "CANopen").
//
// PDOs the seat uses (the driver maps them by SDO at open):
//   RPDO1 (0x200 + node): controlword 0x6040 (u16), target position 0x607A (i32)
//   TPDO1 (0x180 + node): statusword 0x6041 (u16), position actual 0x6064 (i32)
#pragma once

#include <cstdint>
#include <optional>

namespace fovea::seat_canopen {

struct CanFrame {
    uint32_t id = 0; // 11-bit identifier
    uint8_t len = 0;
    uint8_t data[8] = {};
};

constexpr uint32_t kNmt = 0x000, kSync = 0x080, kEmcy = 0x080, kTpdo1 = 0x180, kRpdo1 = 0x200, kSdoTx = 0x580,
                   kSdoRx = 0x600, kHeartbeat = 0x700;

enum NmtCommand : uint8_t { kNmtStart = 0x01, kNmtStop = 0x02, kNmtPreOp = 0x80, kNmtResetNode = 0x81, kNmtResetComm = 0x82 };
enum NmtState : uint8_t { kBootUp = 0x00, kStopped = 0x04, kOperational = 0x05, kPreOperational = 0x7F };

// Objects (CiA 301 / CiA 402).
constexpr uint16_t kControlword = 0x6040, kStatusword = 0x6041, kModesOfOperation = 0x6060, kModesDisplay = 0x6061,
                   kTargetPosition = 0x607A, kPositionActual = 0x6064, kSoftwareLimit = 0x607D,
                   kInterpolationPeriod = 0x60C2, kProducerHeartbeat = 0x1017, kConsumerHeartbeat = 0x1016,
                   kRpdo1Comm = 0x1400, kRpdo1Map = 0x1600, kTpdo1Comm = 0x1800, kTpdo1Map = 0x1A00,
                   kErrorRegister = 0x1001;
constexpr int8_t kModePP = 1, kModeCSP = 8;

CanFrame nmt(NmtCommand cmd, uint8_t node); // node 0 = all
CanFrame sync();
CanFrame heartbeat(uint8_t node, NmtState s);
CanFrame emcy(uint8_t node, uint16_t code, uint8_t error_register);

// Expedited SDO (1..4 bytes).
CanFrame sdo_download(uint8_t node, uint16_t index, uint8_t sub, uint32_t value, int size);
CanFrame sdo_upload(uint8_t node, uint16_t index, uint8_t sub);
CanFrame sdo_download_ack(uint8_t node, uint16_t index, uint8_t sub);
CanFrame sdo_upload_reply(uint8_t node, uint16_t index, uint8_t sub, uint32_t value, int size);
CanFrame sdo_abort(uint8_t node, uint16_t index, uint8_t sub, uint32_t code, bool from_server);

struct Sdo {
    enum Kind { Download, Upload, DownloadAck, UploadReply, Abort } kind;
    uint8_t node;
    uint16_t index;
    uint8_t sub;
    uint32_t value; // data, or the abort code
    int size;       // data bytes (0 = not indicated)
};
// A request (0x600 + node) or reply (0x580 + node); nullopt if it is
// neither or malformed (segmented transfers are not used by the seat).
std::optional<Sdo> parse_sdo(const CanFrame& f);

struct Emcy {
    uint8_t node;
    uint16_t code;
    uint8_t error_register;
};
std::optional<Emcy> parse_emcy(const CanFrame& f); // 0x081..0x0FF, 8 bytes
struct Heartbeat {
    uint8_t node;
    NmtState state;
};
std::optional<Heartbeat> parse_heartbeat(const CanFrame& f);

struct Rpdo1 {
    uint16_t controlword;
    int32_t target;
};
CanFrame rpdo1(uint8_t node, const Rpdo1& p);
std::optional<Rpdo1> parse_rpdo1(const CanFrame& f, uint8_t node);
struct Tpdo1 {
    uint16_t statusword;
    int32_t position;
};
CanFrame tpdo1(uint8_t node, const Tpdo1& p);
std::optional<Tpdo1> parse_tpdo1(const CanFrame& f, uint8_t node);

// The CiA 402 power state machine.
enum class State402 { NotReady, SwitchOnDisabled, ReadyToSwitchOn, SwitchedOn, OperationEnabled, QuickStopActive,
                      FaultReactionActive, Fault };
const char* state_name(State402 s);
State402 decode_statusword(uint16_t sw);
// The statusword bits 0..6 of a state (the emulator's side; q set where it is).
uint16_t statusword_bits(State402 s);
// The controlword that moves a drive one step toward Operation enabled (a
// fault needs a rising edge on bit 7: send 0 first, then 0x80).
uint16_t controlword_toward_enabled(State402 s, bool previous_was_fault_reset);
// The drive's next state for a controlword (the emulator's side).
State402 next_state(State402 s, uint16_t cw);

constexpr uint16_t kCwShutdown = 0x0006, kCwSwitchOn = 0x0007, kCwEnableOperation = 0x000F, kCwDisableVoltage = 0x0000,
                   kCwQuickStop = 0x0002, kCwFaultReset = 0x0080, kCwNewSetpoint = 0x0010, kCwChangeImmediately = 0x0020;
// Statusword bits beyond the state: 10 target reached, 11 internal limit
// active, 12 set-point acknowledge (PP); 14 and 15 are manufacturer-specific:
// the seat emulator reports e-stop on 14 and homed on 15 (configurable in the
// driver, docs/seat.md).
constexpr uint16_t kSwTargetReached = 1u << 10, kSwInternalLimit = 1u << 11, kSwSetpointAck = 1u << 12;

// What the host knows of one drive from the frames it received: TPDO1
// (statusword, position), EMCY (fault code) and heartbeats. Pure, so the
// adaptor and the fuzz target (fuzz/fuzz_seat_canopen.cpp) run the same code.
struct DriveFeedback {
    State402 state = State402::NotReady;
    uint16_t statusword = 0;
    int32_t position = 0;
    bool have_position = false;
    uint16_t emcy = 0;
    int64_t last_tpdo = 0, last_heartbeat = 0;
    bool fresh = false; // a TPDO since the last publish (the caller clears it)
};
// Applies one received frame to drive `node`'s feedback (t: its receive
// time); false if the frame is not that drive's TPDO1, EMCY or heartbeat.
bool take_frame(DriveFeedback& d, uint8_t node, const CanFrame& f, int64_t t);

// The seat.state flags (FOVEA_SEAT_ENABLED, HOMED, FAULT, LIMIT, ESTOP) and
// fault code of two drives; homed_bit / estop_bit: the statusword's
// manufacturer bits (-1 = not reported).
struct SeatStatus {
    uint32_t flags = 0;
    uint16_t fault_code = 0;
};
SeatStatus seat_status(const DriveFeedback (&d)[2], int homed_bit, int estop_bit);

} // namespace fovea::seat_canopen

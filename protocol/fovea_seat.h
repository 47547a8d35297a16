/*
 * Fovea seat protocol: the motion seat's state record and its command ops.
 *
 * A seat is an actuator device (docs/seat.md) with two axes, "pitch" and
 * "roll", in degrees. Clients send fovea_command (fovea_command.h) over the
 * command socket; the daemon's safety envelope shapes every target into a
 * setpoint stream inside the configured limits before any driver sees it.
 * The seat publishes fovea_seat_state on stream "seat.state" (the primary
 * seat) or "seat.state@DEVICE" (others), at the seat's rate.
 *
 * Rules as in fovea_protocol.h: fixed-size little-endian structs, pinned
 * sizes, append-only growth.
 */
#ifndef FOVEA_SEAT_H
#define FOVEA_SEAT_H

#include <stdint.h>

#include "fovea_command.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Record type FOVEA_REC_SEAT_STATE (17, numbered in fovea_protocol.h): stream
 * "seat.state". */

/* Record type FOVEA_REC_HEAD_WORLD (18): streams "head.world" (the primary
 * head source) and "head.world@DEVICE": a fovea_head_pose (fovea_protocol.h)
 * in the room frame. With the head tracker's transmitter on the seat
 * ([vergence] transmitter = "seat") the seat's attitude is composed in and
 * h.flags has FOVEA_POSE_SEAT; with it in the room the pose is the measured one. */
#define FOVEA_POSE_SEAT 0x4u /* fovea_head_pose.h.flags on head.world */

/* Seat-only command ops (fovea_command.op), next to fovea_command_op. */
#define FOVEA_CMD_ACQUIRE 5u /* take the seat's lease for this connection (no motion) */
#define FOVEA_CMD_BURST 6u   /* target[0..1] = pitch, roll (deg); target[2] = peak acceleration
                                (deg/s^2, 0 = the envelope's maximum); target[3] = duration (s,
                                0 = as fast as the envelope allows). Shaped into a smooth profile */
#define FOVEA_CMD_CUE 7u     /* motion cueing: target[0..2] = vehicle specific force (m/s^2, x fwd,
                                y left, z up), target[3..5] = angular velocity (rad/s); the
                                daemon's washout filter turns the stream into attitudes */

/* fovea_seat_state.flags */
#define FOVEA_SEAT_ENABLED 0x1u    /* drive enabled (CiA 402 Operation enabled, Modbus enable coil) */
#define FOVEA_SEAT_HOMED 0x2u      /* position reference known */
#define FOVEA_SEAT_FAULT 0x4u      /* the device reports a fault; fault_code says which */
#define FOVEA_SEAT_LIMIT 0x8u      /* the envelope clamped the target, or a limit switch is hit */
#define FOVEA_SEAT_WATCHDOG 0x10u  /* the controller fell silent or vanished: going to neutral */
#define FOVEA_SEAT_ESTOP 0x20u     /* emergency stop active */
#define FOVEA_SEAT_CONTROLLED 0x40u /* a client holds the lease */
#define FOVEA_SEAT_MOVING 0x80u    /* some axis moves */
#define FOVEA_SEAT_COMM_LOSS 0x100u /* a reply from the device was late, missing or garbled this tick */

/* Seat state (80 bytes). Measured values come from the device's feedback
 * (NaN where the transport has none); commanded ones are the envelope's
 * setpoint sent to the device at t_host_ns. */
typedef struct fovea_seat_state {
    fovea_record_header h;
    uint32_t flags;          /* FOVEA_SEAT_* */
    uint32_t fault_code;     /* device alarm / EMCY error code, 0 = none */
    uint64_t command_seq;    /* last client command applied (fovea_command_reply.command_seq) */
    float pitch_deg;         /* measured */
    float roll_deg;
    float pitch_rate_dps;    /* measured, deg/s */
    float roll_rate_dps;
    float cmd_pitch_deg;     /* commanded setpoint (inside the envelope) */
    float cmd_roll_deg;
    float cmd_pitch_rate_dps;
    float cmd_roll_rate_dps;
} fovea_seat_state;

#ifdef __cplusplus
static_assert(sizeof(fovea_seat_state) == FOVEA_SEAT_STATE_SIZE, "seat state");
#else
_Static_assert(sizeof(fovea_seat_state) == FOVEA_SEAT_STATE_SIZE, "seat state");
#endif

#ifdef __cplusplus
}
#endif

#endif /* FOVEA_SEAT_H */

/*
 * Fovea command protocol 1.0: client -> daemon -> device.
 *
 * Commands go to a device by name; every command gets one reply: accepted,
 * clamped (accepted with the target moved into the device's declared limits)
 * or refused, with a reason. Two ways in, one meaning (docs/protocol.md,
 * "Commands"):
 *   - JSON over the control socket: {"cmd":"actuator","device":..,"op":..};
 *   - binary over RUNTIME/command, a Unix SOCK_SEQPACKET socket: one
 *     fovea_command per packet, one fovea_command_reply back, in order. This
 *     is the path for command streams (a 250 Hz seat).
 * Both need the operator role (SO_PEERCRED, docs/configuration.md [access]).
 *
 * Rules as in fovea_protocol.h: fixed-size little-endian structs, sizes pinned
 * below. Evolution: a struct grows only by appending; `size` says how many
 * bytes the sender filled; a receiver reads the prefix it knows and zero-fills
 * the rest.
 */
#ifndef FOVEA_COMMAND_H
#define FOVEA_COMMAND_H

#include <stdint.h>

#include "fovea_protocol.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FOVEA_COMMAND_SOCKET "command"
/* "FCMD" read as a little-endian uint32. */
#define FOVEA_CMD_MAGIC 0x444D4346u
#define FOVEA_CMD_VERSION 1u
#define FOVEA_CMD_MAX_AXES 8u

typedef enum fovea_command_op {
    FOVEA_CMD_SET_TARGET = 1, /* move toward target[0..axis_count) (axis units); takes control */
    FOVEA_CMD_STOP = 2,       /* hold where it is now; from any operator (an emergency stop) */
    FOVEA_CMD_NEUTRAL = 3,    /* go to the device's declared neutral position; takes control */
    FOVEA_CMD_RELEASE = 4     /* give up control (the device holds) */
} fovea_command_op;

typedef enum fovea_command_status {
    FOVEA_CMD_ACCEPTED = 0,
    FOVEA_CMD_CLAMPED = 1, /* accepted; applied[] is the target within the limits */
    FOVEA_CMD_REFUSED = 2  /* nothing changed; see error and reason */
} fovea_command_status;

typedef enum fovea_command_error {
    FOVEA_CMD_OK = 0,
    FOVEA_CMD_EMALFORMED = 1,    /* bad magic, version, size, op or axis values */
    FOVEA_CMD_EUNKNOWN = 2,      /* no device of that name */
    FOVEA_CMD_EUNSUPPORTED = 3,  /* the device does not take this command */
    FOVEA_CMD_EPERMISSION = 4,   /* the peer lacks the operator role */
    FOVEA_CMD_EBUSY = 5,         /* another connection controls the device */
    FOVEA_CMD_EDEVICE = 6,       /* the device is not streaming (lost, opening, stopped) */
    FOVEA_CMD_EQUEUE = 7         /* the device's command queue is full */
} fovea_command_error;

/* Client -> daemon (120 bytes). */
typedef struct fovea_command {
    uint32_t magic;       /* FOVEA_CMD_MAGIC */
    uint16_t version;     /* FOVEA_CMD_VERSION */
    uint16_t op;          /* fovea_command_op */
    uint32_t size;        /* sizeof(fovea_command) as the sender knows it */
    uint32_t axis_count;  /* SET_TARGET: entries of target[] used; must equal the device's axis count */
    uint64_t client_seq;  /* echoed in the reply */
    char device[32];      /* device name from the config, NUL-terminated */
    double target[FOVEA_CMD_MAX_AXES]; /* SET_TARGET: per axis, in the axis' declared unit */
} fovea_command;

/* Daemon -> client (200 bytes). */
typedef struct fovea_command_reply {
    uint32_t magic;       /* FOVEA_CMD_MAGIC */
    uint16_t version;     /* FOVEA_CMD_VERSION */
    uint16_t status;      /* fovea_command_status */
    uint32_t size;        /* sizeof(fovea_command_reply) */
    uint32_t error;       /* fovea_command_error; 0 unless refused */
    uint64_t client_seq;  /* from the command */
    uint64_t command_seq; /* the daemon's number for this command on the device (0 if refused);
                             the device reports the last one applied in its state records */
    uint32_t axis_count;  /* entries of applied[] used */
    uint32_t reserved;
    double applied[FOVEA_CMD_MAX_AXES]; /* the target as sent to the device */
    char reason[96];      /* NUL-terminated: why refused or clamped; "" when accepted */
} fovea_command_reply;

/* ---- actuator state: what an actuator publishes on its state stream ---- */

/* Record type of actuator state records (stream "actuator.state@DEVICE"). */
#define FOVEA_REC_ACTUATOR_STATE 16u

/* fovea_actuator_state.h.flags */
#define FOVEA_ACT_MOVING 0x1u    /* some axis moves */
#define FOVEA_ACT_HOLDING 0x2u   /* stopped by a stop command or a released controller */
#define FOVEA_ACT_AT_TARGET 0x4u /* every axis is within its tolerance of the target */
#define FOVEA_ACT_CONTROLLED 0x8u /* a target from a client is being tracked */

/* Actuator state (144 bytes): measured position and velocity per axis. */
typedef struct fovea_actuator_state {
    fovea_record_header h;
    uint32_t axis_count;
    uint32_t reserved;
    uint64_t command_seq;              /* last command applied (reply.command_seq) */
    float position[FOVEA_CMD_MAX_AXES]; /* measured, axis unit */
    float velocity[FOVEA_CMD_MAX_AXES]; /* axis unit per second */
    float target[FOVEA_CMD_MAX_AXES];   /* the target being tracked */
} fovea_actuator_state;

#ifdef __cplusplus
#define FOVEA_CMD_STATIC_ASSERT(c, m) static_assert(c, m)
#else
#define FOVEA_CMD_STATIC_ASSERT(c, m) _Static_assert(c, m)
#endif
FOVEA_CMD_STATIC_ASSERT(sizeof(fovea_command) == 120, "command");
FOVEA_CMD_STATIC_ASSERT(sizeof(fovea_command_reply) == 200, "command reply");
FOVEA_CMD_STATIC_ASSERT(sizeof(fovea_actuator_state) == 144, "actuator state");

#ifdef __cplusplus
}
#endif

#endif /* FOVEA_COMMAND_H */

// The motion seat's calls of libfovea: fovea_command_send with the seat ops
// of protocol/fovea_seat.h. The daemon checks and shapes; nothing here does.
#include "fovea/fovea.h"

#include "error.h"

using fovea::client::fail;

extern "C" {

int fovea_seat_acquire(fovea_commander* c, const char* seat, fovea_command_reply* r) {
    return fovea_command_send(c, seat, FOVEA_CMD_ACQUIRE, nullptr, 0, r);
}
int fovea_seat_release(fovea_commander* c, const char* seat, fovea_command_reply* r) {
    return fovea_command_send(c, seat, FOVEA_CMD_RELEASE, nullptr, 0, r);
}
int fovea_seat_move(fovea_commander* c, const char* seat, double pitch, double roll, fovea_command_reply* r) {
    const double t[2] = {pitch, roll};
    return fovea_command_send(c, seat, FOVEA_CMD_SET_TARGET, t, 2, r);
}
int fovea_seat_burst(fovea_commander* c, const char* seat, double pitch, double roll, double peak_accel,
                     double duration, fovea_command_reply* r) {
    const double t[4] = {pitch, roll, peak_accel, duration};
    return fovea_command_send(c, seat, FOVEA_CMD_BURST, t, 4, r);
}
int fovea_seat_cue(fovea_commander* c, const char* seat, const double f[3], const double w[3],
                   fovea_command_reply* r) {
    if (!f) return fail(FOVEA_ERR_ARGUMENT, "NULL specific force");
    const double t[6] = {f[0], f[1], f[2], w ? w[0] : 0, w ? w[1] : 0, w ? w[2] : 0};
    return fovea_command_send(c, seat, FOVEA_CMD_CUE, t, 6, r);
}
int fovea_seat_neutral(fovea_commander* c, const char* seat, fovea_command_reply* r) {
    return fovea_command_send(c, seat, FOVEA_CMD_NEUTRAL, nullptr, 0, r);
}
int fovea_seat_stop(fovea_commander* c, const char* seat, fovea_command_reply* r) {
    return fovea_command_send(c, seat, FOVEA_CMD_STOP, nullptr, 0, r);
}

} // extern "C"

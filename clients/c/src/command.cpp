// The command channel of libfovea: binary commands over RUNTIME/command
// (SOCK_SEQPACKET), one fovea_command per call, its fovea_command_reply back.
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>

#include "error.h"
#include "fovea/fovea.h"
#include "fovea_os.h"

using fovea::client::fail;

struct fovea_commander {
    int fd = -1;
    uint64_t seq = 0;
    int timeout_ms = 2000;
};

extern "C" {

int fovea_command_open(fovea_commander** out, const char* runtime_dir) {
    if (!out) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    *out = nullptr;
    char def[4096];
    if (!runtime_dir) {
        fovea_default_runtime_dir(def, sizeof def);
        runtime_dir = def;
    }
    std::string path = std::string(runtime_dir) + "/" FOVEA_COMMAND_SOCKET;
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    if (path.size() >= sizeof a.sun_path) return fail(FOVEA_ERR_ARGUMENT, "command socket path too long: {}", path);
    std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
    int fd = socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
    if (fd < 0) return fail(FOVEA_ERR_SYSTEM, "socket: {}", std::strerror(errno));
    if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        int e = errno;
        close(fd);
        return fail(FOVEA_ERR_NO_DAEMON, "cannot connect to {}: {}", path, std::strerror(e));
    }
    *out = new fovea_commander{fd};
    return FOVEA_OK;
}

void fovea_command_close(fovea_commander* c) {
    if (!c) return;
    close(c->fd);
    delete c;
}

int fovea_command_send(fovea_commander* c, const char* device, uint16_t op, const double* target,
                       uint32_t axis_count, fovea_command_reply* reply) {
    if (!c || !device || !reply || (axis_count && !target)) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    size_t n = std::strlen(device);
    if (n == 0 || n >= 32) return fail(FOVEA_ERR_ARGUMENT, "device name of {} bytes (1 to 31)", n);
    if (axis_count > FOVEA_CMD_MAX_AXES) return fail(FOVEA_ERR_ARGUMENT, "{} axis values (at most {})", axis_count, FOVEA_CMD_MAX_AXES);
    fovea_command cmd{};
    cmd.magic = FOVEA_CMD_MAGIC;
    cmd.version = FOVEA_CMD_VERSION;
    cmd.op = op;
    cmd.size = sizeof cmd;
    cmd.axis_count = axis_count;
    cmd.client_seq = ++c->seq;
    std::memcpy(cmd.device, device, n);
    for (uint32_t i = 0; i < axis_count; ++i) cmd.target[i] = target[i];
    if (send(c->fd, &cmd, sizeof cmd, MSG_NOSIGNAL) != ssize_t(sizeof cmd))
        return fail(FOVEA_ERR_SYSTEM, "command send: {}", std::strerror(errno));
    timeval tv{c->timeout_ms / 1000, (c->timeout_ms % 1000) * 1000};
    setsockopt(c->fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    ssize_t got = recv(c->fd, reply, sizeof *reply, 0);
    if (got < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return fail(FOVEA_ERR_TIMEOUT, "no command reply");
    if (got < ssize_t(offsetof(fovea_command_reply, applied)) || reply->magic != FOVEA_CMD_MAGIC ||
        reply->client_seq != cmd.client_seq)
        return fail(FOVEA_ERR_PROTOCOL, "bad command reply ({} bytes)", got);
    if (reply->status == FOVEA_CMD_REFUSED) return fail(FOVEA_ERR_DAEMON, "{}", reply->reason);
    return FOVEA_OK;
}

int fovea_actuator_set_target(fovea_commander* c, const char* device, const double* target, uint32_t n,
                              fovea_command_reply* reply) {
    return fovea_command_send(c, device, FOVEA_CMD_SET_TARGET, target, n, reply);
}
int fovea_actuator_stop(fovea_commander* c, const char* device, fovea_command_reply* reply) {
    return fovea_command_send(c, device, FOVEA_CMD_STOP, nullptr, 0, reply);
}
int fovea_actuator_neutral(fovea_commander* c, const char* device, fovea_command_reply* reply) {
    return fovea_command_send(c, device, FOVEA_CMD_NEUTRAL, nullptr, 0, reply);
}

} // extern "C"

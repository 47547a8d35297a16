// Test support: the binary command socket (SOCK_SEQPACKET), one command per
// packet, one reply back.
#pragma once

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <stdexcept>
#include <string>

#include "fovea_command.h"

namespace fovea::test {

class CommandSocket {
public:
    explicit CommandSocket(const std::string& runtime) {
        fd_ = socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
        sockaddr_un a{};
        a.sun_family = AF_UNIX;
        std::string p = runtime + "/" FOVEA_COMMAND_SOCKET;
        std::memcpy(a.sun_path, p.c_str(), p.size() + 1);
        if (connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
            close(fd_);
            throw std::runtime_error("cannot connect to " + p);
        }
        timeval tv{5, 0};
        setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    }
    ~CommandSocket() { close(fd_); }
    CommandSocket(const CommandSocket&) = delete;
    CommandSocket& operator=(const CommandSocket&) = delete;

    fovea_command_reply raw(const void* p, size_t n) {
        if (send(fd_, p, n, MSG_NOSIGNAL) != ssize_t(n)) throw std::runtime_error("command send failed");
        fovea_command_reply r{};
        if (recv(fd_, &r, sizeof r, 0) != ssize_t(sizeof r)) throw std::runtime_error("no command reply");
        return r;
    }
    static fovea_command make(const std::string& device, uint16_t op, std::initializer_list<double> target = {}) {
        fovea_command c{};
        c.magic = FOVEA_CMD_MAGIC;
        c.version = FOVEA_CMD_VERSION;
        c.size = sizeof c;
        c.op = op;
        std::snprintf(c.device, sizeof c.device, "%s", device.c_str());
        for (double v : target) c.target[c.axis_count++] = v;
        return c;
    }
    fovea_command_reply send_cmd(const fovea_command& c) { return raw(&c, sizeof c); }

private:
    int fd_ = -1;
};

} // namespace fovea::test

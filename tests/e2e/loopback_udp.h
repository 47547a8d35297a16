// Test support for UDP on this host: a socket of the test's own on
// 127.0.0.1, on a port the kernel picked (a scripted peer, a port where
// nothing answers, a port held so that the daemon cannot bind it, or,
// released at once, a free port); and a libfovea subscriber to one stream.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <stdexcept>

#include "fovea/fovea.h"

namespace fovea::test {

struct LoopbackUdp {
    int fd = socket(AF_INET, SOCK_DGRAM, 0);
    int port = 0;
    LoopbackUdp() {
        sockaddr_in a{};
        a.sin_family = AF_INET;
        inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
        if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
            throw std::runtime_error("bind a loopback UDP socket");
        socklen_t len = sizeof a;
        getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
        port = ntohs(a.sin_port);
    }
    LoopbackUdp(const LoopbackUdp&) = delete;
    LoopbackUdp& operator=(const LoopbackUdp&) = delete;
    ~LoopbackUdp() { release(); }
    void release() {
        if (fd >= 0) close(fd);
        fd = -1;
    }
};

// A libfovea subscriber to one stream of the daemon on 127.0.0.1:port
// (nullptr on failure, fovea_last_error() says why).
inline fovea_udp* subscribe_one(int port, uint32_t stream) {
    const uint32_t ids[] = {stream};
    fovea_udp_config cfg{};
    cfg.size = sizeof cfg;
    cfg.port = uint16_t(port);
    cfg.stream_ids = ids;
    cfg.stream_id_count = 1;
    fovea_udp* u = nullptr;
    return fovea_udp_open_config(&u, &cfg) == FOVEA_OK ? u : nullptr;
}

} // namespace fovea::test

#include "udp_socket.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>

#include "client.h"
#include "error.h"
#include "fovea/fovea.h"

namespace fovea::client {

int udp_connect(const char* host, uint16_t port, const char* what, int& fd, std::string& where) {
    fd = -1;
    host = host ? host : "127.0.0.1";
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port ? port : FOVEA_UDP_DEFAULT_PORT);
    where = std::string(host) + ":" + std::to_string(ntohs(a.sin_port));
    if (inet_pton(AF_INET, host, &a.sin_addr) != 1)
        return fail(FOVEA_ERR_ARGUMENT, "{}: '{}' is not an IPv4 address", what, host);
    fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0 || connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        const int e = errno;
        if (fd >= 0) close(fd);
        fd = -1;
        return fail(FOVEA_ERR_SYSTEM, "{}: udp connect {}: {}", what, where, std::strerror(e));
    }
    return FOVEA_OK;
}

int udp_exchange(int fd, int tries, int try_ms, const std::function<int()>& send,
                 const std::function<int(const fovea_dgram_header&, const void*, size_t)>& heard) {
    for (int attempt = 0; attempt < tries; ++attempt) {
        int r = send();
        if (r != FOVEA_OK) return r;
        for (int64_t until = mono_ns() + int64_t(try_ms) * 1'000'000, left; (left = until - mono_ns()) > 0;) {
            pollfd p{fd, POLLIN, 0};
            if (poll(&p, 1, int((left + 999'999) / 1'000'000)) <= 0) continue;
            alignas(8) uint8_t buf[FOVEA_DGRAM_MAX];
            const ssize_t n = recv(fd, buf, sizeof buf, 0);
            fovea_dgram_header h;
            const void* body;
            size_t body_len;
            if (n < 0 || fovea_decode_datagram(buf, size_t(n), &h, &body, &body_len) != FOVEA_OK) continue;
            r = heard(h, body, body_len);
            if (r == kNotMine) continue;
            if (r != kAskAgain) return r;
            if ((r = send()) != FOVEA_OK) return r;
            until = mono_ns() + int64_t(try_ms) * 1'000'000;
        }
    }
    return FOVEA_ERR_TIMEOUT;
}

bool udp_send(int fd, const void* data, size_t len, int flags) {
    ssize_t n = send(fd, data, len, flags);
    if (n < 0 && errno == ECONNREFUSED) n = send(fd, data, len, flags);
    return n == ssize_t(len);
}

uint64_t random_nonce() {
    std::random_device rd;
    return rd() | (uint64_t(rd()) << 32);
}

} // namespace fovea::client

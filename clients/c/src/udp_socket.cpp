#include "udp_socket.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>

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

uint64_t random_nonce() {
    std::random_device rd;
    return rd() | (uint64_t(rd()) << 32);
}

} // namespace fovea::client

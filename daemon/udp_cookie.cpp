#include "udp_cookie.h"

#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <sys/random.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace fovea {

UdpCookies::UdpCookies() {
    if (getrandom(key_.data(), key_.size(), 0) != ssize_t(key_.size()))
        throw std::runtime_error(std::string("udp cookie key: getrandom: ") + std::strerror(errno));
}

uint64_t UdpCookies::mac(const sockaddr_in& a, int64_t epoch) const {
    uint8_t msg[14];
    std::memcpy(msg, &a.sin_addr.s_addr, 4);
    std::memcpy(msg + 4, &a.sin_port, 2);
    std::memcpy(msg + 6, &epoch, 8);
    uint8_t out[EVP_MAX_MD_SIZE];
    unsigned len = 0;
    HMAC(EVP_sha256(), key_.data(), int(key_.size()), msg, sizeof msg, out, &len);
    uint64_t c;
    std::memcpy(&c, out, sizeof c);
    return c;
}

uint64_t UdpCookies::make(const sockaddr_in& a, int64_t now_ns) const { return mac(a, now_ns / kEpochNs); }

bool UdpCookies::check(uint64_t cookie, const sockaddr_in& a, int64_t now_ns) const {
    const int64_t e = now_ns / kEpochNs;
    return cookie == mac(a, e) || cookie == mac(a, e - 1);
}

bool UdpCookies::exempt(const sockaddr_in& a) { return (ntohl(a.sin_addr.s_addr) >> 24) == 127; }

} // namespace fovea

// Return-routability cookies for UDP subscriptions (docs/protocol.md §5.1).
// A forged source address cannot receive the CHALLENGE, so it cannot present
// the cookie: spoofed subscribes neither stream to a victim nor fill the
// table, and spoofed unsubscribes cannot kick a client. Stateless: the cookie
// is a keyed MAC of the address, port and a 30 s epoch; the current and the
// previous epoch are accepted (valid 30 to 60 s).
#pragma once

#include <netinet/in.h>

#include <array>
#include <cstdint>

namespace fovea {

class UdpCookies {
public:
    static constexpr int64_t kEpochNs = 30'000'000'000;
    UdpCookies(); // a fresh random key per daemon run

    uint64_t make(const sockaddr_in& a, int64_t now_ns) const;
    bool check(uint64_t cookie, const sockaddr_in& a, int64_t now_ns) const;
    // Loopback sources cannot be forged from the network (the kernel drops
    // 127/8 arriving elsewhere): they need no cookie, so 1.0 clients on the
    // daemon's host work as before.
    static bool exempt(const sockaddr_in& a);

private:
    uint64_t mac(const sockaddr_in& a, int64_t epoch) const;
    std::array<uint8_t, 32> key_{};
};

} // namespace fovea

// Datagrams to the daemon's UDP port (daemon/udp_publisher.cpp: SUBSCRIBE
// and UNSUBSCRIBE parsing, the time and streams requests), from a real
// socket of a running fovead's lab network. The input is one datagram; then
// an UNSUBSCRIBE clears what it may have set up, and a probe SUBSCRIBE (no
// streams, a random nonce) must be answered: the daemon kept serving and
// handled the datagrams in order. No reply to the input, of any kind, is
// longer than the input: nothing amplifies (protocol §5).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/random.h>

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "daemon_harness.h"
#include "fovea_protocol.h"

using namespace fovea;

namespace {
int udp_socket(uint16_t port) {
    int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    FUZZ_CHECK(fd >= 0 && connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
    timeval tv{5, 0};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    int rcvbuf = 1 << 20;
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    return fd;
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    auto& d = fuzz::DaemonHarness::get();
    static int fd = udp_socket(d.udp_port());
    // A fresh random nonce per probe: a counter was learnt by the fuzzer (its
    // comparison tracing saw the check below), which then sent a request
    // with the next probe's nonce and took the daemon's answer to it for the
    // probe's (found after 610,568 runs).
    uint64_t nonce;
    FUZZ_CHECK(getrandom(&nonce, sizeof nonce, 0) == ssize_t(sizeof nonce));
    if (size > 65507) return 0;
    (void)fuzz::send_retry(fd, data, size, 0);
    fovea_dgram_header un = fovea_dgram_header_make(FOVEA_DGRAM_UNSUBSCRIBE);
    FUZZ_CHECK(fuzz::send_retry(fd, &un, sizeof un, 0) == ssize_t(sizeof un));
    uint8_t probe[sizeof(fovea_dgram_header) + sizeof(fovea_subscribe_body)];
    fovea_dgram_header h = fovea_dgram_header_make(FOVEA_DGRAM_SUBSCRIBE);
    fovea_subscribe_body b{};
    b.client_nonce = nonce;
    std::memcpy(probe, &h, sizeof h);
    std::memcpy(probe + sizeof h, &b, sizeof b);
    FUZZ_CHECK(fuzz::send_retry(fd, probe, sizeof probe, 0) == ssize_t(sizeof probe));
    alignas(8) uint8_t buf[FOVEA_DGRAM_MAX + 64];
    for (;;) { // data for a subscription the input made may come first
        ssize_t n = fuzz::recv_retry(fd, buf, sizeof buf, 0);
        FUZZ_CHECK(n >= 0); // timeout: the daemon stopped answering
        fovea_dgram_header r;
        if (size_t(n) < sizeof r) continue;
        std::memcpy(&r, buf, sizeof r);
        fovea_ack_body a{};
        const size_t hs = fovea_dgram_header_size(&r);
        if (hs + sizeof a <= size_t(n)) std::memcpy(&a, buf + hs, sizeof a);
        if (r.kind == FOVEA_DGRAM_ERROR && a.client_nonce == nonce) { // the probe's answer
            FUZZ_CHECK(a.status == FOVEA_DGRAM_EBADSTREAM);
            return 0;
        }
        // Anything else but data answers the input: never longer than it.
        if (r.kind != FOVEA_DGRAM_DATA) FUZZ_CHECK(size_t(n) <= size);
    }
}

// Datagrams to a UDP subscriber (clients/c/src/udp.cpp, decode.cpp: what
// libfovea's fovea_udp_recv makes of whatever reaches its port). A stand-in
// daemon on a real loopback socket acknowledges the subscription; each input
// is one datagram from it, followed by a valid sentinel DATA datagram, and
// fovea_udp_recv is called until the sentinel comes out. What it returns
// fits the caller's buffer and names a stream that was asked for.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <thread>

#include <fovea/fovea.h>

#include "fuzz_check.h"

namespace {

constexpr uint32_t kIds[] = {0, 1, 2, 3, 4, 5, 6, 9}; // 9: not classic, so the client speaks 1.1
constexpr uint64_t kSentinelMark = 0x5e171e15e171e1ull;
uint64_t sentinel_seq = 1000;

struct FakeDaemon {
    int fd = -1;
    sockaddr_in client{};
    fovea_udp* u = nullptr;

    FakeDaemon() {
        fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        FUZZ_CHECK(fd >= 0 && bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
        socklen_t len = sizeof a;
        getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
        // Acknowledges every SUBSCRIBE (the first and each renewal), forever.
        std::thread([this] {
            alignas(8) uint8_t m[2048];
            for (;;) {
                sockaddr_in from{};
                socklen_t fl = sizeof from;
                ssize_t n = recvfrom(fd, m, sizeof m, 0, reinterpret_cast<sockaddr*>(&from), &fl);
                fovea_dgram_header h;
                if (n < ssize_t(sizeof h + sizeof(fovea_subscribe_body))) continue;
                std::memcpy(&h, m, sizeof h);
                if (h.kind != FOVEA_DGRAM_SUBSCRIBE) continue;
                fovea_subscribe_body b;
                std::memcpy(&b, m + fovea_dgram_header_size(&h), sizeof b);
                uint8_t ack[sizeof(fovea_dgram_header) + sizeof(fovea_ack_body)];
                fovea_dgram_header ah = fovea_dgram_header_make(FOVEA_DGRAM_ACK);
                ah.generation = 7;
                fovea_ack_body ab{b.client_nonce, 5000, FOVEA_DGRAM_OK};
                std::memcpy(ack, &ah, sizeof ah);
                std::memcpy(ack + sizeof ah, &ab, sizeof ab);
                client = from;
                sendto(fd, ack, sizeof ack, 0, reinterpret_cast<sockaddr*>(&from), fl);
            }
        }).detach();
        fovea_udp_config c{};
        c.size = sizeof c;
        c.port = ntohs(a.sin_port);
        c.stream_ids = kIds;
        c.stream_id_count = sizeof kIds / sizeof kIds[0];
        FUZZ_CHECK(fovea_udp_open_config(&u, &c) == FOVEA_OK);
    }
    void send_to_client(const void* p, size_t n) {
        (void)sendto(fd, p, n, 0, reinterpret_cast<const sockaddr*>(&client), sizeof client);
    }
};

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static FakeDaemon* d = new FakeDaemon; // its thread outlives every input
    if (size > 65507) return 0;
    d->send_to_client(data, size);
    alignas(8) uint8_t sentinel[sizeof(fovea_dgram_header) + sizeof(fovea_gaze_sample)]{};
    fovea_dgram_header h = fovea_dgram_header_make(FOVEA_DGRAM_DATA);
    h.stream_id = FOVEA_STREAM_GAZE;
    h.record_size = sizeof(fovea_gaze_sample);
    h.count = 1;
    h.generation = 7;
    h.dgram_seq = ++sentinel_seq;
    fovea_gaze_sample g{};
    g.source_seq = kSentinelMark;
    std::memcpy(sentinel, &h, sizeof h);
    std::memcpy(sentinel + sizeof h, &g, sizeof g);
    d->send_to_client(sentinel, sizeof sentinel);
    alignas(8) static uint8_t records[65536]; // ASan sees any write past it
    for (;;) {
        uint32_t sid = UINT32_MAX;
        size_t n = SIZE_MAX;
        uint64_t lost = 0;
        int r = fovea_udp_recv(d->u, records, sizeof records, &sid, &n, &lost, 2000);
        FUZZ_CHECK(r != FOVEA_ERR_TIMEOUT); // the sentinel is always there
        if (r != FOVEA_OK) continue;        // refused with a message: the next call goes on
        bool asked = false;
        for (uint32_t id : kIds) asked |= id == sid;
        FUZZ_CHECK(asked);
        FUZZ_CHECK(n >= 1);
        fovea_gaze_sample first;
        std::memcpy(&first, records, sizeof first);
        if (sid == FOVEA_STREAM_GAZE && n == 1 && first.source_seq == kSentinelMark) break;
    }
    return 0;
}

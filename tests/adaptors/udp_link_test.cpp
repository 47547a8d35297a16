// UdpLink (the SMI data port) takes datagrams from its peer host only
// (issue 11): real UDP sockets on loopback addresses 127.0.0.2 and .3.
#include "udp_link.h"

#include <arpa/inet.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <string>

#include <gtest/gtest.h>

namespace {

// Sends text from a socket bound to host (any port) to 127.0.0.1:port.
void send_from(const char* host, uint16_t port, const std::string& text) {
    int fd = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in me{};
    me.sin_family = AF_INET;
    inet_pton(AF_INET, host, &me.sin_addr);
    ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&me), sizeof me), 0) << std::strerror(errno);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(port);
    inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
    ASSERT_EQ(sendto(fd, text.data(), text.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
              ssize_t(text.size()));
    close(fd);
}

std::string recv_text(fovea::UdpLink& link) {
    uint8_t buf[256];
    for (int i = 0; i < 20; ++i) { // 20 x 50 ms: a datagram on loopback is there at once
        size_t n = link.recv(buf, 50, nullptr);
        if (n) return std::string(reinterpret_cast<char*>(buf), n);
    }
    return "";
}

TEST(UdpLink, DatagramsFromAnotherHostAreDroppedAndCounted) {
    fovea::UdpLink link("127.0.0.1", 0, "127.0.0.2", 4444); // the tracker is 127.0.0.2
    const uint16_t port = link.local_port();
    send_from("127.0.0.3", port, "ET_CAL 9\n"); // an attacker on the lab network
    send_from("127.0.0.2", port, "ET_SPL 1 2 3\n");
    EXPECT_EQ(recv_text(link), "ET_SPL 1 2 3\n");
    EXPECT_EQ(link.foreign(), 1u);
}

TEST(UdpLink, AnotherSocketCannotShareThePort) {
    fovea::UdpLink link("127.0.0.1", 0, "127.0.0.2", 4444);
    int fd = socket(AF_INET, SOCK_DGRAM, 0);
    int one = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(link.local_port());
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    EXPECT_NE(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0); // with SO_REUSEADDR on both it would bind
    close(fd);
}

} // namespace

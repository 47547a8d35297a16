// Test support: this machine as another host of the lab network sees it. A
// datagram from the LAN address is not from loopback, so the daemon treats
// it as it treats a lab PC's (protocol §5.1: cookies, no amplification).
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>

namespace fovea::test {

// This host's address on a non-loopback interface ("" if none): the source a
// lab PC's datagrams would have. connect() on UDP sends nothing.
inline std::string lan_address() {
    int s = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in probe{};
    probe.sin_family = AF_INET;
    probe.sin_port = htons(9);
    inet_pton(AF_INET, "192.0.2.1", &probe.sin_addr);
    std::string out;
    if (connect(s, reinterpret_cast<sockaddr*>(&probe), sizeof probe) == 0) {
        sockaddr_in me{};
        socklen_t len = sizeof me;
        getsockname(s, reinterpret_cast<sockaddr*>(&me), &len);
        char buf[INET_ADDRSTRLEN];
        inet_ntop(AF_INET, &me.sin_addr, buf, sizeof buf);
        if ((ntohl(me.sin_addr.s_addr) >> 24) != 127) out = buf;
    }
    close(s);
    return out;
}

// A daemon bound to every address, as a lab's is for its other hosts.
inline std::string bound_to_all(std::string cfg) {
    cfg.replace(cfg.find("port = 0"), 8, "port = 0\nbind = \"0.0.0.0\"");
    return cfg;
}

} // namespace fovea::test

// UDP datagram link: bound to a local address/port, sending to one peer.
// The SMI iView X model: commands go to the tracker's port (4444), samples
// arrive on our port (5555); both are configuration. Only datagrams from the
// peer's address are delivered: others are dropped and counted.
#pragma once

#include <netinet/in.h>

#include <cstdint>
#include <string>

#include "byte_stream.h"

namespace fovea {

// Resolves a numeric IPv4 address or host name; throws DeviceError.
sockaddr_in resolve_ipv4(const std::string& host, uint16_t port);

class UdpLink final : public DatagramLink {
public:
    // Binds local_host:local_port (port 0 = any) and sends to peer_host:peer_port.
    UdpLink(const std::string& local_host, uint16_t local_port, const std::string& peer_host,
            uint16_t peer_port);
    ~UdpLink() override;
    UdpLink(const UdpLink&) = delete;
    UdpLink& operator=(const UdpLink&) = delete;

    size_t recv(std::span<uint8_t> buf, int timeout_ms, int64_t* t_ns) override;
    void send(std::span<const uint8_t> datagram) override;
    std::string describe() const override;
    uint16_t local_port() const;
    // Datagrams dropped because they came from another host than the peer.
    uint64_t foreign() const { return foreign_; }

private:
    int fd_ = -1;
    uint64_t foreign_ = 0;
    sockaddr_in peer_{};
    std::string desc_;
};

} // namespace fovea

// The device's end of a TCP connection, for replaying Modbus TCP logs: it
// listens on loopback and serves one host connection at a time, with the
// same calls as Pty (write_all, read_some, hangup, open), so the byte
// replayer plays either. A host that closes and reconnects is accepted again.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace fovea::sim {

class TcpLink {
public:
    explicit TcpLink(std::string host = "127.0.0.1", int port = 0);
    ~TcpLink();
    TcpLink(const TcpLink&) = delete;
    TcpLink& operator=(const TcpLink&) = delete;

    void open();   // listens (first call); throws std::runtime_error
    void hangup(); // closes the host's connection (the device hung up)
    int port() const { return port_; }
    bool connected() const { return conn_ >= 0; }
    // Writes all bytes to the host, waiting up to 1.5 s for it to connect;
    // false without a connection.
    bool write_all(const void* p, size_t n);
    // What the host sent within timeout_ms (accepting it first if needed).
    size_t read_some(void* p, size_t n, int timeout_ms);

private:
    bool accept_host(int timeout_ms);
    std::string host_;
    int port_, listen_ = -1, conn_ = -1;
};

} // namespace fovea::sim

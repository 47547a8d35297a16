// The two transport shapes adaptors read from: a byte stream (serial line,
// pty) and a datagram link (UDP). Real implementations live next to this
// header; tests and the raw-traffic recorder wrap them behind the same
// interface, so an adaptor never knows whether it is being recorded.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace fovea {

class ByteStream {
public:
    virtual ~ByteStream() = default;
    // Waits up to timeout_ms for bytes and reads what is there (at most
    // buf.size()). Returns 0 on timeout; *t_ns = CLOCK_MONOTONIC of the read.
    // Throws DeviceError on EOF, hang-up or read error.
    virtual size_t read(std::span<uint8_t> buf, int timeout_ms, int64_t* t_ns) = 0;
    // Writes everything or throws DeviceError.
    virtual void write(std::span<const uint8_t> bytes) = 0;
    // Drives RTS (the Flock's reset line). False where the line cannot be
    // driven (a pty has no modem lines): the caller carries on without it.
    virtual bool set_rts(bool on) = 0;
    // Discards unread input (stale bytes from before the init sequence).
    virtual void flush_input() = 0;
    virtual std::string describe() const = 0;
};

class DatagramLink {
public:
    virtual ~DatagramLink() = default;
    // One datagram into buf (truncated to buf.size()); 0 on timeout.
    // Throws DeviceError on socket errors.
    virtual size_t recv(std::span<uint8_t> buf, int timeout_ms, int64_t* t_ns) = 0;
    virtual void send(std::span<const uint8_t> datagram) = 0;
    virtual std::string describe() const = 0;
};

} // namespace fovea

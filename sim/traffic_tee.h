// A logging relay between a host and a byte-stream device, for transports
// whose library owns the line (libmodbus has no byte hook): the host talks
// to the tee's end (a pty for RTU, a loopback TCP listener for TCP), the
// tee passes every chunk on to the device (its tty, or a TCP connection)
// and back, and writes each one with its direction and CLOCK_MONOTONIC read
// time into a device log (device_log.h) that `fovea-sim regress` replays.
// A host that reconnects (TCP) gets a fresh device connection and a
// "reopen" event in the log.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "device_log.h"
#include "pty.h"
#include "tcp_link.h"

namespace fovea::sim {

struct TeeOptions {
    bool tcp = false;
    std::string link;    // serial: symlink to the host's pty (optional)
    std::string device;  // serial: the device's tty path; tcp: HOST:PORT
};

class TrafficTee {
public:
    explicit TrafficTee(TeeOptions o);
    ~TrafficTee();
    TrafficTee(const TrafficTee&) = delete;
    TrafficTee& operator=(const TrafficTee&) = delete;
    void start();                           // the host's end; throws std::runtime_error
    std::string path() const;               // serial: what the host opens
    int port() const;                       // tcp: where the host connects
    // Creates the log (header: device, transport "serial" or "tcp",
    // settings, Fovea-Config); before run(). Throws std::runtime_error.
    void open_log(const std::string& path, LogHeader h);
    void run(const std::atomic<bool>& stop);
    // From now on the log ends after the first device->host chunk for which
    // last(chunk) holds (a reply that completes the host's cycle), so a
    // replay stops where the host had just published. ended() is true
    // before that chunk reaches the host.
    void end_after(std::function<bool(std::span<const uint8_t>)> last);
    bool ended() const { return ended_.load(); }

private:
    bool connect_device();
    void close_device();
    TeeOptions o_;
    std::unique_ptr<DeviceLogWriter> log_;
    Pty pty_;
    std::unique_ptr<TcpLink> host_tcp_;
    int dev_ = -1;
    bool tcp_;
    std::function<bool(std::span<const uint8_t>)> last_;
    std::atomic<bool> ending_{false}, ended_{false};
};

// Modbus: a chunk that is one whole read reply (FC 03/04), RTU or TCP.
bool modbus_read_reply(std::span<const uint8_t> chunk, bool tcp);

} // namespace fovea::sim

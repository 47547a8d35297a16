// `fovea-sim replay LOG`: plays a raw device log back through a pty (serial
// logs), a TCP listener (tcp logs: Modbus TCP) or UDP (datagram logs) so that the daemon cannot tell it from the
// device (gpsfake's design). Device->host entries keep their original
// timing (scaled by speed; speed 0 = as fast as the reader takes it).
// Host->device entries are synchronisation points: replay waits until the
// host has sent that much (as the device would wait for a command), then
// re-anchors its clock. A logged hang-up closes the pty (the link goes away,
// as a USB adaptor's node does) and reopens it midway between the host's
// last failed and its successful logged reopen, so a host that retries on
// the logged schedule fails and succeeds the same number of times.
#pragma once

#include <netinet/in.h>

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "device_log.h"
#include "pty.h"
#include "replay_clock.h"
#include "tcp_link.h"

namespace fovea::sim {

struct ReplayOptions {
    std::string log;
    std::string link;          // serial: symlink for the pty slave
    double speed = 1.0;        // 0 = as fast as possible
    std::string host = "127.0.0.1";
    int command_port = -1;     // udp: default from the log's settings; tcp: the port to listen on (0 = free)
    int data_port = -1;
    int sync_timeout_ms = 1500;
    // serial: registers each entry's logged time, and waits for the host to
    // take what was written before a hang-up and at the end (regress).
    ReplayClock* clock = nullptr;
};

class Replayer {
public:
    explicit Replayer(const ReplayOptions& o); // reads the whole log; throws on a bad log
    ~Replayer();
    void start();                               // opens the pty / binds the port
    const LogHeader& header() const { return header_; }
    std::string path() const;                   // serial: what the host opens
    uint16_t command_port() const;              // udp
    int tcp_port() const { return tcp_ ? tcp_->port() : 0; } // tcp: where the host connects
    void run(const std::atomic<bool>& stop);
    bool finished() const { return finished_.load(); }
    // serial with a clock: the host has taken every logged device->host byte
    // (the recording ended here: stop the host before its timeouts run).
    bool delivered() const { return delivered_.load(); }
    // The last logged device->host bytes are being written: the host's next
    // record is the recording's last (regress stops the adaptor there).
    bool last_sent() const { return last_sent_.load(); }

private:
    // serial and tcp: a byte stream, through a Pty or a TcpLink.
    template <class Link> void stream_run(Link& link, const std::atomic<bool>& stop);
    void udp_run(const std::atomic<bool>& stop);
    bool wait_until(int64_t t, const std::atomic<bool>& stop);
    size_t drain_host(int timeout_ms);
    int64_t device_back_t(size_t hangup) const;

    ReplayOptions o_;
    LogHeader header_;
    std::vector<LogEntry> entries_;
    size_t last_to_host_ = 0;
    std::unique_ptr<Pty> pty_;
    std::unique_ptr<TcpLink> tcp_;
    int fd_ = -1;
    sockaddr_in peer_{};
    bool have_peer_ = false;
    uint64_t host_bytes_ = 0, host_datagrams_ = 0;
    std::atomic<bool> finished_{false}, delivered_{false}, last_sent_{false};
};

} // namespace fovea::sim

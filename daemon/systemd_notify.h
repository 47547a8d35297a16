// The service manager's side channels, spoken directly (sd_notify(3) and
// sd_listen_fds(3) document both as stable protocols): readiness, status and
// watchdog keep-alives over $NOTIFY_SOCKET, and the control socket handed in
// by socket activation ($LISTEN_PID / $LISTEN_FDS, fds from 3). Without a
// service manager every call is a no-op, so the daemon runs the same by hand.
#pragma once

#include <cstdint>
#include <string>

namespace fovea {

class SystemdNotifier {
public:
    SystemdNotifier(); // reads $NOTIFY_SOCKET and $WATCHDOG_USEC / $WATCHDOG_PID
    bool enabled() const { return !socket_.empty(); }
    int64_t watchdog_interval_ns() const { return watchdog_ns_; } // 0 = no watchdog
    void send(const std::string& message) const; // e.g. "READY=1\nSTATUS=running"
    void ready(const std::string& status) const { send("READY=1\nSTATUS=" + status); }
    void stopping() const { send("STOPPING=1"); }
    void reloading(bool begin) const { send(begin ? "RELOADING=1" : "READY=1"); }
    // Called from the main loop on every pass: sends WATCHDOG=1 at half the
    // manager's interval, so a main loop that stops turning is restarted.
    void watchdog_tick(int64_t now_ns);

private:
    std::string socket_;
    int64_t watchdog_ns_ = 0;
    int64_t last_ping_ns_ = 0;
};

// The listening socket systemd passed for path (socket activation), or -1
// when none was passed. Consumes the LISTEN_* variables so children do not
// inherit them. Throws if sockets were passed but none is a listening Unix
// stream socket bound to path (a unit file that disagrees with the daemon).
int take_activated_socket(const std::string& path);

} // namespace fovea

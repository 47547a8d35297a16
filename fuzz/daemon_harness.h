// One real fovead (daemon/daemon.*) inside the fuzz process, started once:
// a synthetic eye tracker, a synthetic actuator "arm", UDP on a free loopback
// port, in a private runtime folder. The fuzz targets talk to it over its
// real sockets (control, command, UDP), the way a hostile local user or a
// host on the lab network would; its main loop runs on its own thread.
#pragma once

#include <signal.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "daemon.h"
#include "fovea_names.h"
#include "fuzz_check.h"
#include "log.h"

namespace fovea::fuzz {

// send/recv that go on after a signal. libFuzzer's SIGALRM (its -timeout
// watchdog, every timeout/2 + 1 s) interrupts a recv blocked on a socket
// with SO_RCVTIMEO, which is never restarted (signal(7)): taken for a short
// answer, it failed the control and command checks every few seconds of a
// long run, on inputs that passed when replayed.
inline ssize_t send_retry(int fd, const void* p, size_t n, int flags) {
    ssize_t k;
    do k = send(fd, p, n, flags | MSG_NOSIGNAL);
    while (k < 0 && errno == EINTR);
    return k;
}
inline ssize_t recv_retry(int fd, void* p, size_t n, int flags) {
    ssize_t k;
    do k = recv(fd, p, n, flags);
    while (k < 0 && errno == EINTR);
    return k;
}

class DaemonHarness {
public:
    static DaemonHarness& get() {
        static DaemonHarness* h = new DaemonHarness; // never destroyed: its thread runs until exit
        return *h;
    }
    const std::string& runtime() const { return runtime_; }
    uint16_t udp_port() const { return udp_port_; }

    // A connected socket of type to RUNTIME/name; -1 on failure.
    int connect_unix(const char* name, int type) const {
        int fd = socket(AF_UNIX, type | SOCK_CLOEXEC, 0);
        sockaddr_un a{};
        a.sun_family = AF_UNIX;
        std::string p = runtime_ + "/" + name;
        std::memcpy(a.sun_path, p.c_str(), p.size() + 1);
        if (fd < 0 || connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
            if (fd >= 0) close(fd);
            return -1;
        }
        timeval tv{5, 0}; // a daemon that stops answering is a finding (libFuzzer's -timeout)
        setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
        return fd;
    }

    // Sends bytes then EOF on the control socket; returns everything it answered.
    std::string control_exchange(const void* p, size_t n) const {
        int fd = connect_unix(FOVEA_CONTROL_SOCKET, SOCK_STREAM);
        FUZZ_CHECK(fd >= 0);
        size_t off = 0;
        while (off < n) {
            ssize_t k = send_retry(fd, static_cast<const char*>(p) + off, n - off, 0);
            if (k <= 0) break;
            off += size_t(k);
        }
        shutdown(fd, SHUT_WR);
        std::string out;
        char buf[8192];
        for (ssize_t k; (k = recv_retry(fd, buf, sizeof buf, 0)) > 0;) out.append(buf, size_t(k));
        close(fd);
        return out;
    }

private:
    DaemonHarness() {
        char t[] = "/tmp/fovea-fuzz-XXXXXX";
        FUZZ_CHECK(mkdtemp(t));
        runtime_ = t;
        const std::string cfg = runtime_ + "/fovead.toml";
        std::ofstream(cfg) << "[udp]\nport = 0\n"
                              "[[device]]\nname = \"eye\"\ndriver = \"synthetic\"\n"
                              "[[device]]\nname = \"arm\"\ndriver = \"synthetic_actuator\"\n";
        log_level() = LogLevel::Error; // a log line per refused request would drown the fuzzer's output
        // The daemon's signalfd needs these blocked in every thread.
        block_daemon_signals();
        daemon_ = std::make_unique<Daemon>(DaemonOptions{cfg, runtime_});
        thread_ = std::thread([this] { daemon_->run(); });
        thread_.detach();
        const std::string req = "{\"cmd\":\"status\"}\n";
        const std::string st = control_exchange(req.data(), req.size());
        auto j = nlohmann::json::parse(st, nullptr, false);
        FUZZ_CHECK(!j.is_discarded() && j.value("ok", false));
        udp_port_ = j["udp"]["port"].get<uint16_t>();
        FUZZ_CHECK(udp_port_ != 0);
    }

    std::string runtime_;
    uint16_t udp_port_ = 0;
    std::unique_ptr<Daemon> daemon_;
    std::thread thread_;
};

} // namespace fovea::fuzz

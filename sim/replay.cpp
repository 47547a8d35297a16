#include "replay.h"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "foundation/clock.h"

namespace fovea::sim {

Replayer::Replayer(const ReplayOptions& o) : o_(o) {
    DeviceLogReader r(o.log);
    header_ = r.header();
    size_t bytes = 0; // replay holds the log in memory: bound it
    while (auto e = r.next()) {
        bytes += e->bytes.size() + sizeof(LogEntry);
        if (entries_.size() >= 10'000'000 || bytes > (size_t(256) << 20))
            throw std::runtime_error(o.log + ": too large to replay (over 10 million entries or 256 MiB)");
        entries_.push_back(std::move(*e));
        if (entries_.back().dir == LogDir::ToHost) last_to_host_ = entries_.size();
    }
    if (header_.transport != "serial" && header_.transport != "udp" && header_.transport != "tcp")
        throw std::runtime_error(fmt::format("{}: transport '{}' cannot be replayed (serial, tcp or udp)", o.log,
                                             header_.transport));
    auto port = [&](const char* k, int dflt) {
        auto it = header_.settings.find(k);
        return it == header_.settings.end() ? dflt : std::atoi(it->second.c_str());
    };
    if (o_.command_port < 0) o_.command_port = header_.transport == "tcp" ? 0 : port("command_port", 4444);
    if (o_.data_port < 0) o_.data_port = port("data_port", 5555);
}

Replayer::~Replayer() {
    if (fd_ >= 0) ::close(fd_);
}

void Replayer::start() {
    if (header_.transport == "serial") {
        pty_ = std::make_unique<Pty>(o_.link);
        pty_->open();
        return;
    }
    if (header_.transport == "tcp") {
        tcp_ = std::make_unique<TcpLink>(o_.host, std::max(0, o_.command_port));
        tcp_->open();
        return;
    }
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(uint16_t(o_.command_port));
    inet_pton(AF_INET, o_.host.c_str(), &a.sin_addr);
    int one = 1;
    setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
        throw std::runtime_error(fmt::format("replay: bind {}:{}: {}", o_.host, o_.command_port, std::strerror(errno)));
}

std::string Replayer::path() const { return pty_ ? pty_->path() : std::string(); }

uint16_t Replayer::command_port() const {
    sockaddr_in a{};
    socklen_t l = sizeof a;
    getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &l);
    return ntohs(a.sin_port);
}

size_t Replayer::drain_host(int timeout_ms) {
    uint8_t buf[4096];
    if (pty_ || tcp_) {
        size_t n = pty_ ? pty_->read_some(buf, sizeof buf, timeout_ms) : tcp_->read_some(buf, sizeof buf, timeout_ms);
        host_bytes_ += n;
        return n;
    }
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return 0;
    sockaddr_in from{};
    socklen_t fl = sizeof from;
    ssize_t n = ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &fl);
    if (n < 0) return 0;
    peer_ = from;
    peer_.sin_port = htons(uint16_t(o_.data_port));
    have_peer_ = true;
    ++host_datagrams_;
    return size_t(n);
}

bool Replayer::wait_until(int64_t t, const std::atomic<bool>& stop) {
    for (;;) {
        if (stop.load()) return false;
        int64_t left = t - mono_ns();
        if (left <= 0) return true;
        drain_host(int(std::min<int64_t>(left / 1000000, 20)));
        if (left < 1'000'000) {
            sleep_until_ns(t);
            return true;
        }
    }
}

void Replayer::run(const std::atomic<bool>& stop) {
    if (!pty_ && !tcp_ && fd_ < 0) start();
    if (pty_) stream_run(*pty_, stop);
    else if (tcp_) stream_run(*tcp_, stop);
    else udp_run(stop);
    finished_ = true;
}

template <class Link> void Replayer::stream_run(Link& link, const std::atomic<bool>& stop) {
    uint64_t expect = 0;
    double k = o_.speed > 0 ? 1.0 / o_.speed : 0;
    int64_t base = mono_ns() - (entries_.empty() ? 0 : int64_t(double(entries_[0].t_ns) * k));
    for (size_t i = 0; i < entries_.size() && !stop.load(); ++i) {
        const LogEntry& e = entries_[i];
        int64_t due = base + int64_t(double(e.t_ns) * k);
        if (e.dir == LogDir::ToDevice) {
            if (i >= last_to_host_) break; // trailing host bytes (stop byte): nothing left to send
            expect += e.bytes.size();
            int64_t deadline = mono_ns() + int64_t(o_.sync_timeout_ms) * 1000000;
            while (host_bytes_ < expect && mono_ns() < deadline && !stop.load()) drain_host(10);
            base = mono_ns() - int64_t(double(e.t_ns) * k); // re-anchor: the host's command marks the log's time
            continue;
        }
        // Host-side events (reopen, rts-on/off) are the host's doing: nothing to replay.
        if (e.dir == LogDir::Event && e.event() != "hangup") continue;
        if (!wait_until(due, stop)) break;
        if (e.dir == LogDir::Event) {
            if (e.event() == "hangup") {
                // What the host had read before the drop is in the log: let it
                // take that much here too, however late its reads run.
                if (o_.clock) o_.clock->wait_taken(stop, 2'000'000'000);
                link.hangup();
                if (o_.clock) o_.clock->hangup();
                // The host sees the drop now, and retries from now: time the
                // device's return from the actual drop, however late it came.
                base = mono_ns() - int64_t(double(e.t_ns) * k);
                int64_t next = base + int64_t(double(device_back_t(i)) * k);
                while (!stop.load() && mono_ns() < next) sleep_for_ns(5'000'000);
                link.open();
                host_bytes_ = expect; // a reconnecting host starts its own count
            }
            continue;
        }
        if (o_.clock) o_.clock->wrote(e.bytes.size(), due);
        if (i + 1 == last_to_host_) last_sent_ = true; // before the write: the host may publish at once
        if (!link.write_all(e.bytes.data(), e.bytes.size())) break;
    }
    // Let the reader take the last bytes before the pty goes away.
    if (o_.clock) o_.clock->wait_taken(stop, 2'000'000'000);
    delivered_ = true;
    int64_t end = mono_ns() + 200'000'000;
    while (!stop.load() && mono_ns() < end) drain_host(10);
}

// When the device is back after the hang-up at entry i, in log time: midway
// between the host's last failed reopen and its successful one (the last
// "reopen" before the next traffic), so that a host retrying on the logged
// schedule gets the same failures with the widest margin either side.
// Without reopen events: shortly before the host's next command.
int64_t Replayer::device_back_t(size_t i) const {
    int64_t prev = entries_[i].t_ns, ok = -1, before_ok = prev;
    size_t j = i + 1;
    for (; j < entries_.size() && entries_[j].dir == LogDir::Event; ++j) {
        if (entries_[j].event() != "reopen") continue;
        before_ok = ok >= 0 ? ok : prev;
        ok = entries_[j].t_ns;
    }
    if (ok >= 0) return (before_ok + ok) / 2;
    int64_t next = j < entries_.size() ? entries_[j].t_ns : prev;
    return prev + std::min<int64_t>(next - prev, 300'000'000);
}

void Replayer::udp_run(const std::atomic<bool>& stop) {
    uint64_t expect = 0;
    double k = o_.speed > 0 ? 1.0 / o_.speed : 0;
    int64_t base = mono_ns() - (entries_.empty() ? 0 : int64_t(double(entries_[0].t_ns) * k));
    for (size_t i = 0; i < entries_.size() && !stop.load(); ++i) {
        const LogEntry& e = entries_[i];
        if (e.dir == LogDir::Event) continue;
        if (e.dir == LogDir::ToDevice) {
            if (i >= last_to_host_) break;
            ++expect;
            int64_t deadline = mono_ns() + int64_t(o_.sync_timeout_ms) * 1000000;
            while (host_datagrams_ < expect && mono_ns() < deadline && !stop.load()) drain_host(10);
            if (host_datagrams_ > expect) host_datagrams_ = expect; // extra retries from the host
            base = mono_ns() - int64_t(double(e.t_ns) * k);
            continue;
        }
        if (!wait_until(base + int64_t(double(e.t_ns) * k), stop)) break;
        if (have_peer_)
            ::sendto(fd_, e.bytes.data(), e.bytes.size(), 0, reinterpret_cast<sockaddr*>(&peer_), sizeof peer_);
    }
}

} // namespace fovea::sim

#include "smi_emulator.h"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "foundation/clock.h"

namespace fovea::sim {

SmiEmulator::SmiEmulator(const SmiEmuOptions& o)
    : o_(o), obs_(o.observer), rng_(o.seed), truth_(o.truth_path) {
    smi::parse_format("%ET %TU %SX %SY", fmt_, nullptr);
}

SmiEmulator::~SmiEmulator() {
    if (fd_ >= 0) ::close(fd_);
}

void SmiEmulator::start() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(o_.command_port);
    inet_pton(AF_INET, o_.host.c_str(), &a.sin_addr);
    int one = 1;
    setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
        throw std::runtime_error(fmt::format("smi emulator: bind {}:{}: {}", o_.host, o_.command_port, std::strerror(errno)));
}

uint16_t SmiEmulator::command_port() const {
    sockaddr_in a{};
    socklen_t l = sizeof a;
    getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &l);
    return ntohs(a.sin_port);
}

void SmiEmulator::send_line(const std::string& l) {
    if (!have_peer_) return;
    std::string d = l + "\n";
    ::sendto(fd_, d.data(), d.size(), 0, reinterpret_cast<sockaddr*>(&peer_), sizeof peer_);
}

void SmiEmulator::on_command(std::string_view line, const sockaddr_in& from, int64_t now) {
    smi::Message m;
    if (!smi::split_message(line, m)) return;
    peer_ = from;
    peer_.sin_port = htons(o_.data_port); // iView X sends to the configured data port
    have_peer_ = true;
    const Screen& sc = o_.observer.screen;
    if (m.cmd == "ET_PNG") send_line("ET_PNG");
    else if (m.cmd == "ET_FRM" && m.nargs >= 1) {
        smi::Format f;
        if (smi::parse_format(m.arg[0], f, nullptr)) fmt_ = f;
    } else if (m.cmd == "ET_STR") {
        streaming_ = true;
        out_rate_ = m.nargs >= 1 ? std::clamp(std::atof(std::string(m.arg[0]).c_str()), 1.0, o_.rate_hz) : o_.rate_hz;
    } else if (m.cmd == "ET_EST") streaming_ = false;
    else if (m.cmd == "ET_CAL") {
        cal_points_ = m.nargs >= 1 ? std::clamp(std::atoi(std::string(m.arg[0]).c_str()), 1, 13) : 9;
        cal_validation_ = false;
        send_line(std::string("ET_CAL ") + std::string(m.rest));
        send_line(fmt::format("ET_CSZ {} {}", int(sc.width_px), int(sc.height_px)));
        for (int i = 1; i <= cal_points_; ++i) {
            int c = (i - 1) % 3, r = (i - 1) / 3 % 3;
            send_line(fmt::format("ET_PNT {} {} {}", i, int(sc.width_px * (0.1 + 0.4 * c)), int(sc.height_px * (0.1 + 0.4 * r))));
        }
        cal_index_ = 0;
        cal_next_ = now;
    } else if (m.cmd == "ET_ACC") cal_next_ = now; // manual acceptance: advance now
    else if (m.cmd == "ET_BRK") {
        if (cal_points_) send_line("ET_BRK");
        cal_points_ = 0;
    } else if (m.cmd == "ET_VLS") {
        send_line("ET_VLS left 0.31 0.28 0.42 0.35\xc2\xb0 0.29\xc2\xb0");
        send_line("ET_VLS right 0.33 0.30 0.45 0.37\xc2\xb0 0.31\xc2\xb0");
    } else if (m.cmd == "ET_VLX") {
        send_line("ET_VLX 0.31 0.28 0.35\xc2\xb0 0.29\xc2\xb0 0.33 0.30 0.37\xc2\xb0 0.31\xc2\xb0");
    } else if (m.cmd == "ET_CSZ" || m.cmd == "ET_DEF" || m.cmd == "ET_CLR") {
        if (m.cmd == "ET_CSZ") send_line(std::string(line));
    }
}

void SmiEmulator::cal_step(int64_t now) {
    if (!cal_points_ || now < cal_next_) return;
    if (cal_index_ < cal_points_) {
        send_line(fmt::format("ET_CHG {}", ++cal_index_));
        cal_next_ = now + int64_t(o_.cal_step_ms) * 1000000;
    } else {
        send_line("ET_FIN");
        cal_points_ = 0;
    }
}

void SmiEmulator::run(const std::atomic<bool>& stop) {
    if (fd_ < 0) start();
    int64_t t0 = mono_ns(), next = t0;
    const Faults& f = o_.faults;
    bool disconnected = false;
    int64_t last_garbage = t0;
    char buf[4096];
    while (!stop.load()) {
        int64_t now = mono_ns();
        double ts = double(now - t0) * 1e-9;
        if (o_.duration_s > 0 && ts >= o_.duration_s) break;
        if (!disconnected && f.disconnect_at_s >= 0 && ts >= f.disconnect_at_s) {
            // The tracker PC went away: nothing answered or sent, state lost.
            disconnected = true;
            int64_t back = now + int64_t(f.reconnect_ms) * 1000000;
            while (!stop.load() && mono_ns() < back) {
                pollfd p{fd_, POLLIN, 0};
                if (::poll(&p, 1, 10) > 0) ::recv(fd_, buf, sizeof buf, 0);
            }
            streaming_ = false;
            cal_points_ = 0;
            continue;
        }
        bool stalled = f.stall_at_s >= 0 && ts >= f.stall_at_s && ts < f.stall_at_s + f.stall_ms / 1000.0;
        double rate = streaming_ ? out_rate_ : 100.0;
        int wait = int(std::clamp<int64_t>((next - now) / 1000000, 0, 10));
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, wait) > 0) {
            sockaddr_in from{};
            socklen_t fl = sizeof from;
            ssize_t n = ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &fl);
            if (n > 0 && !stalled) {
                std::string_view d(buf, size_t(n));
                size_t i = 0;
                while (i < d.size()) {
                    size_t j = d.find_first_of("\r\n", i);
                    if (j == std::string_view::npos) j = d.size();
                    if (j > i) on_command(d.substr(i, j - i), from, mono_ns());
                    i = j + 1;
                }
            }
        }
        now = mono_ns();
        if (!stalled) cal_step(now);
        if (now < next) continue;
        int64_t tick = next; // the device samples on its own clock, not when the host reads
        next += int64_t(1e9 / rate);
        if (now - next > 100'000'000) next = now;
        if (!streaming_ || stalled) continue;
        if (f.garbage_every_s > 0 && now - last_garbage > int64_t(f.garbage_every_s * 1e9)) {
            last_garbage = now;
            send_line("ET_SPL garbage \x01\x02 this is not a sample");
        }
        int64_t tm = std::max<int64_t>(0, now - t0 - int64_t(o_.latency_ms * 1e6));
        const Truth& tr = obs_.at(tm);
        smi::Sample s;
        s.eye = 'b';
        s.t_us = 100'000'000'000LL + (tick - t0) / 1000; // device clock, µs
        for (int e = 0; e < 2; ++e) {
            double* v = e == 0 ? s.left : s.right;
            const EyeTruth& et = tr.eye[e];
            if (!et.open) continue; // iView X reports zeros for a lost eye
            v[int(smi::Tok::SX)] = std::round(et.x_px + o_.noise_px * gauss_(rng_));
            v[int(smi::Tok::SY)] = std::round(et.y_px + o_.noise_px * gauss_(rng_));
            v[int(smi::Tok::PD)] = et.pupil_mm;
            v[int(smi::Tok::DX)] = v[int(smi::Tok::DY)] = et.pupil_mm * 3.2; // eye-image px
            v[int(smi::Tok::PX)] = 320 + 8 * et.x_deg, v[int(smi::Tok::PY)] = 240 + 8 * et.y_deg;
            v[int(smi::Tok::CX)] = 320 + 2 * et.x_deg, v[int(smi::Tok::CY)] = 240 + 2 * et.y_deg;
            v[int(smi::Tok::EX)] = (e == 0 ? -31.5 : 31.5), v[int(smi::Tok::EY)] = 0;
            v[int(smi::Tok::EZ)] = o_.observer.screen.distance_m * 1000;
        }
        ++seq_;
        if (f.drop_every > 0 && seq_ % uint64_t(f.drop_every) == 0) continue; // datagram lost
        char line[1024];
        size_t n = smi::encode_sample(s, fmt_, line);
        if (n && have_peer_) {
            ::sendto(fd_, line, n, 0, reinterpret_cast<sockaddr*>(&peer_), sizeof peer_);
            ++sent_;
            truth_.gaze(mono_ns(), seq_ - 1, tr);
        }
    }
}

} // namespace fovea::sim

#include "seat_modbus_emulator.h"

#include <arpa/inet.h>
#include <modbus/modbus.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "faults.h"
#include "foundation/clock.h"

namespace fovea::sim {

SeatModbusEmulator::SeatModbusEmulator(const SeatModbusEmuOptions& o) : o_(o), dev_(o.seat), pty_(o.link) {
    // Room for the default map and for maps that put the registers higher.
    map_ = modbus_mapping_new(64, 0, 256, 256);
    if (!map_) throw std::runtime_error(std::string("modbus mapping: ") + modbus_strerror(errno));
}

SeatModbusEmulator::~SeatModbusEmulator() {
    if (listen_fd_ >= 0) ::close(listen_fd_);
    if (ctx_) modbus_free(ctx_);
    if (map_) modbus_mapping_free(map_);
}

void SeatModbusEmulator::start() {
    if (o_.tcp) {
        ctx_ = modbus_new_tcp(o_.host.c_str(), o_.port);
        if (!ctx_) throw std::runtime_error(std::string("modbus tcp: ") + modbus_strerror(errno));
        listen_fd_ = modbus_tcp_listen(ctx_, 8);
        if (listen_fd_ < 0)
            throw std::runtime_error("modbus tcp listen on " + o_.host + ":" + std::to_string(o_.port) + ": " + modbus_strerror(errno));
        sockaddr_in a{};
        socklen_t l = sizeof a;
        getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &l);
        port_ = ntohs(a.sin_port);
    } else {
        pty_.open();
        // libmodbus serves on the pty master: the same RTU framing, CRC and
        // timing code as on a real line (the host opens the slave).
        ctx_ = modbus_new_rtu("/dev/null", 115200, 'N', 8, 1);
        if (!ctx_) throw std::runtime_error(std::string("modbus rtu: ") + modbus_strerror(errno));
        modbus_set_socket(ctx_, pty_.master());
    }
    modbus_set_slave(ctx_, o_.slave);
    // A request's bytes arrive together; a stray half frame must not hang us.
    modbus_set_indication_timeout(ctx_, 0, 200'000);
    modbus_set_byte_timeout(ctx_, 0, 20'000);
    publish_inputs();
}

std::string SeatModbusEmulator::path() const { return o_.tcp ? std::string() : pty_.path(); }

void SeatModbusEmulator::publish_inputs() {
    const SeatModelState& s = dev_.model().state();
    const seat_modbus::RegisterMap& m = o_.map;
    uint16_t* in = m.actual_in_input ? map_->tab_input_registers : map_->tab_registers;
    for (int i = 0; i < 2; ++i)
        if (m.actual[i] >= 0) seat_modbus::encode_value(m, s.pos[i], in + m.actual[i]);
    if (m.status >= 0) in[m.status] = seat_modbus::status_word(m, s.flags());
    if (m.alarm >= 0) in[m.alarm] = uint16_t(s.fault_code);
}

void SeatModbusEmulator::take_outputs(int64_t now) {
    const seat_modbus::RegisterMap& m = o_.map;
    const uint16_t* h = map_->tab_registers;
    const int n = seat_modbus::registers_per_value(m.type);
    bool changed = false;
    for (int i = 0; i < 2; ++i)
        for (int k = 0; k < n; ++k) {
            const uint16_t v = h[m.target[i] + k];
            changed = changed || v != last_targets_[i * 2 + k];
            last_targets_[i * 2 + k] = v;
        }
    if (m.enable_coil >= 0) dev_.model().set_enabled(map_->tab_bits[m.enable_coil] != 0);
    if (m.comm_timeout >= 0) dev_.set_device_watchdog_ms(h[m.comm_timeout]);
    // A target write (even of the same value) is what the watchdog waits for;
    // taking it on every request keeps a held seat held.
    (void)changed;
    dev_.model().set_target(seat_modbus::decode_value(m, h + m.target[0]), seat_modbus::decode_value(m, h + m.target[1]));
    dev_.host_frame(now);
}

void SeatModbusEmulator::serve(int fd, int64_t now) {
    uint8_t q[MODBUS_TCP_MAX_ADU_LENGTH];
    const int rc = modbus_receive(ctx_, q);
    if (rc == -1) {
        if (o_.tcp) throw std::system_error(errno, std::generic_category()); // the client went: caller closes
        ++bad_; // RTU: CRC error or a torn frame; libmodbus flushed the line
        return;
    }
    if (rc == 0) return; // another slave's request
    if (dev_.comm_lost(now)) return;
    if (dev_.drop_this()) return;
    const SeatFaults& f = o_.seat.faults;
    if (f.reply_delay_ms > 0) sleep_for_ns(int64_t(f.reply_delay_ms) * 1'000'000);
    std::vector<uint8_t> g;
    if (!garbage_sent_ && f.garbage_start > 0) random_bytes(dev_.rng(), g, size_t(f.garbage_start));
    garbage_sent_ = true;
    if (dev_.garbage_now(now)) random_bytes(dev_.rng(), g, 12);
    if (!g.empty()) { // garbage in place of this reply
        (void)!::write(fd, g.data(), g.size());
        return;
    }
    publish_inputs();
    const int fc = q[modbus_get_header_length(ctx_)];
    modbus_reply(ctx_, q, rc, map_);
    if (fc == 0x05 || fc == 0x06 || fc == 0x0F || fc == 0x10) take_outputs(now);
}

void SeatModbusEmulator::run(const std::atomic<bool>& stop) {
    const int64_t t0 = mono_ns(), period = int64_t(1e9 / o_.seat.rate_hz);
    dev_.begin(t0);
    int64_t next = t0;
    std::vector<int> clients;
    while (!stop.load()) {
        fd_set rd;
        FD_ZERO(&rd);
        int maxfd = -1;
        auto add = [&](int fd) {
            FD_SET(fd, &rd);
            maxfd = std::max(maxfd, fd);
        };
        if (o_.tcp) {
            add(listen_fd_);
            for (int c : clients) add(c);
        } else if (pty_.is_open()) {
            add(pty_.master());
        }
        const int64_t wait_us = std::clamp<int64_t>((next - mono_ns()) / 1000, 0, 20'000);
        timeval tv{0, long(wait_us)};
        const int r = ::select(maxfd + 1, &rd, nullptr, nullptr, &tv);
        const int64_t now = mono_ns();
        if (r > 0) {
            if (o_.tcp && FD_ISSET(listen_fd_, &rd)) {
                const int c = ::accept(listen_fd_, nullptr, nullptr);
                if (c >= 0) clients.push_back(c);
            }
            for (size_t i = 0; i < clients.size();) {
                const int c = clients[i];
                bool keep = true;
                if (FD_ISSET(c, &rd)) {
                    modbus_set_socket(ctx_, c);
                    try {
                        serve(c, now);
                    } catch (const std::system_error&) {
                        keep = false;
                    }
                }
                if (keep) ++i;
                else ::close(c), clients.erase(clients.begin() + long(i));
            }
            if (!o_.tcp && pty_.is_open() && FD_ISSET(pty_.master(), &rd)) serve(pty_.master(), now);
        }
        if (now >= next) {
            if (!dev_.tick(now)) break;
            publish_inputs();
            next += period;
            if (now - next > 100'000'000) next = now + period;
        }
    }
    for (int c : clients) ::close(c);
}

} // namespace fovea::sim

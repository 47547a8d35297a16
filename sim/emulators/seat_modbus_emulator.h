// A Modbus seat: a libmodbus server (RTU on a pty master, TCP on loopback,
// several clients at once) serving the default register map of
// adaptors/seat/modbus/codec.h over the pneumatic model. Writes to the
// target registers move the model; the comm-timeout register arms the
// device's own watchdog (no request that long -> neutral); coil 0 enables.
// The fault flags delay, drop or garble replies (SeatFaults).
#pragma once

#include <atomic>
#include <string>

#include "modbus/codec.h"
#include "pty.h"
#include "seat_emulator.h"

typedef struct _modbus modbus_t;
typedef struct _modbus_mapping_t modbus_mapping_t;

namespace fovea::sim {

struct SeatModbusEmuOptions {
    SeatEmuOptions seat;
    bool tcp = false;
    std::string link;              // RTU: symlink to the pty slave
    std::string host = "127.0.0.1";
    int port = 0;                  // TCP: 0 = a free port (port() after start)
    int slave = 1;
    seat_modbus::RegisterMap map;  // the default map
};

class SeatModbusEmulator {
public:
    explicit SeatModbusEmulator(const SeatModbusEmuOptions& o);
    ~SeatModbusEmulator();
    SeatModbusEmulator(const SeatModbusEmulator&) = delete;
    SeatModbusEmulator& operator=(const SeatModbusEmulator&) = delete;
    void start();                       // opens the pty or listens; throws std::runtime_error
    std::string path() const;           // RTU: what the host opens
    int port() const { return port_; }  // TCP
    void run(const std::atomic<bool>& stop);
    uint64_t requests() const { return dev_.requests(); }
    uint64_t bad_requests() const { return bad_; }

private:
    void serve(int fd, int64_t now);    // one request on fd (ctx_ socket set)
    void publish_inputs();              // model -> input registers
    void take_outputs(int64_t now);     // holding registers and coils -> model
    SeatModbusEmuOptions o_;
    SeatDevice dev_;
    Pty pty_;
    modbus_t* ctx_ = nullptr;
    modbus_mapping_t* map_ = nullptr;
    int listen_fd_ = -1, port_ = 0;
    uint64_t bad_ = 0;
    bool garbage_sent_ = false;
    uint16_t last_targets_[4] = {};
};

} // namespace fovea::sim

// `fovea-sim seat --transport serial|modbus-rtu|modbus-tcp|canopen` (the
// seat emulators) and `fovea-sim drive` (one seat driver against any seat,
// e.g. a third-party Modbus drive, with a timed command script: the interop
// tests' handle on the driver). Kept apart from main.cpp's tracker commands.
#pragma once

#include <atomic>
#include <memory>

#include <CLI/CLI.hpp>

namespace fovea::sim {

class SeatCli {
public:
    explicit SeatCli(CLI::App& app);
    ~SeatCli();
    bool parsed() const;
    int run(const std::atomic<bool>& stop);
    struct Impl; // the options, filled by CLI11

private:
    std::unique_ptr<Impl> p_;
};

} // namespace fovea::sim

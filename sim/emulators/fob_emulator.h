// Flock of Birds emulator: a flock of 1..14 birds (plus an optional ERT at
// address 1) behind one RS-232 port. Parses the host command stream
// (CommandParser), keeps the per-bird state (format, hemisphere, group
// mode, stream/point), answers EXAMINE VALUE and streams records from the
// head-motion model. Accepts the VRPN, VR Juggler and OpenTracker init
// sequences (devices.md §1.9).
#pragma once

#include "fob/codec.h"
#include "head.h"
#include "serial_emulator.h"

namespace fovea::sim {

struct FobEmuOptions {
    SerialEmuOptions serial; // defaults changed in the constructor: 38400 baud, 100 Hz
    int birds = 1;
    bool ert = false;
    HeadParams head;
    int sync_data_len = 1; // SYNC 'A' data length is [U]: 1 (VRJ) or 2 (GOBBI)
};

class FobEmulator final : public SerialEmulator {
public:
    explicit FobEmulator(const FobEmuOptions& o);
    // Examine reply bytes (exposed for tests).
    std::vector<uint8_t> examine(int addr, uint8_t param) const;

private:
    struct Bird {
        fob::Format format = fob::Format::PosAngles; // power-up default
        uint8_t hemi[2] = {0, 0};
        bool button = false;
    };
    void on_host(std::span<const uint8_t> bytes, int64_t t) override;
    void tick(int64_t t) override;
    void on_reconnect() override;
    void command(const fob::Command& c, int64_t t);
    void send_birds(int64_t t, int only_addr);
    std::vector<uint8_t> record(int addr, int64_t t, HeadTruth& truth); // encoded; the truth it encodes
    int master() const { return fo_.ert ? 2 : 1; }
    bool is_bird(int a) const { return a >= master() && a < master() + fo_.birds; }

    FobEmuOptions fo_;
    fob::CommandParser parser_;
    Bird bird_[fob::kMaxBirds + 2];
    bool group_ = false, stream_ = false, sleeping_ = false;
    int units_configured_ = 0;
    double scale_in_ = 36;
    uint8_t error_ = 0;
    uint64_t seq_ = 0;
};

} // namespace fovea::sim

#include "fob_emulator.h"

#include <algorithm>
#include <cstring>

#include "foundation/clock.h"

namespace fovea::sim {

namespace {
SerialEmuOptions fob_defaults(SerialEmuOptions s) {
    return s;
}
constexpr int kCrystalMhz = 25; // examine #2; with #6 it gives the measurement rate
} // namespace

FobEmulator::FobEmulator(const FobEmuOptions& o)
    : SerialEmulator(fob_defaults(o.serial)), fo_(o), parser_(o.sync_data_len) {
    fo_.birds = std::clamp(fo_.birds, 1, fob::kMaxBirds - (fo_.ert ? 1 : 0));
    scale_in_ = fo_.ert ? 144 : 36;
    error_ = uint8_t(o_.faults.error_code);
}

void FobEmulator::on_reconnect() {
    group_ = stream_ = sleeping_ = false;
    units_configured_ = 0;
    for (auto& b : bird_) b = Bird{};
    parser_ = fob::CommandParser(fo_.sync_data_len);
    error_ = uint8_t(o_.faults.error_code);
}

std::vector<uint8_t> FobEmulator::examine(int addr, uint8_t p) const {
    std::vector<uint8_t> r;
    const Bird& b = bird_[std::clamp(addr, 0, fob::kMaxBirds + 1)];
    auto word = [&](int v) { r.push_back(uint8_t(v & 0xFF)), r.push_back(uint8_t((v >> 8) & 0xFF)); };
    switch (p) {
    case fob::param::BirdStatus: {
        int fmt_index = 0;
        const uint8_t order[] = {'V', 'W', 'X', 'Y', 'Z', 0, '\\', ']'};
        for (int i = 0; i < 8; ++i)
            if (order[i] == uint8_t(b.format)) fmt_index = i + 1;
        int s = (addr == master() ? 0x8000 : 0) | 0x4000 | (error_ ? 0x2000 : 0) | (sleeping_ ? 0x20 : 0x1000) |
                (fmt_index << 1) | (stream_ ? 1 : 0);
        word(s);
        break;
    }
    case fob::param::SoftwareRev: r = {3, 67}; break;
    case fob::param::CrystalSpeed: word(kCrystalMhz); break;
    case fob::param::PositionScaling: word(scale_in_ == 72 ? 1 : 0); break;
    case fob::param::MeasurementRateCount: word(fob::measurement_rate_count(o_.rate_hz, kCrystalMhz)); break;
    case fob::param::ErrorCode: r = {error_}; break;
    case fob::param::ModelId: {
        const char* m = "6DFOB     ";
        r.assign(m, m + 10);
        break;
    }
    case fob::param::ExpandedError: r = {error_, 0}; break;
    case fob::param::AddressingMode: r = {0}; break;
    case fob::param::FbbAddress: r = {uint8_t(fo_.birds + fo_.ert > 1 ? addr : 0)}; break;
    case fob::param::HemisphereP: r = {b.hemi[0], b.hemi[1]}; break;
    case fob::param::GroupMode: r = {uint8_t(group_)}; break;
    case fob::param::FlockStatus:
        r.assign(14, 0);
        if (fo_.ert) r[0] = 0x80 | 0x40 | 0x10 | 0x01;
        for (int a = master(); a < master() + fo_.birds; ++a)
            r[size_t(a - 1)] = uint8_t(0x80 | (sleeping_ ? 0 : 0x40) | 0x20 | (!fo_.ert && a == master() ? 0x01 : 0));
        break;
    case fob::param::AutoConfig: r = {uint8_t(units_configured_), 0, 0, 0, 0}; break;
    default: {
        int len = fob::examine_reply_len(p);
        if (len > 0) r.assign(size_t(len), 0);
    }
    }
    return r;
}

void FobEmulator::on_host(std::span<const uint8_t> bytes, int64_t t) {
    std::vector<fob::Command> cmds;
    parser_.feed(bytes, [&](const fob::Command& c) { cmds.push_back(c); });
    for (auto& c : cmds) command(c, t);
}

void FobEmulator::command(const fob::Command& c, int64_t t) {
    int target = c.addr >= 0 ? c.addr : master();
    Bird& b = bird_[std::clamp(target, 0, fob::kMaxBirds + 1)];
    switch (c.op) {
    case fob::cmd::Point:
        stream_ = false;
        if (!sleeping_) send_birds(t, group_ ? -1 : target);
        break;
    case fob::cmd::Stream: stream_ = !sleeping_; break;
    case fob::cmd::StreamStop: stream_ = false; break; // VRJ only [S]
    case fob::cmd::Run: sleeping_ = false; break;
    case fob::cmd::Sleep: sleeping_ = true, stream_ = false; break;
    case 'V': case 'W': case 'X': case 'Y': case 'Z': case '\\': case ']':
        b.format = fob::Format(c.op);
        break;
    case fob::cmd::Hemisphere: b.hemi[0] = c.data[0], b.hemi[1] = c.data[1]; break;
    case fob::cmd::ButtonMode: b.button = c.data[0] != 0; break;
    case fob::cmd::ButtonRead: send_reply({0x00}); break;
    case fob::cmd::Examine: {
        if (fob::examine_reply_len(c.data[0]) < 0) {
            error_ = 6;
            break;
        }
        send_reply(examine(target, c.data[0]));
        if (c.data[0] == fob::param::ErrorCode && !o_.faults.error_code) error_ = 0; // reading clears it
        break;
    }
    case fob::cmd::Change: {
        uint8_t p = c.data[0];
        if (fob::change_data_len(p) < 0) {
            error_ = 6;
            break;
        }
        if (p == fob::param::GroupMode) group_ = c.data[1] != 0;
        if (p == fob::param::AutoConfig) units_configured_ = c.data[1];
        if (p == fob::param::PositionScaling) // accept LSB-first 1, and MSB 1 (OT/VRJ), devices.md §1.5
            scale_in_ = fo_.ert ? 144 : ((c.data[1] == 1 || c.data[2] == 1) ? 72 : 36);
        if (p == fob::param::HemisphereP) b.hemi[0] = c.data[1], b.hemi[1] = c.data[2];
        break;
    }
    case fob::cmd::FbbReset: case fob::cmd::AngleAlign1: case fob::cmd::AngleAlign2: case fob::cmd::RefFrame1:
    case fob::cmd::RefFrame2: case fob::cmd::Sync: case fob::cmd::NextTransmitter: case fob::cmd::RateAll:
    case fob::cmd::Rate2: case fob::cmd::Rate8: case fob::cmd::Rate32: case fob::cmd::Xon: case fob::cmd::Xoff:
        break; // accepted, no effect on the emulated data
    default: error_ = 6; // invalid RS232 command
    }
}

std::vector<uint8_t> FobEmulator::record(int addr, int64_t t, HeadTruth& h) {
    const Bird& b = bird_[addr];
    h = head_at(fo_.head, std::max<int64_t>(0, t - int64_t(o_.latency_ms * 1e6)), addr - master() + 1);
    fob::Record r;
    r.n = uint8_t(fob::words_of(b.format));
    r.addr = uint8_t(addr);
    int k = 0;
    if (fob::has_position(b.format)) {
        double p[3];
        for (int i = 0; i < 3; ++i) p[i] = h.pos_in[i] + o_.noise * gauss_(rng_);
        fob::apply_hemisphere({b.hemi[0], b.hemi[1]}, p); // as the unit does: -p outside the set half
        for (int i = 0; i < 3; ++i) r.w[k++] = fob::from_inches(p[i], scale_in_);
    }
    switch (b.format) {
    case fob::Format::Angles: case fob::Format::PosAngles:
        r.w[k++] = fob::from_degrees(h.azimuth_deg);
        r.w[k++] = fob::from_degrees(h.elevation_deg);
        r.w[k++] = fob::from_degrees(h.roll_deg);
        break;
    case fob::Format::Quaternion: case fob::Format::PosQuat:
        for (int i = 0; i < 4; ++i) r.w[k++] = fob::from_unit(h.q[i]);
        break;
    case fob::Format::Matrix: case fob::Format::PosMatrix:
        for (int c = 0; c < 3; ++c)
            for (int rr = 0; rr < 3; ++rr) r.w[k++] = fob::from_unit(h.m[rr][c]);
        break;
    default: break;
    }
    fob::Layout l{b.format, group_, b.button};
    std::vector<uint8_t> out(l.bytes());
    fob::encode_record(r, l, out);
    return out;
}

void FobEmulator::send_birds(int64_t t, int only) {
    for (int a = master(); a < master() + fo_.birds; ++a) {
        if (only >= 0 && a != only) continue;
        HeadTruth h;
        if (!send_record(record(a, t, h))) return;
        truth_.head(mono_ns(), seq_++, a, h.pos_in, h.q, last_first_byte_ns()); // the true position, whatever the hemisphere
    }
}

void FobEmulator::tick(int64_t t) {
    if (stream_ && !sleeping_) send_birds(t, group_ ? -1 : master());
}

} // namespace fovea::sim

#include "codec.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace fovea::fob {

int words_of(Format f) {
    switch (f) {
    case Format::Position: return 3;
    case Format::Angles: return 3;
    case Format::Matrix: return 9;
    case Format::PosAngles: return 6;
    case Format::PosMatrix: return 12;
    case Format::Quaternion: return 4;
    case Format::PosQuat: return 7;
    }
    return 0;
}

namespace {
struct Named {
    const char* name;
    Format f;
};
constexpr Named kNames[] = {
    {"position", Format::Position},         {"angles", Format::Angles},
    {"matrix", Format::Matrix},             {"position/angles", Format::PosAngles},
    {"position/matrix", Format::PosMatrix}, {"quaternion", Format::Quaternion},
    {"position/quaternion", Format::PosQuat},
};
} // namespace

bool format_from_name(std::string_view name, Format* f) {
    for (auto& n : kNames)
        if (name == n.name) {
            *f = n.f;
            return true;
        }
    return false;
}

const char* format_name(Format f) {
    for (auto& n : kNames)
        if (n.f == f) return n.name;
    return "unknown";
}

bool has_position(Format f) {
    return f == Format::Position || f == Format::PosAngles || f == Format::PosMatrix ||
           f == Format::PosQuat;
}

int orientation_offset(Format f) { return has_position(f) ? 3 : 0; }

void encode_word(int16_t v, bool first, uint8_t out[2]) {
    uint16_t w = uint16_t(v) >> 2;
    out[0] = uint8_t((w & 0x7F) | (first ? 0x80 : 0));
    out[1] = uint8_t((w >> 7) & 0x7F);
}

int16_t decode_word(uint8_t ls, uint8_t ms) {
    return int16_t(uint16_t(((ms & 0x7F) << 9) | ((ls & 0x7F) << 2)));
}

size_t encode_record(const Record& r, const Layout& l, std::span<uint8_t> out) {
    size_t len = l.bytes();
    int n = words_of(l.format);
    if (out.size() < len || n == 0) return 0;
    for (int k = 0; k < n; ++k) encode_word(r.w[k], k == 0, &out[2 * size_t(k)]);
    size_t p = size_t(2 * n);
    if (l.button) out[p++] = r.button & 0x7F;
    if (l.group) out[p++] = r.addr & 0x7F;
    return len;
}

int16_t from_inches(double in, double fs) {
    return int16_t(std::clamp(std::lround(in * 32768.0 / fs), -32768L, 32767L));
}
int16_t from_degrees(double deg) {
    return int16_t(std::clamp(std::lround(deg * 32768.0 / 180.0), -32768L, 32767L));
}
int16_t from_unit(double u) { return int16_t(std::clamp(std::lround(u * 32768.0), -32768L, 32767L)); }

Decoder::Decoder(const Layout& l, int max_addr) : l_(l), max_addr_(max_addr), len_(l.bytes()) {
    out_.n = uint8_t(words_of(l.format));
}

bool Decoder::push(uint8_t b, int64_t t) {
    if (b & 0x80) {
        if (have_) { // phasing bit mid-record: restart here (VRJ, GOBBI)
            ++st_.phase_errors;
            st_.garbage_bytes += have_;
        }
        have_ = 0;
        buf_[have_++] = b;
        t_first_ = t;
    } else if (have_ == 0) {
        ++st_.garbage_bytes;
        return false;
    } else {
        buf_[have_++] = b;
    }
    if (have_ < len_) return false;
    have_ = 0;
    int n = out_.n;
    for (int k = 0; k < n; ++k) out_.w[k] = decode_word(buf_[2 * k], buf_[2 * k + 1]);
    size_t p = size_t(2 * n);
    out_.button = l_.button ? buf_[p++] : 0;
    out_.addr = l_.group ? buf_[p++] : 0;
    out_.t_ns = t_first_;
    if (l_.group && (out_.addr < 1 || out_.addr > max_addr_)) {
        ++st_.bad_addr;
        st_.garbage_bytes += len_;
        return false;
    }
    ++st_.records;
    return true;
}

double measurement_rate_hz(uint16_t count, int crystal_mhz) {
    if (crystal_mhz <= 0) return 0;
    return 1000.0 / (4.0 * (double(count) * (8.0 / crystal_mhz) / 1000.0) + 0.3);
}

uint16_t measurement_rate_count(double rate_hz, int crystal_mhz) {
    if (rate_hz <= 0 || crystal_mhz <= 0) return 0;
    double c = (1000.0 / rate_hz - 0.3) / 4.0 * 1000.0 * crystal_mhz / 8.0;
    return uint16_t(std::clamp(std::lround(c), 0L, 65535L));
}

void apply_hemisphere(const Hemisphere& h, double pos[3]) {
    int axis = h.axis == 0x06 ? 1 : h.axis == 0x0C ? 2 : 0; // an unknown axis byte counts as X
    double along = h.sign ? -pos[axis] : pos[axis];
    if (along < 0)
        for (int i = 0; i < 3; ++i) pos[i] = -pos[i];
}

int examine_reply_len(uint8_t p) {
    switch (p) {
    case 0: case 1: case 2: case 3: case 4: case 6: case 7: case 16: case 22:
    case 25: case 26: case 27: case 32:
        return 2;
    case 8: case 9: case 10: case 11: case 14: case 17: case 18: case 19: case 20: case 21: case 35:
        return 1;
    case 5: case 12: case 13: case 36: return 14;
    case 15: return 10;
    case 23: case 24: return 6;
    case 50: return 5;
    default: return -1;
    }
}

int change_data_len(uint8_t p) {
    switch (p) {
    case 3: case 4: case 6: case 7: case 22: case 32: return 2;
    case 8: case 9: case 11: case 14: case 17: case 18: case 19: case 20: case 21: case 35: case 50:
        return 1;
    case 5: case 12: case 13: return 14;
    case 23: case 24: return 6;
    default: return -1;
    }
}

const char* error_text(uint8_t c) {
    static const char* const kText[] = {
        "no error", "system RAM failure", "non-volatile storage write failure",
        "PCB EEPROM configuration corrupt", "transmitter EEPROM corrupt",
        "receiver EEPROM corrupt", "invalid RS232 command", "not an FBB master",
        "no 6DFOBs active", "6DFOB not initialized", "FBB receive error (intra-bird bus)",
        "RS232 overrun/framing error", "FBB receive error (host bus)",
        "no FBB command response", "invalid FBB host command", "FBB run-time error",
        "invalid CPU speed", "slave no data", "illegal baud rate", "slave acknowledge",
        "CPU overflow", "array bounds", "unused opcode", "escape opcode", "reserved int 9",
        "reserved int 10", "reserved int 11", "numeric CPU error", "CRT synchronization",
        "transmitter not active", "ERC extended range transmitter not attached",
        "CPU time overflow", "receiver saturated", "slave configuration", "ERC watchdog",
        "ERC overtemperature"};
    return c < std::size(kText) ? kText[c] : "unknown error code";
}

int CommandParser::needed_for(uint8_t op) const {
    switch (op) {
    case cmd::Hemisphere: return 2;
    case cmd::ButtonMode: case cmd::Examine: case cmd::Change: case cmd::NextTransmitter: return 1;
    case cmd::AngleAlign2: case cmd::RefFrame2: return 6;
    case cmd::AngleAlign1: case cmd::RefFrame1: return 12;
    case cmd::Sync: return sync_len_;
    default: return 0;
    }
}

bool CommandParser::push(uint8_t b) {
    if (need_super_addr_) {
        need_super_addr_ = false;
        pending_addr_ = b;
        return false;
    }
    if (want_ < 0) {
        if (b >= 0xF0) {
            pending_addr_ = b - 0xF0;
            return false;
        }
        if (b >= 0xE0 && b <= 0xEF) {
            pending_addr_ = 16 + (b - 0xE0);
            return false;
        }
        if (b == cmd::ToFbbSuper) {
            need_super_addr_ = true;
            return false;
        }
        c_ = Command{};
        c_.addr = pending_addr_;
        pending_addr_ = -1;
        c_.op = b;
        want_ = needed_for(b);
        change_param_pending_ = b == cmd::Change;
        if (want_ == 0) {
            want_ = -1;
            return true;
        }
        return false;
    }
    if (c_.n < sizeof c_.data) c_.data[c_.n++] = b;
    --want_;
    if (change_param_pending_) {
        change_param_pending_ = false;
        int len = change_data_len(b);
        want_ = len < 0 ? 0 : len;
    }
    if (want_ == 0) {
        want_ = -1;
        return true;
    }
    return false;
}

} // namespace fovea::fob

// Ascension Flock of Birds RS-232 host protocol, pure codec, no I/O
// (devices.md §1). Data records: 16-bit words sent LS byte first with only
// the top 14 bits, 7 bits per byte; bit 7 of the first byte of a bird's
// record is the phasing bit. Group mode appends the FBB address byte, button
// mode a button byte before it. Host commands are one byte plus data.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace fovea::fob {

// Record formats, named by the command byte that selects them.
enum class Format : uint8_t {
    Position = 'V',
    Angles = 'W',
    Matrix = 'X',
    PosAngles = 'Y',
    PosMatrix = 'Z',
    Quaternion = '\\',
    PosQuat = ']',
};
constexpr size_t kMaxWords = 12;
constexpr int kMaxBirds = 14; // normal addressing

int words_of(Format f);                    // 0 for an unknown format
bool format_from_name(std::string_view name, Format* f); // "position/quaternion", ...
const char* format_name(Format f);
bool has_position(Format f);
// Index of the first orientation word (0 if the format has no position).
int orientation_offset(Format f);

struct Layout {
    Format format = Format::PosQuat;
    bool group = false;  // trailing address byte
    bool button = false; // button byte before the address byte
    size_t bytes() const { return size_t(2 * words_of(format) + button + group); }
};

struct Record {
    int16_t w[kMaxWords]{};
    uint8_t n = 0;
    uint8_t addr = 0;   // FBB address (group mode), else 0
    uint8_t button = 0; // button byte (button mode), else 0
    int64_t t_ns = 0;   // arrival of the record's first byte
};

// One word: LS byte (with the phasing bit when first), then MS byte.
void encode_word(int16_t v, bool first, uint8_t out[2]);
int16_t decode_word(uint8_t ls, uint8_t ms);
// Encodes r per layout; returns bytes written or 0 if out is too small.
size_t encode_record(const Record& r, const Layout& l, std::span<uint8_t> out);

// Scaling (devices.md §1.5). full_scale_in: 36, 72 or 144 (ERT).
inline double to_inches(int16_t w, double full_scale_in) { return w * full_scale_in / 32768.0; }
inline double to_degrees(int16_t w) { return w * 180.0 / 32768.0; }
inline double to_unit(int16_t w) { return w / 32768.0; }
int16_t from_inches(double in, double full_scale_in);
int16_t from_degrees(double deg);
int16_t from_unit(double u);

struct DecoderStats {
    uint64_t records = 0;
    uint64_t garbage_bytes = 0; // skipped while looking for a phasing bit
    uint64_t phase_errors = 0;  // phasing bit in the middle of a record
    uint64_t bad_addr = 0;      // group-mode address outside 1..max_addr
};

// Streaming record decoder; bounded (one record of state).
class Decoder {
public:
    explicit Decoder(const Layout& l, int max_addr = 30);
    template <typename F>
    void feed(std::span<const uint8_t> chunk, int64_t t_ns, F&& on_record) {
        for (uint8_t b : chunk)
            if (push(b, t_ns)) on_record(out_);
    }
    const DecoderStats& stats() const { return st_; }
    const Layout& layout() const { return l_; }
    void reset() { have_ = 0; }

private:
    bool push(uint8_t b, int64_t t);
    Layout l_;
    int max_addr_;
    size_t len_;
    uint8_t buf_[2 * kMaxWords + 2]{};
    size_t have_ = 0;
    int64_t t_first_ = 0;
    Record out_;
    DecoderStats st_;
};

// ---- host commands (devices.md §1.3) ----
namespace cmd {
constexpr uint8_t Point = 'B', Stream = '@', StreamStop = '?', Run = 'F', Sleep = 'G';
constexpr uint8_t Examine = 'O', Change = 'P', Hemisphere = 'L', FbbReset = '/';
constexpr uint8_t ButtonMode = 'M', ButtonRead = 'N', AngleAlign2 = 'q', RefFrame2 = 'r';
constexpr uint8_t AngleAlign1 = 'J', RefFrame1 = 'H', Sync = 'A', NextTransmitter = '0';
constexpr uint8_t RateAll = 'Q', Rate2 = 'R', Rate8 = 'S', Rate32 = 'T';
constexpr uint8_t Xon = 0x11, Xoff = 0x13;
constexpr uint8_t ToFbb = 0xF0, ToFbbExpanded = 0xE0, ToFbbSuper = 0xA0;
} // namespace cmd

namespace param {
constexpr uint8_t BirdStatus = 0, SoftwareRev = 1, CrystalSpeed = 2, PositionScaling = 3;
constexpr uint8_t MeasurementRateCount = 6, ErrorCode = 10, ErrorMask = 11, ModelId = 15;
constexpr uint8_t ExpandedError = 16, AddressingMode = 19, FbbAddress = 21, HemisphereP = 22;
constexpr uint8_t GroupMode = 35, FlockStatus = 36, AutoConfig = 50;
} // namespace param

// The measurement rate from EXAMINE #6 (the rate count) and #2 (the crystal
// speed in MHz), VRPN's formula (devices.md §1.6):
//   rate_hz = 1000 / (4 * (count * (8 / crystal_mhz) / 1000) + 0.3)
// 0 when crystal_mhz is 0.
double measurement_rate_hz(uint16_t count, int crystal_mhz);
// The count a unit with this crystal reports for rate_hz (nearest; the inverse).
uint16_t measurement_rate_count(double rate_hz, int crystal_mhz);

// Hemisphere ('L' data, devices.md §1.8): the half-space the receiver is
// reported in. The field cannot tell p from -p, so a unit reports -p for a
// receiver whose true position lies in the other half.
struct Hemisphere {
    uint8_t axis = 0; // 0x00 X, 0x06 Y, 0x0C Z
    uint8_t sign = 0; // 0 = +, 1 = -
};
// Applies the hemisphere to a true position (any unit).
void apply_hemisphere(const Hemisphere& h, double pos[3]);

// Reply length of EXAMINE VALUE for a parameter (normal addressing); -1 unknown.
int examine_reply_len(uint8_t param);
// Data length that follows CHANGE VALUE's parameter byte; -1 unknown.
int change_data_len(uint8_t param);
// Human-readable error text for an error code (§1.7).
const char* error_text(uint8_t code);

struct Command {
    int addr = -1;      // RS232-to-FBB prefix address, -1 = none
    uint8_t op = 0;
    uint8_t data[16]{};
    uint8_t n = 0;      // data bytes
};

// Host-command parser (the emulator's side). Unknown command bytes and
// unknown CHANGE parameters are reported as single-byte commands so the
// caller can answer with "invalid RS232 command" (error 6).
class CommandParser {
public:
    explicit CommandParser(int sync_data_len = 1) : sync_len_(sync_data_len) {}
    template <typename F>
    void feed(std::span<const uint8_t> chunk, F&& on_command) {
        for (uint8_t b : chunk)
            if (push(b)) on_command(static_cast<const Command&>(c_));
    }

private:
    bool push(uint8_t b);
    int needed_for(uint8_t op) const;
    Command c_;
    int want_ = -1; // data bytes still needed, -1 = expecting a command byte
    bool need_super_addr_ = false;
    bool change_param_pending_ = false;
    int pending_addr_ = -1;
    int sync_len_;
};

} // namespace fovea::fob

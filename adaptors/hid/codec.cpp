#include "codec.h"

#include <algorithm>
#include <cstdio>
#include <string_view>

namespace fovea::hid {
namespace {

constexpr size_t kMaxReportBits = 8 * 4096;
constexpr int kMaxDepth = 32;
constexpr size_t kMaxUsages = 256;

int32_t sext(uint32_t v, int bytes) {
    switch (bytes) {
    case 1: return int8_t(v);
    case 2: return int16_t(v);
    default: return int32_t(v);
    }
}

struct Global {
    uint16_t page = 0;
    int32_t lmin = 0, lmax = 0;
    uint32_t size = 0, count = 0;
    uint8_t id = 0;
};

} // namespace

bool Descriptor::parse(std::span<const uint8_t> d, std::string* err) {
    fields_.clear();
    std::fill(&bits_[0][0], &bits_[0][0] + 3 * 256, 0u);
    uses_ids_ = false;
    application_ = 0;
    Global g;
    Global stack[8];
    int sp = 0;
    std::vector<uint32_t> usages;
    uint32_t umin = 0;
    bool have_umin = false;
    uint32_t coll[kMaxDepth]{};
    int depth = 0;
    auto fail = [&](std::string_view why, size_t at) {
        if (err) *err = std::string(why) + " at descriptor byte " + std::to_string(at);
        return false;
    };
    size_t i = 0;
    while (i < d.size()) {
        size_t at = i;
        uint8_t p = d[i++];
        if (p == 0xFE) { // long item: size, tag, data
            if (i + 2 > d.size()) return fail("truncated long item", at);
            i += 2 + d[i];
            continue;
        }
        int n = (p & 3) == 3 ? 4 : (p & 3);
        if (i + size_t(n) > d.size()) return fail("truncated item", at);
        uint32_t v = 0;
        for (int k = 0; k < n; ++k) v |= uint32_t(d[i + size_t(k)]) << (8 * k);
        i += size_t(n);
        int type = (p >> 2) & 3, tag = p >> 4;
        if (type == 1) { // global
            switch (tag) {
            case 0: g.page = uint16_t(v); break;
            case 1: g.lmin = sext(v, n); break;
            case 2: g.lmax = sext(v, n); break;
            case 7: g.size = v; break;
            case 8:
                if (v == 0 || v > 255) return fail("bad report id", at);
                g.id = uint8_t(v);
                uses_ids_ = true;
                break;
            case 9: g.count = v; break;
            case 10:
                if (sp == 8) return fail("push stack overflow", at);
                stack[sp++] = g;
                break;
            case 11:
                if (sp == 0) return fail("pop without push", at);
                g = stack[--sp];
                break;
            default: break; // physical min/max, unit, exponent: not needed
            }
        } else if (type == 2) { // local
            uint32_t u = n == 4 ? v : (uint32_t(g.page) << 16) | v;
            if (tag == 0) {
                if (usages.size() >= kMaxUsages) return fail("too many usages", at);
                usages.push_back(u);
            } else if (tag == 1) {
                umin = u, have_umin = true;
            } else if (tag == 2 && have_umin) {
                // Counted, not `for (x = umin; x <= u; ++x)`: with u = 0xFFFFFFFF
                // that loop wraps and never ends while the vector grows.
                char range[64];
                std::snprintf(range, sizeof range, "usage range 0x%X..0x%X", unsigned(umin), unsigned(u));
                if (u < umin) return fail(std::string(range) + " ends below its start", at);
                const uint64_t span = uint64_t(u) - umin + 1;
                if (usages.size() + span > kMaxUsages)
                    return fail(std::string(range) + " declares " + std::to_string(span) + " usages, more than the " +
                                    std::to_string(kMaxUsages) + " one main item may use", at);
                for (uint64_t k = 0; k < span; ++k) usages.push_back(umin + uint32_t(k));
                have_umin = false;
            }
        } else if (type == 0) { // main
            if (tag == 0xA) { // collection
                if (depth == kMaxDepth) return fail("collections nested too deep", at);
                uint32_t cu = usages.empty() ? 0 : usages[0];
                if (depth == 0 && application_ == 0) application_ = cu;
                coll[depth++] = cu;
            } else if (tag == 0xC) {
                if (depth == 0) return fail("end collection without collection", at);
                --depth;
            } else if (tag == 0x8 || tag == 0x9 || tag == 0xB) {
                Kind k = tag == 0x8 ? Kind::Input : tag == 0x9 ? Kind::Output : Kind::Feature;
                uint32_t& bits = bits_[int(k)][g.id];
                if (g.size == 0 || g.size > 32) return fail("report size must be 1..32 bits", at);
                if (uint64_t(g.size) * g.count + bits > kMaxReportBits)
                    return fail("report longer than 4096 bytes", at);
                bool variable = v & 2;
                for (uint32_t c = 0; c < g.count; ++c) {
                    uint32_t u = usages.empty() ? 0 : usages[std::min<size_t>(c, usages.size() - 1)];
                    if (variable && u != 0) {
                        if (fields_.size() >= kMaxFields) return fail("too many fields", at);
                        Field f;
                        f.kind = k;
                        f.report_id = g.id;
                        f.bit_offset = bits;
                        f.bit_size = uint8_t(g.size);
                        f.usage = u;
                        f.parent = depth ? coll[depth - 1] : 0;
                        f.logical_min = g.lmin;
                        f.logical_max = (g.lmin >= 0 && g.lmax < 0) ? INT32_MAX : g.lmax;
                        f.constant = v & 1;
                        fields_.push_back(f);
                    }
                    bits += g.size;
                }
            }
            usages.clear();
            have_umin = false;
        }
    }
    if (depth != 0) {
        if (err) *err = "unterminated collection";
        return false;
    }
    if (fields_.empty()) {
        if (err) *err = "descriptor declares no fields";
        return false;
    }
    return true;
}

const Field* Descriptor::find(Kind k, uint32_t u, uint32_t parent) const {
    for (const Field& f : fields_)
        if (f.kind == k && f.usage == u && (parent == 0 || f.parent == parent)) return &f;
    return nullptr;
}

bool Descriptor::read_le(Kind k, uint32_t u, std::span<const uint8_t> r, uint64_t* v) const {
    *v = 0;
    int shift = 0;
    bool any = false;
    for (const Field& f : fields_) {
        if (f.kind != k || f.usage != u) continue;
        if (uses_ids_ && (r.empty() || r[0] != f.report_id)) continue;
        if (shift + f.bit_size > 64) break;
        uint64_t x = uint64_t(get(f, r, uses_ids_)) & (f.bit_size == 64 ? ~0ull : ((1ull << f.bit_size) - 1));
        *v |= x << shift;
        shift += f.bit_size;
        any = true;
    }
    return any;
}

size_t Descriptor::report_bytes(Kind k, uint8_t id) const {
    uint32_t b = bits_[int(k)][id];
    return b ? (b + 7) / 8 + (uses_ids_ ? 1 : 0) : 0;
}

int64_t get(const Field& f, std::span<const uint8_t> r, bool has_id) {
    size_t base = has_id ? 1 : 0;
    uint64_t v = 0;
    for (uint32_t b = 0; b < f.bit_size; ++b) {
        size_t bit = f.bit_offset + b;
        size_t byte = base + bit / 8;
        if (byte >= r.size()) return 0;
        if ((r[byte] >> (bit % 8)) & 1) v |= 1ull << b;
    }
    if (f.is_signed() && f.bit_size < 64 && (v >> (f.bit_size - 1)) & 1) v |= ~0ull << f.bit_size;
    return int64_t(v);
}

void set(const Field& f, std::span<uint8_t> r, bool has_id, int64_t val) {
    size_t base = has_id ? 1 : 0;
    if (base + (f.bit_offset + f.bit_size + 7) / 8 > r.size()) return;
    uint64_t v = uint64_t(val);
    for (uint32_t b = 0; b < f.bit_size; ++b) {
        size_t bit = f.bit_offset + b;
        uint8_t& byte = r[base + bit / 8];
        uint8_t m = uint8_t(1u << (bit % 8));
        byte = ((v >> b) & 1) ? (byte | m) : (byte & ~m);
    }
}

namespace {

bool id_matches(const Descriptor& d, const Field* f, std::span<const uint8_t> r) {
    return f && (!d.uses_report_ids() || (!r.empty() && r[0] == f->report_id));
}

template <typename T>
bool read_field(const Descriptor& d, Kind k, uint16_t u, uint16_t parent, std::span<const uint8_t> r, T& out) {
    const Field* f = d.find(k, U(u), parent ? U(parent) : 0);
    if (!id_matches(d, f, r)) return false;
    out = T(get(*f, r, d.uses_report_ids()));
    return true;
}

std::vector<uint8_t> blank(const Descriptor& d, Kind k, uint16_t any_usage) {
    const Field* f = d.find(k, U(any_usage));
    if (!f) return {};
    std::vector<uint8_t> r(d.report_bytes(k, f->report_id), 0);
    if (d.uses_report_ids() && !r.empty()) r[0] = f->report_id;
    return r;
}

void write_field(const Descriptor& d, Kind k, uint16_t u, uint16_t parent, std::span<uint8_t> r, int64_t v) {
    const Field* f = d.find(k, U(u), parent ? U(parent) : 0);
    if (f && (!d.uses_report_ids() || r[0] == f->report_id)) set(*f, r, d.uses_report_ids(), v);
}

} // namespace

bool decode_tracking(const Descriptor& d, std::span<const uint8_t> r, TrackingData& t) {
    t = TrackingData{};
    const Field* gx = d.find(Kind::Input, U(usage::PosX), U(usage::GazePoint));
    if (!id_matches(d, gx, r)) return false;
    size_t need = d.report_bytes(Kind::Input, gx->report_id);
    if (r.size() < need) return false;
    d.read_le(Kind::Input, U(usage::Timestamp), r, &t.t_us);
    t.has_gaze = read_field(d, Kind::Input, usage::PosX, usage::GazePoint, r, t.gaze_um[0]) &&
                 read_field(d, Kind::Input, usage::PosY, usage::GazePoint, r, t.gaze_um[1]);
    const uint16_t ax[3] = {usage::PosX, usage::PosY, usage::PosZ};
    t.has_left = t.has_right = t.has_head = true;
    for (int i = 0; i < 3; ++i) {
        t.has_left = read_field(d, Kind::Input, ax[i], usage::LeftEye, r, t.left_um[i]) && t.has_left;
        t.has_right = read_field(d, Kind::Input, ax[i], usage::RightEye, r, t.right_um[i]) && t.has_right;
        t.has_head = read_field(d, Kind::Input, ax[i], usage::HeadPosition, r, t.head_um[i]) && t.has_head;
    }
    return true;
}

bool decode_capabilities(const Descriptor& d, std::span<const uint8_t> r, CapabilitiesReport& c) {
    c = CapabilitiesReport{};
    if (!read_field(d, Kind::Feature, usage::Quality, 0, r, c.quality)) return false;
    read_field(d, Kind::Feature, usage::MinDistance, 0, r, c.min_um);
    read_field(d, Kind::Feature, usage::OptDistance, 0, r, c.opt_um);
    read_field(d, Kind::Feature, usage::MaxDistance, 0, r, c.max_um);
    read_field(d, Kind::Feature, usage::MaxScreenWidth, 0, r, c.max_w_um);
    read_field(d, Kind::Feature, usage::MaxScreenHeight, 0, r, c.max_h_um);
    return true;
}

bool decode_configuration(const Descriptor& d, std::span<const uint8_t> r, ConfigurationReport& c) {
    c = ConfigurationReport{};
    if (!read_field(d, Kind::Feature, usage::DisplayVendor, 0, r, c.vendor)) return false;
    read_field(d, Kind::Feature, usage::DisplayProduct, 0, r, c.product);
    read_field(d, Kind::Feature, usage::DisplaySerial, 0, r, c.serial);
    read_field(d, Kind::Feature, usage::DisplayDate, 0, r, c.date);
    read_field(d, Kind::Feature, usage::CalWidth, 0, r, c.cal_w_um);
    read_field(d, Kind::Feature, usage::CalHeight, 0, r, c.cal_h_um);
    return true;
}

bool decode_status(const Descriptor& d, std::span<const uint8_t> r, StatusReport& s) {
    s = StatusReport{};
    Kind k = d.find(Kind::Input, U(usage::ConfigStatus)) && id_matches(d, d.find(Kind::Input, U(usage::ConfigStatus)), r)
                 ? Kind::Input : Kind::Feature;
    if (!read_field(d, k, usage::ConfigStatus, 0, r, s.config_status)) return false;
    read_field(d, k, usage::SamplingFrequency, 0, r, s.sampling_hz);
    return true;
}

std::vector<uint8_t> encode_tracking(const Descriptor& d, const TrackingData& t) {
    auto r = blank(d, Kind::Input, usage::PosX);
    if (r.empty()) return r;
    int shift = 0;
    for (const Field& f : d.fields())
        if (f.kind == Kind::Input && f.usage == U(usage::Timestamp) && shift < 64) {
            set(f, r, d.uses_report_ids(), int64_t(t.t_us >> shift));
            shift += f.bit_size;
        }
    write_field(d, Kind::Input, usage::PosX, usage::GazePoint, r, t.gaze_um[0]);
    write_field(d, Kind::Input, usage::PosY, usage::GazePoint, r, t.gaze_um[1]);
    const uint16_t ax[3] = {usage::PosX, usage::PosY, usage::PosZ};
    for (int i = 0; i < 3; ++i) {
        write_field(d, Kind::Input, ax[i], usage::LeftEye, r, t.left_um[i]);
        write_field(d, Kind::Input, ax[i], usage::RightEye, r, t.right_um[i]);
        write_field(d, Kind::Input, ax[i], usage::HeadPosition, r, t.head_um[i]);
    }
    return r;
}

std::vector<uint8_t> encode_capabilities(const Descriptor& d, const CapabilitiesReport& c) {
    auto r = blank(d, Kind::Feature, usage::Quality);
    if (r.empty()) return r;
    write_field(d, Kind::Feature, usage::Quality, 0, r, c.quality);
    write_field(d, Kind::Feature, usage::MinDistance, 0, r, c.min_um);
    write_field(d, Kind::Feature, usage::OptDistance, 0, r, c.opt_um);
    write_field(d, Kind::Feature, usage::MaxDistance, 0, r, c.max_um);
    write_field(d, Kind::Feature, usage::MaxScreenWidth, 0, r, c.max_w_um);
    write_field(d, Kind::Feature, usage::MaxScreenHeight, 0, r, c.max_h_um);
    return r;
}

std::vector<uint8_t> encode_configuration(const Descriptor& d, const ConfigurationReport& c) {
    auto r = blank(d, Kind::Feature, usage::DisplayVendor);
    if (r.empty()) return r;
    write_field(d, Kind::Feature, usage::DisplayVendor, 0, r, c.vendor);
    write_field(d, Kind::Feature, usage::DisplayProduct, 0, r, c.product);
    write_field(d, Kind::Feature, usage::DisplaySerial, 0, r, c.serial);
    write_field(d, Kind::Feature, usage::DisplayDate, 0, r, c.date);
    write_field(d, Kind::Feature, usage::CalWidth, 0, r, c.cal_w_um);
    write_field(d, Kind::Feature, usage::CalHeight, 0, r, c.cal_h_um);
    return r;
}

std::vector<uint8_t> encode_status(const Descriptor& d, const StatusReport& s) {
    auto r = blank(d, Kind::Feature, usage::ConfigStatus);
    if (r.empty()) return r;
    write_field(d, Kind::Feature, usage::ConfigStatus, 0, r, s.config_status);
    write_field(d, Kind::Feature, usage::SamplingFrequency, 0, r, s.sampling_hz);
    return r;
}

std::vector<uint8_t> encode_control(const Descriptor& d, uint8_t m) {
    auto r = blank(d, Kind::Feature, usage::ModeRequest);
    if (!r.empty()) write_field(d, Kind::Feature, usage::ModeRequest, 0, r, m);
    return r;
}

int decode_control(const Descriptor& d, std::span<const uint8_t> r) {
    int m = -1;
    return read_field(d, Kind::Feature, usage::ModeRequest, 0, r, m) ? m : -1;
}

namespace {

struct Builder {
    std::vector<uint8_t> b;
    void item(uint8_t prefix, uint32_t v, int n) {
        uint8_t sz = n == 4 ? 3 : uint8_t(n);
        b.push_back(uint8_t(prefix | sz));
        for (int k = 0; k < n; ++k) b.push_back(uint8_t(v >> (8 * k)));
    }
    void page(uint16_t p) { item(0x04, p, 1); }
    void use(uint16_t u) { item(0x08, u, u > 0xFF ? 2 : 1); }
    void lmin(int32_t v) { item(0x14, uint32_t(v), 4); }
    void lmax(int32_t v) { item(0x24, uint32_t(v), 4); }
    void size(uint8_t s) { item(0x74, s, 1); }
    void count(uint8_t c) { item(0x94, c, 1); }
    void id(uint8_t i) { item(0x84, i, 1); }
    void unit_um() { item(0x54, 0x0C, 1); item(0x64, 0x11, 1); } // exponent -4, cm -> µm
    void no_unit() { item(0x54, 0, 1); item(0x64, 0, 1); }
    void input(uint8_t f) { item(0x80, f, 1); }
    void feature(uint8_t f) { item(0xB0, f, 1); }
    void begin(uint8_t kind) { item(0xA0, kind, 1); }
    void end() { b.push_back(0xC0); }
};

} // namespace

std::vector<uint8_t> gazehid_descriptor(bool with_head) {
    Builder d;
    d.page(kPage);
    d.use(usage::EyeTracker);
    d.begin(0x01); // application
    // Tracking data, input 0x10.
    d.use(usage::TrackingData);
    d.begin(0x02);
    d.id(0x10);
    d.lmin(0); d.lmax(255); d.size(8); d.count(8);
    d.use(usage::Timestamp);
    d.input(0x02);
    d.size(32); d.lmin(INT32_MIN); d.lmax(INT32_MAX); d.unit_um();
    auto point = [&](uint16_t u, uint8_t n, uint8_t flags) {
        d.use(u);
        d.begin(0x00); // physical
        d.count(n);
        d.use(usage::PosX); d.use(usage::PosY);
        if (n == 3) d.use(usage::PosZ);
        d.input(flags); // GazeHid declares the points Cnst,Var,Abs (0x03)
        d.end();
    };
    point(usage::GazePoint, 2, 0x03);
    point(usage::LeftEye, 3, 0x03);
    point(usage::RightEye, 3, 0x03);
    if (with_head) {
        point(usage::HeadPosition, 3, 0x02);
        d.count(3); d.input(0x03); // direction: padding
    } else {
        d.count(6); d.input(0x03);  // head position and direction: padding
    }
    d.end();
    d.no_unit();
    // Capabilities, feature 0x11.
    d.use(usage::Capabilities);
    d.begin(0x02);
    d.id(0x11);
    d.size(8); d.count(1); d.lmin(1); d.lmax(4);
    d.use(usage::Quality); d.feature(0x02);
    d.size(32); d.count(5); d.lmin(0); d.lmax(INT32_MAX);
    d.use(usage::MinDistance); d.use(usage::OptDistance); d.use(usage::MaxDistance);
    d.use(usage::MaxScreenWidth); d.use(usage::MaxScreenHeight);
    d.feature(0x02);
    d.end();
    // Configuration, feature 0x12.
    d.use(usage::Configuration);
    d.begin(0x02);
    d.id(0x12);
    d.size(16); d.count(2); d.lmin(0); d.lmax(0xFFFF);
    d.use(usage::DisplayVendor); d.use(usage::DisplayProduct); d.feature(0x02);
    d.size(32); d.count(1); d.lmax(INT32_MAX);
    d.use(usage::DisplaySerial); d.feature(0x02);
    d.size(16); d.lmax(0xFFFF);
    d.use(usage::DisplayDate); d.feature(0x02);
    d.size(32); d.count(2); d.lmax(INT32_MAX);
    d.use(usage::CalWidth); d.use(usage::CalHeight); d.feature(0x02);
    d.end();
    // Status, feature and input 0x13.
    d.use(usage::Status);
    d.begin(0x02);
    d.id(0x13);
    for (int pass = 0; pass < 2; ++pass) {
        d.size(8); d.count(1); d.lmin(0); d.lmax(4);
        d.use(usage::ConfigStatus);
        pass ? d.input(0x02) : d.feature(0x02);
        d.size(16); d.lmax(0xFFFF);
        d.use(usage::SamplingFrequency);
        pass ? d.input(0x02) : d.feature(0x02);
    }
    d.end();
    // Control, feature 0x14.
    d.use(usage::Control);
    d.begin(0x02);
    d.id(0x14);
    d.size(8); d.count(1); d.lmin(0); d.lmax(7);
    d.use(usage::ModeRequest); d.feature(0x02);
    d.end();
    d.end();
    return d.b;
}

} // namespace fovea::hid

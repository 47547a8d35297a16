// Decode cost per record: a buffer of encoded records is decoded several
// times; the median pass gives ns per record.
#include <algorithm>
#include <random>
#include <vector>

#include "bench_devices.h"
#include "fob/codec.h"
#include "hid/codec.h"
#include "iscan/codec.h"
#include "foundation/clock.h"
#include "mouse/codec.h"
#include "smi/codec.h"
#include "stats.h"

namespace fovea::bench {
namespace {

template <typename F>
double ns_per_record(int records, F&& pass) {
    std::vector<double> t;
    for (int rep = 0; rep < 7; ++rep) {
        int64_t a = mono_ns();
        size_t n = pass();
        int64_t b = mono_ns();
        if (n != size_t(records)) return -1; // decoded the wrong number: not a valid measurement
        t.push_back(double(b - a) / records);
    }
    return std::round(percentile(t, 50) * 10) / 10;
}

} // namespace

nlohmann::json decode_cost(int records) {
    nlohmann::json out;
    std::mt19937 rng(1);
    { // ISCAN, 6 words, with the timing rule on (one chunk per record)
        std::vector<uint8_t> buf;
        for (int k = 0; k < records; ++k) {
            int16_t w[6];
            for (auto& x : w) x = int16_t(rng() % 2000);
            uint8_t b[14];
            iscan::encode(w, b);
            buf.insert(buf.end(), b, b + 14);
        }
        out["iscan_6_words"] = ns_per_record(records, [&] {
            iscan::Decoder d(6, 2'000'000);
            size_t n = 0;
            for (int k = 0; k < records; ++k)
                d.feed(std::span(buf).subspan(size_t(k) * 14, 14), int64_t(k) * 4'000'000, [&](const iscan::Record&) { ++n; });
            return n; // the first burst after a gap locks at once: every record arrives
        });
    }
    { // Flock, group mode POSITION/QUATERNION
        fob::Layout l{fob::Format::PosQuat, true, false};
        std::vector<uint8_t> buf;
        for (int k = 0; k < records; ++k) {
            fob::Record r;
            r.n = 7;
            r.addr = uint8_t(1 + k % 2);
            for (int i = 0; i < 7; ++i) r.w[i] = int16_t(rng());
            uint8_t b[15];
            fob::encode_record(r, l, b);
            buf.insert(buf.end(), b, b + 15);
        }
        out["fob_pos_quat_group"] = ns_per_record(records, [&] {
            fob::Decoder d(l);
            size_t n = 0;
            d.feed(buf, 0, [&](const fob::Record&) { ++n; });
            return n;
        });
    }
    { // SMI binocular line, 7 tokens
        smi::Format f;
        smi::parse_format("%ET %TU %SX %SY %DX %DY %PD", f, nullptr);
        std::vector<std::string> lines;
        for (int k = 0; k < records; ++k) {
            smi::Sample s;
            s.t_us = 100000000000LL + k * 4000;
            for (int t = 0; t < smi::kTokCount; ++t) s.left[t] = rng() % 1900, s.right[t] = rng() % 1900;
            char b[256];
            size_t n = smi::encode_sample(s, f, b);
            lines.emplace_back(b, n);
        }
        out["smi_et_spl_binocular"] = ns_per_record(records, [&] {
            size_t n = 0;
            smi::Sample s;
            for (auto& l : lines) n += smi::parse_sample(l, f, s, nullptr);
            return n;
        });
    }
    { // HID tracking report, fields located by the parsed descriptor
        hid::Descriptor d;
        d.parse(hid::gazehid_descriptor(), nullptr);
        hid::TrackingData t;
        t.gaze_um[0] = 100000;
        auto r = hid::encode_tracking(d, t);
        out["hid_tracking_report"] = ns_per_record(records, [&] {
            size_t n = 0;
            hid::TrackingData o;
            for (int k = 0; k < records; ++k) n += hid::decode_tracking(d, r, o);
            return n;
        });
    }
    { // evdev: REL_X, REL_Y, SYN_REPORT per sample
        std::vector<uint8_t> buf;
        for (int k = 0; k < records; ++k)
            for (auto [ty, c] : {std::pair{EV_REL, REL_X}, {EV_REL, REL_Y}, {EV_SYN, SYN_REPORT}}) {
                uint8_t b[mouse::kEventBytes];
                mouse::encode_event(uint16_t(ty), uint16_t(c), ty == EV_SYN ? 0 : (k % 2 ? 1 : -1), 0, b);
                buf.insert(buf.end(), b, b + sizeof b);
            }
        out["mouse_evdev_report"] = ns_per_record(records, [&] {
            mouse::Decoder d(1920, 1080);
            size_t n = 0;
            d.feed(buf, [&](const mouse::Pointer&) { ++n; });
            return n;
        });
    }
    out["unit"] = "ns per record (median of 7 passes)";
    out["records"] = records;
    return out;
}

} // namespace fovea::bench

// HID report descriptors (adaptors/hid/codec.cpp), what a device hands the
// adaptor at open. A descriptor that parses must describe fields inside
// their reports, and its reports must encode and decode without leaving
// them; the descriptor's own bytes are also decoded as reports against it.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "fuzz_check.h"
#include "hid/codec.h"

using namespace fovea;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::span<const uint8_t> bytes(data, size);
    hid::Descriptor d;
    std::string err;
    if (!d.parse(bytes, &err)) {
        FUZZ_CHECK(!err.empty());
        return 0;
    }
    FUZZ_CHECK(d.fields().size() <= hid::Descriptor::kMaxFields);
    for (const hid::Field& f : d.fields()) {
        const size_t len = d.report_bytes(f.kind, f.report_id);
        FUZZ_CHECK(f.bit_size >= 1 && f.bit_size <= 32);
        FUZZ_CHECK((f.bit_offset + f.bit_size + 7) / 8 + (d.uses_report_ids() ? 1 : 0) <= len);
    }
    hid::TrackingData t;
    t.t_us = 123456789;
    t.gaze_um[0] = -5, t.gaze_um[1] = 7;
    auto r = hid::encode_tracking(d, t);
    hid::TrackingData back;
    (void)hid::decode_tracking(d, r, back);
    (void)hid::decode_tracking(d, bytes, back);
    hid::CapabilitiesReport c;
    (void)hid::decode_capabilities(d, hid::encode_capabilities(d, hid::CapabilitiesReport{}), c);
    (void)hid::decode_capabilities(d, bytes, c);
    hid::ConfigurationReport cf;
    (void)hid::decode_configuration(d, hid::encode_configuration(d, hid::ConfigurationReport{}), cf);
    hid::StatusReport s;
    (void)hid::decode_status(d, hid::encode_status(d, hid::StatusReport{}), s);
    (void)hid::decode_status(d, bytes, s);
    (void)hid::decode_control(d, hid::encode_control(d, 2));
    (void)hid::decode_control(d, bytes);
    return 0;
}

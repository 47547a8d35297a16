// HID input and feature reports (adaptors/hid/codec.cpp) against the GazeHid
// descriptor a device declared: byte 0 picks the layout (with or without the
// head collection), the rest is one report as hidraw returns it.
#include <cstddef>
#include <cstdint>
#include <span>

#include "fuzz_check.h"
#include "hid/codec.h"

using namespace fovea;

namespace {
const hid::Descriptor& layout(bool head) {
    static hid::Descriptor d[2];
    static bool ready = [] {
        FUZZ_CHECK(d[0].parse(hid::gazehid_descriptor(false), nullptr));
        FUZZ_CHECK(d[1].parse(hid::gazehid_descriptor(true), nullptr));
        return true;
    }();
    (void)ready;
    return d[head];
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    const hid::Descriptor& d = layout(data[0] & 1);
    std::span<const uint8_t> r(data + 1, size - 1);
    hid::TrackingData t;
    if (hid::decode_tracking(d, r, t)) {
        // What decodes re-encodes to a report that decodes the same.
        auto again = hid::encode_tracking(d, t);
        hid::TrackingData t2;
        FUZZ_CHECK(hid::decode_tracking(d, again, t2));
        FUZZ_CHECK(t2.t_us == t.t_us && t2.gaze_um[0] == t.gaze_um[0] && t2.gaze_um[1] == t.gaze_um[1]);
        FUZZ_CHECK(t2.left_um[2] == t.left_um[2] && t2.right_um[0] == t.right_um[0]);
    }
    hid::CapabilitiesReport c;
    (void)hid::decode_capabilities(d, r, c);
    hid::ConfigurationReport cf;
    (void)hid::decode_configuration(d, r, cf);
    hid::StatusReport s;
    (void)hid::decode_status(d, r, s);
    (void)hid::decode_control(d, r);
    return 0;
}

// Mouse-driven tracker (seed 000: "simulating the eye tracker with a
// mouse"): Linux evdev input_event records, pure codec, no I/O. Relative
// motion is integrated and clamped to the screen; absolute axes are scaled
// from their range. A pointer sample is emitted on each SYN_REPORT.
#pragma once

#include <linux/input.h>

#include <cstddef>
#include <cstdint>
#include <span>

namespace fovea::mouse {

constexpr size_t kEventBytes = sizeof(input_event); // 24 on 64-bit Linux

struct AbsRange {
    int32_t min = 0, max = 0; // max <= min: axis unknown
};

struct Pointer {
    double x_px = 0, y_px = 0;
    bool buttons = false;  // any button held
    int64_t t_event_ns = 0; // kernel event time (CLOCK_MONOTONIC if set, else realtime);
                            // FOVEA_TIME_NONE when the event's time is out of range
};

// Writes one input_event; returns kEventBytes (0 if out is too small).
size_t encode_event(uint16_t type, uint16_t code, int32_t value, int64_t t_ns, std::span<uint8_t> out);

// sec.usec as ns; FOVEA_TIME_NONE when negative, usec >= 10^6 or past int64.
int64_t event_time_ns(int64_t sec, int64_t usec);

class Decoder {
public:
    Decoder(double width_px, double height_px, AbsRange ax = {}, AbsRange ay = {}, double rel_gain = 1.0);
    // Feeds raw bytes (partial events are kept); on_pointer(const Pointer&)
    // at each SYN_REPORT after a change. Bounded: one event of state.
    template <typename F>
    void feed(std::span<const uint8_t> chunk, F&& on_pointer) {
        for (uint8_t b : chunk) {
            buf_[have_++] = b;
            if (have_ == kEventBytes) {
                have_ = 0;
                if (event()) on_pointer(static_cast<const Pointer&>(p_));
            }
        }
    }
    void set_position(double x, double y) { p_.x_px = x, p_.y_px = y; }
    uint64_t dropped_reports() const { return dropped_; }

private:
    bool event();
    double w_, h_;
    AbsRange ax_, ay_;
    double gain_;
    uint8_t buf_[kEventBytes]{};
    size_t have_ = 0;
    Pointer p_;
    bool changed_ = false, dropping_ = false;
    uint64_t dropped_ = 0;
};

} // namespace fovea::mouse

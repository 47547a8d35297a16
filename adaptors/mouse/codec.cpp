#include "codec.h"

#include <algorithm>
#include <cstring>

#include "fovea_protocol.h"

namespace fovea::mouse {

size_t encode_event(uint16_t type, uint16_t code, int32_t value, int64_t t_ns, std::span<uint8_t> out) {
    if (out.size() < kEventBytes) return 0;
    input_event ev{};
    ev.input_event_sec = decltype(ev.input_event_sec)(t_ns / 1000000000);
    ev.input_event_usec = decltype(ev.input_event_usec)((t_ns % 1000000000) / 1000);
    ev.type = type;
    ev.code = code;
    ev.value = value;
    std::memcpy(out.data(), &ev, kEventBytes);
    return kEventBytes;
}

// The bytes are untrusted: a time that does not fit int64 ns (or a usec
// outside 0..999999) is no time, not a signed overflow.
int64_t event_time_ns(int64_t sec, int64_t usec) {
    if (sec < 0 || usec < 0 || usec >= 1000000 || sec > (INT64_MAX - 999999999) / 1000000000) return FOVEA_TIME_NONE;
    return sec * 1000000000 + usec * 1000;
}

Decoder::Decoder(double w, double h, AbsRange ax, AbsRange ay, double gain)
    : w_(w), h_(h), ax_(ax), ay_(ay), gain_(gain) {
    p_.x_px = w / 2;
    p_.y_px = h / 2;
}

bool Decoder::event() {
    input_event ev;
    std::memcpy(&ev, buf_, kEventBytes);
    p_.t_event_ns = event_time_ns(ev.input_event_sec, ev.input_event_usec);
    // In double: v - min and max - min overflow int32 for a full-range axis.
    auto scale = [](int32_t v, AbsRange r, double span) {
        return r.max > r.min ? (double(v) - r.min) / (double(r.max) - r.min) * span : double(v);
    };
    switch (ev.type) {
    case EV_REL:
        if (ev.code == REL_X) p_.x_px = std::clamp(p_.x_px + ev.value * gain_, 0.0, w_ - 1), changed_ = true;
        if (ev.code == REL_Y) p_.y_px = std::clamp(p_.y_px + ev.value * gain_, 0.0, h_ - 1), changed_ = true;
        break;
    case EV_ABS:
        if (ev.code == ABS_X) p_.x_px = std::clamp(scale(ev.value, ax_, w_), 0.0, w_ - 1), changed_ = true;
        if (ev.code == ABS_Y) p_.y_px = std::clamp(scale(ev.value, ay_, h_), 0.0, h_ - 1), changed_ = true;
        break;
    case EV_KEY:
        if (ev.code >= BTN_MOUSE && ev.code < BTN_JOYSTICK) p_.buttons = ev.value != 0, changed_ = true;
        break;
    case EV_SYN:
        if (ev.code == SYN_DROPPED) { // kernel buffer overrun: discard until the next report
            dropping_ = true;
            ++dropped_;
            return false;
        }
        if (ev.code == SYN_REPORT) {
            bool emit = changed_ && !dropping_;
            changed_ = false;
            dropping_ = false;
            return emit;
        }
        break;
    default: break;
    }
    return false;
}

} // namespace fovea::mouse

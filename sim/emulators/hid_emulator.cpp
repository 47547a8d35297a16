#include "hid_emulator.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "adaptor.h"
#include "foundation/clock.h"

namespace fovea::sim {

class HidEmuHandle final : public hid::HidDevice {
public:
    explicit HidEmuHandle(HidEmulator& e) : e_(e) {}
    std::vector<uint8_t> report_descriptor() override { return e_.bytes_; }
    size_t read_input(std::span<uint8_t> buf, int timeout_ms, int64_t* t) override {
        bool gone = false;
        auto r = e_.next_report(timeout_ms, &gone);
        if (t) *t = mono_ns();
        if (gone) throw DeviceError("hid emulator: device unplugged", ENODEV);
        size_t n = std::min(r.size(), buf.size());
        std::copy_n(r.begin(), n, buf.begin()); // r may be empty: memcpy from null is UB
        return n;
    }
    size_t get_feature(uint8_t id, std::span<uint8_t> buf) override {
        std::vector<uint8_t> r;
        const hid::Descriptor& d = e_.desc_;
        if (id == 0x11) r = hid::encode_capabilities(d, {1, 500000, 650000, 900000, 600000, 350000});
        if (id == 0x12) {
            const Screen& s = e_.o_.observer.screen;
            r = hid::encode_configuration(d, {0x10AC, 0x4321, 2020, 12345, int32_t(s.width_m * 1e6), int32_t(s.height_m * 1e6)});
        }
        if (id == 0x13) r = hid::encode_status(d, {1, int(e_.o_.rate_hz)});
        size_t n = std::min(r.size(), buf.size());
        std::copy_n(r.begin(), n, buf.begin()); // r may be empty: memcpy from null is UB
        return n;
    }
    bool set_feature(std::span<const uint8_t> r) override {
        int m = hid::decode_control(e_.desc_, r);
        if (m < 0) return false;
        e_.mode_ = m;
        return true;
    }
    std::string describe() const override { return "hid emulator"; }

private:
    HidEmulator& e_;
};

HidEmulator::HidEmulator(const HidEmuOptions& o)
    : o_(o), bytes_(hid::gazehid_descriptor(o.with_head)), obs_(o.observer), rng_(o.seed), truth_(o.truth_path) {
    desc_.parse(bytes_, nullptr);
    t0_ = next_ = mono_ns();
}

std::unique_ptr<hid::HidDevice> HidEmulator::open() {
    std::lock_guard<std::mutex> l(m_);
    double ts = double(mono_ns() - t0_) * 1e-9;
    const Faults& f = o_.faults;
    if (f.disconnect_at_s >= 0 && ts >= f.disconnect_at_s && ts < f.disconnect_at_s + f.reconnect_ms / 1000.0)
        throw DeviceError("hid emulator: no such device (unplugged)", ENODEV);
    return std::make_unique<HidEmuHandle>(*this);
}

std::vector<uint8_t> HidEmulator::next_report(int timeout_ms, bool* gone) {
    int64_t deadline = mono_ns() + int64_t(timeout_ms) * 1000000;
    const Faults& f = o_.faults;
    for (;;) {
        int64_t now = mono_ns();
        double ts = double(now - t0_) * 1e-9;
        if (f.disconnect_at_s >= 0 && ts >= f.disconnect_at_s && ts < f.disconnect_at_s + f.reconnect_ms / 1000.0) {
            *gone = true;
            return {};
        }
        bool stalled = f.stall_at_s >= 0 && ts >= f.stall_at_s && ts < f.stall_at_s + f.stall_ms / 1000.0;
        if (now >= next_) {
            std::lock_guard<std::mutex> l(m_);
            int64_t tick = next_;
            next_ += int64_t(1e9 / o_.rate_hz);
            if (now - next_ > 100'000'000) next_ = now;
            if (!stalled && (mode_ & hid::mode::GazePoint)) {
                if (f.garbage_every_s > 0 && now - last_garbage_ > int64_t(f.garbage_every_s * 1e9)) {
                    last_garbage_ = now;
                    return {0x42, 0x01, 0x02}; // a report id the descriptor does not declare
                }
                const Truth& tr = obs_.at(tick - t0_);
                const Screen& s = o_.observer.screen;
                hid::TrackingData td;
                td.t_us = uint64_t((tick - t0_) / 1000);
                bool open = tr.eye[0].open || tr.eye[1].open;
                double x = (tr.eye[0].x_px + tr.eye[1].x_px) / 2 + o_.noise_px * gauss_(rng_);
                double y = (tr.eye[0].y_px + tr.eye[1].y_px) / 2 + o_.noise_px * gauss_(rng_);
                td.gaze_um[0] = open ? int32_t(std::lround(x / s.width_px * s.width_m * 1e6)) : 0;
                td.gaze_um[1] = open ? int32_t(std::lround(y / s.height_px * s.height_m * 1e6)) : 0;
                double ipd = o_.observer.ipd_m * 1e6 / 2, z = s.distance_m * 1e6;
                td.left_um[0] = int32_t(-ipd), td.left_um[2] = int32_t(z);
                td.right_um[0] = int32_t(ipd), td.right_um[2] = int32_t(z);
                td.head_um[2] = int32_t(z);
                truth_.gaze(now, seq_++, tr);
                return hid::encode_tracking(desc_, td);
            }
            continue;
        }
        if (now >= deadline) return {};
        sleep_until_ns(std::min(next_, deadline));
    }
}

} // namespace fovea::sim

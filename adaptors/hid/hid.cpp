// HID eye-tracker adaptor. open(): find the device (configured path, or the
// first hidraw node whose top-level usage page is 0x12), parse its report
// descriptor to locate every field by usage (no fixed offsets), read the
// Capabilities / Configuration / Status feature reports, then set Control
// mode (gaze point + eye position). run(): Tracking Data input reports
// become gaze samples (device µs timestamp kept; gaze in µm from the
// display's upper-left corner converted with the configured screen), Status
// input reports update the device state. Silence past timeout_ms, or a
// read error, throws DeviceError.
#include "hid.h"

#include <cmath>

#include "adaptor_util.h"
#include "hid/codec.h"
#include "hid_log.h"

namespace fovea {
namespace {

struct HidOptions {
    std::string usb; // hotplug gate "VVVV:PPPP"
    std::string path;      // "" = enumerate by usage page
    int mode = hid::mode::GazePoint | hid::mode::EyePosition;
    int timeout_ms = 1000;
    double nominal_rate_hz = 90;
    std::string log;
    std::string config_inline;
};

HidOptions parse(const DeviceConfig& cfg) {
    const toml::table& t = *cfg.table;
    const std::string& f = cfg.source;
    reject_unknown_keys(t, f, {"name", "driver", "path", "mode_request", "timeout_ms", "rate_hz", "usb", "log"},
                        "a hid [[device]]");
    HidOptions o;
    o.usb = get_usb(t, f);
    o.path = get_or<std::string>(t, f, "path", "");
    o.mode = get_or<int>(t, f, "mode_request", o.mode, 1, 7);
    o.timeout_ms = get_or<int>(t, f, "timeout_ms", 1000, 50, 60000);
    o.nominal_rate_hz = get_or<double>(t, f, "rate_hz", 90.0, 1.0, 2000.0);
    o.log = get_or<std::string>(t, f, "log", "");
    o.config_inline = inline_toml(t);
    return o;
}

class HidTracker final : public Adaptor {
public:
    HidTracker(const DeviceConfig& cfg, HidOptions o, HidOpener opener)
        : cfg_(cfg), o_(std::move(o)), opener_(std::move(opener)), usb_(o_.usb) {}

    Capabilities capabilities() const override {
        Capabilities c;
        c.flags = FOVEA_CAP_GAZE | FOVEA_CAP_DEVICE_TIME | FOVEA_CAP_CALIBRATION;
        c.roles = {kRoleEye}; // an eye tracker, even when it also reports head position
        if (desc_ok_ && desc_.find(hid::Kind::Input, hid::U(hid::usage::PosX), hid::U(hid::usage::LeftEye)))
            c.flags |= FOVEA_CAP_EYE_POSITION | FOVEA_CAP_BINOCULAR | FOVEA_CAP_EYE_DISTANCE;
        if (desc_ok_ && desc_.find(hid::Kind::Input, hid::U(hid::usage::PosX), hid::U(hid::usage::HeadPosition)))
            c.flags |= FOVEA_CAP_HEAD_POSE;
        c.nominal_rate_hz = status_.sampling_hz > 0 ? status_.sampling_hz : o_.nominal_rate_hz;
        c.model = fmt::format("HID eye tracker (usage page 0x12){}", where_.empty() ? "" : " at " + where_);
        if (caps_.quality) c.model += fmt::format(", quality {}, tracking {}-{} mm", caps_.quality, caps_.min_um / 1000, caps_.max_um / 1000);
        return c;
    }

    void open() override {
        close();
        usb_.require();
        if (opener_) dev_ = opener_();
        else {
            std::string path = o_.path;
            if (path.empty()) {
                auto list = hid::enumerate_trackers();
                if (list.empty()) throw DeviceError("hid: no device with usage page 0x12 (eye tracker) found", ENODEV);
                path = list[0].path;
            }
            dev_ = hid::open_hidraw(path);
        }
        if (!o_.log.empty()) // raw traffic, one file across re-plugs
            dev_ = std::make_unique<hid::RecordingHid>(std::move(dev_), &log_, o_.log, o_.config_inline);
        where_ = dev_->describe();
        std::string err;
        desc_ok_ = desc_.parse(dev_->report_descriptor(), &err);
        if (!desc_ok_) throw DeviceError(fmt::format("hid {}: bad report descriptor: {}", where_, err), EPROTO);
        if (desc_.application() != hid::U(hid::usage::EyeTracker))
            throw DeviceError(fmt::format("hid {}: not an eye tracker (application usage 0x{:x})", where_, desc_.application()));
        if (!desc_.find(hid::Kind::Input, hid::U(hid::usage::PosX), hid::U(hid::usage::GazePoint)))
            throw DeviceError(fmt::format("hid {}: descriptor has no gaze point", where_), EPROTO);
        uint8_t buf[256];
        size_t n = dev_->get_feature(0x11, buf);
        if (n) hid::decode_capabilities(desc_, {buf, n}, caps_);
        n = dev_->get_feature(0x12, buf);
        if (n) hid::decode_configuration(desc_, {buf, n}, config_);
        n = dev_->get_feature(0x13, buf);
        if (n) hid::decode_status(desc_, {buf, n}, status_);
        auto ctl = hid::encode_control(desc_, uint8_t(o_.mode));
        if (ctl.empty() || !dev_->set_feature(ctl))
            throw DeviceError(fmt::format("hid {}: cannot set the control mode", where_), EIO);
    }

    void run(SampleSink& sink, const std::atomic<bool>& stop) override {
        if (!dev_) throw DeviceError("hid: run() before open()");
        sink.status(FOVEA_DEV_STREAMING, uint32_t(status_.config_status),
                    fmt::format("configuration status {}", status_.config_status));
        uint8_t buf[4096];
        int64_t last = mono_ns();
        uint64_t k = 0;
        int last_status = status_.config_status;
        while (!stop.load(std::memory_order_relaxed)) {
            int64_t t = 0;
            size_t n = dev_->read_input(buf, 50, &t);
            int64_t now = n ? t : mono_ns();
            if (n) {
                std::span<const uint8_t> r(buf, n);
                hid::TrackingData td;
                hid::StatusReport st;
                if (hid::decode_tracking(desc_, r, td)) {
                    last = now;
                    fovea_gaze_sample s = to_sample(td, t, k++);
                    sink.gaze(s);
                } else if (hid::decode_status(desc_, r, st)) {
                    last = now;
                    status_ = st;
                    if (st.config_status != last_status)
                        sink.status(FOVEA_DEV_STREAMING, uint32_t(st.config_status),
                                    fmt::format("configuration status {}", st.config_status));
                    last_status = st.config_status;
                } // other reports: ignored (counted as garbage would need a field)
            }
            usb_.check();
            if (now - last > int64_t(o_.timeout_ms) * 1000000)
                throw DeviceError(fmt::format("hid {}: no report for {} ms", where_, o_.timeout_ms), ETIMEDOUT);
        }
        auto ctl = hid::encode_control(desc_, 0);
        if (!ctl.empty()) dev_->set_feature(ctl);
    }

    void close() noexcept override { dev_.reset(); }

private:
    fovea_gaze_sample to_sample(const hid::TrackingData& td, int64_t t, uint64_t k) const {
        fovea_gaze_sample s = blank_gaze(cfg_.device_id);
        s.h.t_host_ns = t;
        s.h.t_device_ns = int64_t(td.t_us) * 1000;
        s.source_seq = k;
        const Screen& sc = cfg_.screen;
        // The report carries one combined gaze point: both eyes get it.
        double x_px = td.gaze_um[0] * 1e-6 / sc.width_m * sc.width_px;
        double y_px = td.gaze_um[1] * 1e-6 / sc.height_m * sc.height_px;
        for (int e = 0; e < 2; ++e) {
            fovea_eye& out = s.eye[e];
            const int32_t* pos = e == FOVEA_EYE_LEFT ? td.left_um : td.right_um;
            bool has_pos = e == FOVEA_EYE_LEFT ? td.has_left : td.has_right;
            if (td.has_gaze) {
                out.x_px = float(x_px), out.y_px = float(y_px);
                out.x_norm = float(x_px / sc.width_px), out.y_norm = float(y_px / sc.height_px);
                out.valid |= FOVEA_EYE_GAZE;
            }
            if (has_pos && (pos[0] || pos[1] || pos[2])) {
                for (int i = 0; i < 3; ++i) out.pos_mm[i] = float(pos[i] / 1000.0);
                out.distance_mm = float(pos[2] / 1000.0);
                out.valid |= FOVEA_EYE_POSITION | FOVEA_EYE_DISTANCE;
            }
        }
        return s;
    }

    DeviceConfig cfg_;
    HidOptions o_;
    HidOpener opener_;
    UsbGate usb_;
    std::unique_ptr<hid::HidDevice> dev_;
    hid::Descriptor desc_;
    bool desc_ok_ = false;
    hid::CapabilitiesReport caps_;
    hid::ConfigurationReport config_;
    hid::StatusReport status_;
    std::string where_;
    std::unique_ptr<DeviceLogWriter> log_; // outlives dev_ (declared before it is reset in close)
};

} // namespace

std::unique_ptr<Adaptor> make_hid(const DeviceConfig& cfg) {
    return std::make_unique<HidTracker>(cfg, parse(cfg), nullptr);
}

std::unique_ptr<Adaptor> make_hid_with(const DeviceConfig& cfg, HidOpener opener) {
    return std::make_unique<HidTracker>(cfg, parse(cfg), std::move(opener));
}

} // namespace fovea

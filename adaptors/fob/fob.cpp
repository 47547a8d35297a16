// Flock of Birds adaptor. Init (VRPN-like, devices.md §1.9): RTS reset pulse
// (tolerated where the line has no modem control, e.g. a pty), B, FBB
// auto-config for more than one unit, group mode, per-bird format and
// hemisphere behind the RS232-to-FBB prefix, scaling, an error-code check
// (O 0A: codes surfaced in status, hardware faults fatal), then stream '@'
// or point 'B' polling. Each record is stamped with the arrival time of its
// first byte; the constant lag is published in capabilities().
#include "fob.h"

#include <algorithm>
#include <cmath>

#include "adaptor_util.h"
#include "fob/codec.h"
#include "recording.h"

namespace fovea {
namespace {

struct FobOptions {
    std::string usb; // hotplug gate "VVVV:PPPP"
    std::string path;
    SerialSettings serial;
    fob::Format format = fob::Format::PosQuat;
    int birds = 1;
    int first_addr = 1;
    bool group = false;
    bool ert = false;
    double scale_in = 36;
    uint8_t hemi[2] = {0x00, 0x00};
    bool stream = true;
    double rate_hz = 100; // nominal measurement rate (point mode: poll rate)
    bool rts_reset = true;
    int rts_ms = 1000, boot_ms = 2000, autoconfig_ms = 600;
    int answer_timeout_ms = 500, timeout_ms = 1000;
    double lag_ms = 7.5;
    bool invert_quaternion = false;
    std::string log;
    std::string config_inline;
};

FobOptions parse(const DeviceConfig& cfg) {
    const toml::table& t = *cfg.table;
    const std::string& f = cfg.source;
    reject_unknown_keys(t, f,
                        {"name", "driver", "path", "baud", "framing", "rtscts", "format",
                         "birds", "first_addr", "group", "ert", "scale_in", "hemisphere", "mode",
                         "rate_hz", "rts_reset", "rts_ms", "boot_ms", "autoconfig_ms",
                         "answer_timeout_ms", "timeout_ms", "lag_ms", "invert_quaternion", "log", "usb"},
                        "a fob [[device]]");
    FobOptions o;
    o.usb = get_usb(t, f);
    o.path = get_or<std::string>(t, f, "path", "");
    if (o.path.empty()) config_fail(f, &t, "path", "fob needs the serial device path");
    o.serial = get_serial(t, f, 38400);
    std::string fmt_name = get_or<std::string>(t, f, "format", "position/quaternion");
    if (!fob::format_from_name(fmt_name, &o.format))
        config_fail(f, t.get("format"), "format",
                    "expected position, angles, matrix, position/angles, position/matrix, "
                    "quaternion or position/quaternion");
    o.birds = get_or<int>(t, f, "birds", 1, 1, fob::kMaxBirds);
    o.ert = get_or<bool>(t, f, "ert", false);
    o.first_addr = get_or<int>(t, f, "first_addr", o.ert ? 2 : 1, 1, fob::kMaxBirds);
    if (o.first_addr + o.birds - 1 > fob::kMaxBirds)
        config_fail(f, t.get("birds"), "birds", "first_addr + birds - 1 must be <= 14");
    o.group = get_or<bool>(t, f, "group", o.birds > 1);
    o.scale_in = get_or<double>(t, f, "scale_in", o.ert ? 144.0 : 36.0);
    if (o.scale_in != 36 && o.scale_in != 72 && o.scale_in != 144)
        config_fail(f, t.get("scale_in"), "scale_in", "expected 36, 72 or 144 (ERT)");
    std::string h = get_or<std::string>(t, f, "hemisphere", "forward");
    static const struct {
        const char* n;
        uint8_t a, s;
    } kHemi[] = {{"forward", 0, 0}, {"aft", 0, 1}, {"upper", 0x0C, 1},
                 {"lower", 0x0C, 0}, {"left", 0x06, 1}, {"right", 0x06, 0}};
    bool ok = false;
    for (auto& x : kHemi)
        if (h == x.n) o.hemi[0] = x.a, o.hemi[1] = x.s, ok = true;
    if (!ok) config_fail(f, t.get("hemisphere"), "hemisphere", "expected forward, aft, upper, lower, left or right");
    std::string m = get_or<std::string>(t, f, "mode", "stream");
    if (m != "stream" && m != "point") config_fail(f, t.get("mode"), "mode", "expected \"stream\" or \"point\"");
    o.stream = m == "stream";
    o.rate_hz = get_or<double>(t, f, "rate_hz", 100.0, 1.0, 200.0);
    o.rts_reset = get_or<bool>(t, f, "rts_reset", true);
    o.rts_ms = get_or<int>(t, f, "rts_ms", 1000, 0, 10000);
    o.boot_ms = get_or<int>(t, f, "boot_ms", 2000, 0, 20000);
    o.autoconfig_ms = get_or<int>(t, f, "autoconfig_ms", 600, 0, 20000);
    o.answer_timeout_ms = get_or<int>(t, f, "answer_timeout_ms", 500, 10, 10000);
    o.timeout_ms = get_or<int>(t, f, "timeout_ms", 1000, 50, 60000);
    o.lag_ms = get_or<double>(t, f, "lag_ms", 7.5, 0.0, 1000.0);
    o.invert_quaternion = get_or<bool>(t, f, "invert_quaternion", false);
    o.log = get_or<std::string>(t, f, "log", "");
    o.config_inline = inline_toml(t);
    return o;
}

// Error codes after which the unit cannot deliver data (devices.md §1.7).
bool fatal_error(uint8_t c) { return (c >= 1 && c <= 5) || c == 7 || c == 8 || c == 9 || c == 16 || c == 29 || c == 30; }

// Z-Y-X (azimuth, elevation, roll) angles to a w,x,y,z quaternion.
void euler_to_quat(double az, double el, double ro, float q[4]) {
    double cz = std::cos(az / 2), sz = std::sin(az / 2), cy = std::cos(el / 2), sy = std::sin(el / 2),
           cx = std::cos(ro / 2), sx = std::sin(ro / 2);
    q[0] = float(cz * cy * cx + sz * sy * sx);
    q[1] = float(cz * cy * sx - sz * sy * cx);
    q[2] = float(cz * sy * cx + sz * cy * sx);
    q[3] = float(sz * cy * cx - cz * sy * sx);
}

// Rotation matrix (row-major m[r][c]) to a w,x,y,z quaternion.
void matrix_to_quat(const double m[3][3], float q[4]) {
    double tr = m[0][0] + m[1][1] + m[2][2], w, x, y, z;
    if (tr > 0) {
        double s = std::sqrt(tr + 1.0) * 2;
        w = 0.25 * s, x = (m[2][1] - m[1][2]) / s, y = (m[0][2] - m[2][0]) / s, z = (m[1][0] - m[0][1]) / s;
    } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
        double s = std::sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2;
        w = (m[2][1] - m[1][2]) / s, x = 0.25 * s, y = (m[0][1] + m[1][0]) / s, z = (m[0][2] + m[2][0]) / s;
    } else if (m[1][1] > m[2][2]) {
        double s = std::sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2;
        w = (m[0][2] - m[2][0]) / s, x = (m[0][1] + m[1][0]) / s, y = 0.25 * s, z = (m[1][2] + m[2][1]) / s;
    } else {
        double s = std::sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2;
        w = (m[1][0] - m[0][1]) / s, x = (m[0][2] + m[2][0]) / s, y = (m[1][2] + m[2][1]) / s, z = 0.25 * s;
    }
    q[0] = float(w), q[1] = float(x), q[2] = float(y), q[3] = float(z);
}

class Fob final : public Adaptor {
public:
    Fob(const DeviceConfig& cfg, FobOptions o) : cfg_(cfg), o_(std::move(o)), usb_(o_.usb) {}

    Capabilities capabilities() const override {
        Capabilities c;
        c.flags = FOVEA_CAP_HEAD_POSE;
        c.roles = {kRoleHead};
        c.nominal_rate_hz = o_.rate_hz;
        c.lag_ns = int64_t(o_.lag_ms * 1e6);
        c.model = fmt::format("Ascension Flock of Birds, {} bird(s), {}{}", o_.birds, fob::format_name(o_.format),
                              o_.ert ? ", ERT" : "");
        if (!model_.empty()) c.model += " [" + model_ + "]";
        return c;
    }

    void open() override {
        close();
        pending_error_ = 0;
        if (log_) log_->event(mono_ns(), "reopen");
        if (!log_) log_ = open_device_log(o_.log, "fob", "serial",
                               {{"baud", std::to_string(o_.serial.baud)},
                                {"format", fob::format_name(o_.format)},
                                {"birds", std::to_string(o_.birds)},
                                {"group", o_.group ? "1" : "0"}},
                               o_.config_inline, false);
        usb_.require();
        std::unique_ptr<ByteStream> s = std::make_unique<SerialPort>(o_.path, o_.serial);
        if (cfg_.wrap_stream) s = cfg_.wrap_stream(std::move(s));
        if (log_) s = std::make_unique<RecordingStream>(std::move(s), *log_);
        io_ = std::move(s);
        if (o_.rts_reset) { // hardware reset; a pty refuses modem lines: go on without
            if (io_->set_rts(true)) {
                sleep_for_ns(int64_t(o_.rts_ms) * 1000000);
                io_->set_rts(false);
                sleep_for_ns(int64_t(o_.boot_ms) * 1000000);
            }
        }
        send({fob::cmd::Point}); // stops a stream left running
        sleep_for_ns(20'000'000);
        io_->flush_input();
        int units = o_.birds + (o_.ert ? 1 : 0);
        if (units > 1) {
            send({fob::cmd::Change, fob::param::AutoConfig, uint8_t(units)});
            sleep_for_ns(int64_t(o_.autoconfig_ms) * 1000000);
        }
        if (o_.group) send({fob::cmd::Change, fob::param::GroupMode, 1});
        for (int b = 0; b < o_.birds; ++b) {
            uint8_t a = uint8_t(o_.first_addr + b);
            bool prefix = o_.group || o_.birds > 1;
            std::vector<uint8_t> c;
            if (prefix) c.push_back(uint8_t(fob::cmd::ToFbb + a));
            c.push_back(uint8_t(o_.format));
            if (prefix) c.push_back(uint8_t(fob::cmd::ToFbb + a));
            c.insert(c.end(), {fob::cmd::Hemisphere, o_.hemi[0], o_.hemi[1]});
            send(c);
        }
        if (o_.scale_in == 72) send({fob::cmd::Change, fob::param::PositionScaling, 1, 0});
        // Model and error code: a dead or absent unit fails here, cleanly.
        uint8_t id[10];
        examine(fob::param::ModelId, id, 10);
        model_.assign(reinterpret_cast<char*>(id), 10);
        while (!model_.empty() && (model_.back() == ' ' || model_.back() == 0)) model_.pop_back();
        uint8_t e = 0;
        examine(fob::param::ErrorCode, &e, 1);
        if (e && fatal_error(e))
            throw DeviceError(fmt::format("fob {}: device error {}: {}", o_.path, e, fob::error_text(e)), e);
        pending_error_ = e;
        if (o_.group) {
            uint8_t st[14];
            examine(fob::param::FlockStatus, st, 14);
            for (int b = 0; b < o_.birds; ++b) {
                uint8_t s = st[o_.first_addr + b - 1];
                if (!(s & 0x80) || !(s & 0x20))
                    throw DeviceError(fmt::format("fob {}: bird {} not accessible or has no receiver (status 0x{:02x})",
                                                  o_.path, o_.first_addr + b, s));
            }
        }
        if (o_.stream) send({fob::cmd::Stream});
    }

    void run(SampleSink& sink, const std::atomic<bool>& stop) override {
        if (!io_) throw DeviceError("fob: run() before open()");
        fob::Decoder dec(fob::Layout{o_.format, o_.group, false}, fob::kMaxBirds);
        if (pending_error_)
            sink.status(FOVEA_DEV_STREAMING, pending_error_,
                        fmt::format("device error {}: {}", pending_error_, fob::error_text(pending_error_)));
        else
            sink.status(FOVEA_DEV_STREAMING, 0, o_.stream ? "streaming" : "point mode");
        uint8_t buf[1024];
        int64_t last = mono_ns();
        const int64_t poll = int64_t(1e9 / o_.rate_hz);
        int64_t next_poll = last;
        while (!stop.load(std::memory_order_relaxed)) {
            int64_t now = mono_ns();
            if (!o_.stream && now >= next_poll) {
                send({fob::cmd::Point});
                next_poll = now + poll;
            }
            int64_t t = 0;
            int wait = o_.stream ? 50 : int(std::clamp<int64_t>((next_poll - now) / 1000000, 1, 50));
            size_t n = io_->read(buf, wait, &t);
            if (n) {
                dec.feed({buf, n}, t, [&](const fob::Record& r) {
                    fovea_head_pose p = to_pose(r);
                    sink.head_pose(p);
                    last = r.t_ns;
                });
            }
            usb_.check();
            if (stop.load(std::memory_order_relaxed)) break; // silence after a stop is no loss
            if ((n ? t : mono_ns()) - last > int64_t(o_.timeout_ms) * 1000000)
                throw DeviceError(fmt::format("fob {}: no record for {} ms", o_.path, o_.timeout_ms), ETIMEDOUT);
        }
        try {
            send({fob::cmd::Point, fob::cmd::Sleep}); // stop streaming, transmitter off (VRPN)
        } catch (const DeviceError&) {
        }
    }

    // The raw log stays open across reconnects: one file per adaptor lifetime.
    void close() noexcept override { io_.reset(); }

private:
    void send(std::initializer_list<uint8_t> b) { io_->write(std::span(b.begin(), b.size())); }
    void send(const std::vector<uint8_t>& b) { io_->write(b); }

    void examine(uint8_t param, uint8_t* out, size_t len) {
        io_->flush_input();
        if (o_.group && o_.birds > 0) send({uint8_t(fob::cmd::ToFbb + o_.first_addr), fob::cmd::Examine, param});
        else send({fob::cmd::Examine, param});
        size_t got = 0;
        int64_t deadline = mono_ns() + int64_t(o_.answer_timeout_ms) * 1000000;
        while (got < len) {
            int64_t left = (deadline - mono_ns()) / 1000000;
            if (left <= 0)
                throw DeviceError(fmt::format("fob {}: no answer to EXAMINE VALUE {} ({} of {} bytes)", o_.path, param,
                                              got, len), ETIMEDOUT);
            got += io_->read({out + got, len - got}, int(left), nullptr);
        }
    }

    fovea_head_pose to_pose(const fob::Record& r) const {
        fovea_head_pose p = blank_pose(cfg_.device_id);
        p.h.t_host_ns = r.t_ns; // first byte of the record (VRPN's convention)
        p.sensor = o_.group ? r.addr : uint32_t(o_.first_addr);
        int k = 0;
        if (fob::has_position(o_.format)) {
            for (int i = 0; i < 3; ++i) p.position_m[i] = float(fob::to_inches(r.w[i], o_.scale_in) * 0.0254);
            p.h.flags |= FOVEA_POSE_POSITION;
            k = 3;
        } else {
            p.position_m[0] = p.position_m[1] = p.position_m[2] = NAN;
        }
        constexpr double kRad = 3.14159265358979323846 / 180.0;
        switch (o_.format) {
        case fob::Format::Quaternion:
        case fob::Format::PosQuat:
            for (int i = 0; i < 4; ++i) p.orientation[i] = float(fob::to_unit(r.w[k + i]));
            break;
        case fob::Format::Angles:
        case fob::Format::PosAngles:
            euler_to_quat(fob::to_degrees(r.w[k]) * kRad, fob::to_degrees(r.w[k + 1]) * kRad,
                          fob::to_degrees(r.w[k + 2]) * kRad, p.orientation);
            break;
        case fob::Format::Matrix:
        case fob::Format::PosMatrix: {
            double m[3][3];
            for (int c = 0; c < 3; ++c)
                for (int rr = 0; rr < 3; ++rr) m[rr][c] = fob::to_unit(r.w[k + 3 * c + rr]);
            matrix_to_quat(m, p.orientation);
            break;
        }
        default:
            for (float& q : p.orientation) q = NAN;
            return p;
        }
        if (o_.invert_quaternion)
            for (int i = 1; i < 4; ++i) p.orientation[i] = -p.orientation[i];
        p.h.flags |= FOVEA_POSE_ORIENTATION;
        return p;
    }

    DeviceConfig cfg_;
    FobOptions o_;
    std::string model_;
    uint8_t pending_error_ = 0;
    UsbGate usb_;
    std::unique_ptr<DeviceLogWriter> log_;
    std::unique_ptr<ByteStream> io_;
};

} // namespace

std::unique_ptr<Adaptor> make_fob(const DeviceConfig& cfg) { return std::make_unique<Fob>(cfg, parse(cfg)); }

} // namespace fovea

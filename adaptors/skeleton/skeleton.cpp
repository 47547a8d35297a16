// Skeleton adaptor: the transport (termios serial through SerialPort, raw log
// and replay hooks) and the state machine:
//   open: line up -> "S\n" -> "OK" within timeout_ms (else DeviceError, retried)
//   run:  bytes -> codec -> gaze samples; silence past timeout_ms -> DeviceError
//   close: "X\n" (best effort) and the line down.
// The daemon's device loop (adaptors/common/device_loop.*) does the retrying.
#include "skeleton/skeleton.h"

#include <array>

#include <fmt/format.h>

#include "adaptor_util.h"
#include "recording.h"
#include "skeleton/codec.h"

namespace fovea {
namespace {

struct Options {
    std::string path;
    SerialSettings serial;
    double rate_hz = 250;
    int timeout_ms = 500;
    std::string log;
    std::string config_inline;
};

// Every key is checked here, once, with file/line/key in the error.
Options parse(const DeviceConfig& cfg) {
    const toml::table& t = *cfg.table;
    const std::string& f = cfg.source;
    reject_unknown_keys(t, f, {"name", "driver", "path", "baud", "framing", "rtscts", "rate_hz", "timeout_ms", "log"},
                        "a skeleton [[device]]");
    Options o;
    o.path = get_or<std::string>(t, f, "path", "");
    if (o.path.empty()) config_fail(f, &t, "path", "skeleton needs the serial device path");
    o.serial = get_serial(t, f, 115200);
    o.rate_hz = get_or<double>(t, f, "rate_hz", 250.0, 1.0, 2000.0);
    o.timeout_ms = get_or<int>(t, f, "timeout_ms", 500, 50, 60000);
    o.log = get_or<std::string>(t, f, "log", "");
    o.config_inline = inline_toml(t);
    return o;
}

class Skeleton final : public Adaptor {
public:
    Skeleton(const DeviceConfig& cfg, Options o) : cfg_(cfg), o_(std::move(o)) {}
    ~Skeleton() override { close(); }

    Capabilities capabilities() const override {
        Capabilities c;
        c.roles = {kRoleEye};
        c.flags = FOVEA_CAP_GAZE | FOVEA_CAP_PUPIL | FOVEA_CAP_DEVICE_TIME;
        c.nominal_rate_hz = o_.rate_hz;
        c.model = "skeleton ASCII tracker";
        return c;
    }

    void open() override {
        close();
        if (!log_) log_ = open_device_log(o_.log, "skeleton", "serial", {{"baud", std::to_string(o_.serial.baud)}},
                                          o_.config_inline, true);
        std::unique_ptr<ByteStream> s = std::make_unique<SerialPort>(o_.path, o_.serial);
        if (cfg_.wrap_stream) s = cfg_.wrap_stream(std::move(s)); // fovea-sim replay re-stamps bytes
        if (log_) s = std::make_unique<RecordingStream>(std::move(s), *log_);
        io_ = std::move(s);
        io_->flush_input();
        send("S\n");
        dec_ = skeleton::Decoder{};
        pending_n_ = 0;
        const int64_t deadline = mono_ns() + int64_t(o_.timeout_ms) * 1'000'000;
        uint8_t buf[256];
        while (!dec_.saw_ok()) {
            if (mono_ns() > deadline)
                throw DeviceError(fmt::format("{}: no OK to the start command within {} ms", o_.path, o_.timeout_ms),
                                  ETIMEDOUT);
            int64_t t = 0;
            size_t n = io_->read(buf, 50, &t);
            // Samples before the OK are from a previous session: dropped.
            // Those after it in the same read are this session's first: kept
            // for run() (a 256-byte read holds at most 25 ten-byte lines).
            dec_.feed({buf, n}, [&](const skeleton::Sample& in) {
                if (dec_.saw_ok() && pending_n_ < pending_.size()) pending_[pending_n_++] = in;
            });
            pending_t_ = t;
        }
    }

    void run(SampleSink& sink, const std::atomic<bool>& stop) override {
        if (!io_) throw DeviceError("skeleton: run() before open()");
        uint8_t buf[1024];
        int64_t last = mono_ns();
        uint64_t k = 0;
        // open() saw the OK: the device streams. STREAMING is what marks the
        // device's streams active (DeviceRunner); every driver reports it.
        sink.status(FOVEA_DEV_STREAMING, 0, "streaming");
        for (size_t i = 0; i < pending_n_; ++i) publish(sink, pending_[i], pending_t_, k++);
        pending_n_ = 0;
        while (!stop.load(std::memory_order_relaxed)) {
            int64_t t = 0;
            size_t n = io_->read(buf, 50, &t);
            const int64_t now = n ? t : mono_ns();
            dec_.feed({buf, n}, [&](const skeleton::Sample& in) {
                last = now;
                publish(sink, in, now, k++);
            });
            if (stop.load(std::memory_order_relaxed)) break; // never judge silence after a stop
            if (now - last > int64_t(o_.timeout_ms) * 1'000'000)
                throw DeviceError(fmt::format("{}: no gaze line for {} ms ({} bad lines)", o_.path, o_.timeout_ms,
                                              dec_.bad()),
                                  ETIMEDOUT);
        }
    }

    void close() noexcept override {
        if (!io_) return;
        try {
            send("X\n");
        } catch (const std::exception&) { // the line is already gone: nothing to stop
        }
        io_.reset();
    }

private:
    // One decoded line as a sample; now is the read's CLOCK_MONOTONIC stamp.
    void publish(SampleSink& sink, const skeleton::Sample& in, int64_t now, uint64_t k) {
        fovea_gaze_sample s = blank_gaze(cfg_.device_id);
        s.h.t_host_ns = now;
        s.h.t_device_ns = in.device_us * 1000;
        s.source_seq = k;
        fovea_eye& e = s.eye[FOVEA_EYE_RIGHT]; // a monocular device
        e.x_px = float(in.x_px);
        e.y_px = float(in.y_px);
        e.x_norm = float(in.x_px / cfg_.screen.width_px);
        e.y_norm = float(in.y_px / cfg_.screen.height_px);
        e.pupil_mm = float(in.pupil_mm);
        e.valid = FOVEA_EYE_GAZE | FOVEA_EYE_PUPIL;
        sink.gaze(s);
    }
    void send(std::string_view cmd) { io_->write({reinterpret_cast<const uint8_t*>(cmd.data()), cmd.size()}); }

    DeviceConfig cfg_;
    Options o_;
    std::unique_ptr<DeviceLogWriter> log_;
    std::unique_ptr<ByteStream> io_;
    skeleton::Decoder dec_;
    std::array<skeleton::Sample, 32> pending_{}; // after the OK, read by open()
    size_t pending_n_ = 0;
    int64_t pending_t_ = 0;
};

} // namespace

std::unique_ptr<Adaptor> make_skeleton(const DeviceConfig& cfg) { return std::make_unique<Skeleton>(cfg, parse(cfg)); }

} // namespace fovea

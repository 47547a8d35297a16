// Serial seat adaptor: the transport (SerialPort, raw log and replay hooks)
// and the state machine:
//   open:  line up -> the start string (axes at neutral)
//   run:   every tick the setpoint as the output string; feedback frames,
//          if configured, give the measured attitude and status, one
//          seat.state each; without feedback one seat.state per tick with
//          NaN measurements; no feedback for feedback_timeout_ms ->
//          FOVEA_SEAT_COMM_LOSS (the seat keeps being commanded)
//   close: one frame at neutral, then the stop string (best effort).
// A pty or line that hangs up is a DeviceError: the device loop retries.
#include "serial/seat_serial.h"

#include <array>

#include <fmt/format.h>

#include "adaptor_util.h"
#include "common/seat_axes.h"
#include "recording.h"
#include "serial/codec.h"

namespace fovea {
namespace {

using seat_serial::Encoding;
using seat_serial::Token;

struct Options {
    std::string path;
    SerialSettings serial;
    std::array<AxisSpec, 2> axes;
    double rate_hz = 100;
    std::vector<Token> output, start, stop, feedback;
    Encoding enc;
    int feedback_timeout_ms = 200;
    std::string log, config_inline;
};

std::vector<Token> get_template(const toml::table& t, const std::string& f, const char* key, const char* fallback,
                                bool feedback) {
    const std::string s = get_or<std::string>(t, f, key, fallback);
    std::vector<Token> out;
    if (s.empty()) return out;
    std::string err;
    if (!seat_serial::compile(s, out, &err, feedback)) config_fail(f, t.get(key), key, err);
    return out;
}

Options parse(const DeviceConfig& cfg) {
    const toml::table& t = *cfg.table;
    const std::string& f = cfg.source;
    reject_unknown_keys(t, f,
                        {"name", "driver", "path", "baud", "framing", "rtscts", "rate_hz", "pitch", "roll", "output",
                         "start", "stop", "bits", "format", "scale_min_deg", "scale_max_deg", "feedback",
                         "feedback_timeout_ms", "log"},
                        "a seat_serial [[device]]");
    Options o;
    o.path = get_or<std::string>(t, f, "path", "");
    if (o.path.empty()) config_fail(f, &t, "path", "seat_serial needs the serial device path");
    o.serial = get_serial(t, f, 115200);
    o.axes = seat::parse_axes(t, f);
    o.rate_hz = get_or<double>(t, f, "rate_hz", 100.0, 1.0, 1000.0);
    o.enc.scale.bits = get_or<int>(t, f, "bits", 16, 8, 16);
    o.enc.scale.lo_deg = get_or<double>(t, f, "scale_min_deg", -60.0, -360.0, 360.0);
    o.enc.scale.hi_deg = get_or<double>(t, f, "scale_max_deg", 60.0, -360.0, 360.0);
    if (!(o.enc.scale.lo_deg < o.enc.scale.hi_deg))
        config_fail(f, t.get("scale_max_deg"), "scale_max_deg", "must be greater than scale_min_deg");
    for (int i = 0; i < 2; ++i)
        if (o.axes[i].min < o.enc.scale.lo_deg || o.axes[i].max > o.enc.scale.hi_deg)
            config_fail(f, t.get(o.axes[i].name), o.axes[i].name,
                        "the axis limits must lie inside [scale_min_deg, scale_max_deg] (the wire cannot carry them)");
    const std::string fmt_s = get_or<std::string>(t, f, "format", "binary");
    if (!seat_serial::parse_format(fmt_s, o.enc.format))
        config_fail(f, t.get("format"), "format", "expected \"binary\", \"decimal\" or \"hex\"");
    o.output = get_template(t, f, "output", "<255><255>F1<Axis1a>2<Axis2a>!", false);
    if (o.output.empty()) config_fail(f, t.get("output"), "output", "the output string must not be empty");
    if (!seat_serial::has_axis(o.output, 0) || !seat_serial::has_axis(o.output, 1))
        config_fail(f, t.get("output"), "output", "needs <Axis1a> (pitch) and <Axis2a> (roll)");
    o.start = get_template(t, f, "start", "<255><255>S", false);
    o.stop = get_template(t, f, "stop", "<255><255>E", false);
    o.feedback = get_template(t, f, "feedback", "", true);
    if (!o.feedback.empty() && o.enc.format == seat_serial::Format::Decimal &&
        o.feedback.back().kind != Token::Literal)
        config_fail(f, t.get("feedback"), "feedback", "in decimal a feedback string must end with a literal (a terminator)");
    o.feedback_timeout_ms = get_or<int>(t, f, "feedback_timeout_ms", 200, 10, 60000);
    o.log = get_or<std::string>(t, f, "log", "");
    o.config_inline = inline_toml(t);
    return o;
}

uint32_t seat_flags(uint8_t status) {
    uint32_t fl = 0;
    if (status & seat_serial::kStatusEnabled) fl |= FOVEA_SEAT_ENABLED;
    if (status & seat_serial::kStatusHomed) fl |= FOVEA_SEAT_HOMED;
    if (status & seat_serial::kStatusFault) fl |= FOVEA_SEAT_FAULT;
    if (status & seat_serial::kStatusLimit) fl |= FOVEA_SEAT_LIMIT;
    if (status & seat_serial::kStatusEstop) fl |= FOVEA_SEAT_ESTOP;
    return fl;
}

class SeatSerial final : public Adaptor {
public:
    SeatSerial(const DeviceConfig& cfg, Options o)
        : cfg_(cfg), o_(std::move(o)), buf_(seat_serial::max_length(o_.output, o_.enc) +
                                            seat_serial::max_length(o_.start, o_.enc) +
                                            seat_serial::max_length(o_.stop, o_.enc) + 8) {}
    ~SeatSerial() override { close(); }

    Capabilities capabilities() const override {
        return seat::seat_capabilities(o_.axes, o_.rate_hz,
                                       fmt::format("serial seat ({}-bit {}{})", o_.enc.scale.bits,
                                                   o_.enc.format == seat_serial::Format::Binary ? "binary"
                                                   : o_.enc.format == seat_serial::Format::Hex  ? "hex"
                                                                                                : "decimal",
                                                   o_.feedback.empty() ? ", no feedback" : ", feedback"));
    }

    void open() override {
        close();
        if (!log_) log_ = open_device_log(o_.log, "seat_serial", "serial", {{"baud", std::to_string(o_.serial.baud)}},
                                          o_.config_inline, false);
        std::unique_ptr<ByteStream> s = std::make_unique<SerialPort>(o_.path, o_.serial);
        if (cfg_.wrap_stream) s = cfg_.wrap_stream(std::move(s));
        if (log_) s = std::make_unique<RecordingStream>(std::move(s), *log_);
        io_ = std::move(s);
        io_->flush_input();
        sp_ = seat::Setpoint(o_.axes); // a reopen starts from neutral: the daemon shapes from there
        if (!o_.start.empty()) send(o_.start);
    }

    void run(SampleSink& sink, const std::atomic<bool>& stop) override {
        if (!io_) throw DeviceError("seat_serial: run() before open()");
        sink.status(FOVEA_DEV_STREAMING, 0, "streaming");
        seat_serial::Decoder dec(o_.feedback, o_.enc);
        const int64_t period = int64_t(1e9 / o_.rate_hz);
        int64_t next = mono_ns(), last_fb = next, last_tick = next;
        double meas[2] = {NAN, NAN};
        uint32_t dev_flags = 0, fault = 0;
        seat::RateEstimator rates;
        DeviceCommand cmd;
        uint8_t in[512];
        while (!stop.load(std::memory_order_relaxed)) {
            int64_t now = mono_ns();
            if (now >= next) {
                while (sink.next_command(cmd)) sp_.apply(cmd, meas[0], meas[1]);
                sp_.tick(double(now - last_tick) * 1e-9);
                last_tick = now;
                send(o_.output);
                next += period;
                if (now - next > 100'000'000) next = now + period; // stalled: do not burst
                const bool lost = !o_.feedback.empty() && now - last_fb > int64_t(o_.feedback_timeout_ms) * 1'000'000;
                if (lost) {
                    const double none[2] = {NAN, NAN}; // what the seat does now is unknown
                    publish(sink, now, none, seat::RateEstimator{}, FOVEA_SEAT_COMM_LOSS, fault);
                } else if (o_.feedback.empty()) {
                    publish(sink, now, meas, rates, 0, 0);
                }
            }
            const int wait = int(std::clamp<int64_t>((next - mono_ns()) / 1'000'000, 0, 50));
            int64_t t = 0;
            const size_t n = io_->read(in, wait, &t);
            if (n == 0 || o_.feedback.empty()) continue;
            dec.feed({in, n}, [&](const seat_serial::Frame& fr) {
                meas[0] = fr.axis[0], meas[1] = fr.axis[1];
                dev_flags = seat_flags(fr.status), fault = fr.fault;
                rates.update(t, meas[0], meas[1]);
                last_fb = t;
                publish(sink, t, meas, rates, dev_flags, fault);
            });
        }
    }

    void close() noexcept override {
        if (!io_) return;
        try {
            sp_ = seat::Setpoint(o_.axes);
            send(o_.output); // neutral
            if (!o_.stop.empty()) send(o_.stop);
        } catch (const std::exception&) { // the line is already gone
        }
        io_.reset();
    }

private:
    void publish(SampleSink& sink, int64_t t, const double meas[2], const seat::RateEstimator& r, uint32_t flags,
                 uint32_t fault) {
        fovea_seat_state s = seat::blank_state(cfg_.device_id);
        s.h.t_host_ns = t;
        s.pitch_deg = float(meas[0]), s.roll_deg = float(meas[1]);
        s.pitch_rate_dps = float(r.pitch_rate()), s.roll_rate_dps = float(r.roll_rate());
        s.flags = flags | (r.moving() ? FOVEA_SEAT_MOVING : 0);
        s.fault_code = fault;
        sp_.fill(s);
        sink.publish(0, &s);
    }
    void send(const std::vector<Token>& tpl) {
        seat_serial::Frame fr;
        fr.axis[0] = sp_.pitch(), fr.axis[1] = sp_.roll();
        const size_t n = seat_serial::encode(tpl, o_.enc, fr, buf_);
        io_->write({buf_.data(), n});
    }

    DeviceConfig cfg_;
    Options o_;
    std::vector<uint8_t> buf_; // sized once: no allocation per tick
    std::unique_ptr<DeviceLogWriter> log_;
    std::unique_ptr<ByteStream> io_;
    seat::Setpoint sp_{o_.axes};
};

} // namespace

std::unique_ptr<Adaptor> make_seat_serial(const DeviceConfig& cfg) {
    return std::make_unique<SeatSerial>(cfg, parse(cfg));
}

} // namespace fovea

// SMI iView X adaptor. open(): bind the data port (5555), ET_PNG handshake
// (reply required within ping_timeout_ms), then an explicit ET_FRM (the
// default layout differs by model, devices.md §3.4) and ET_STR [rate].
// run(): ET_SPL lines become gaze samples (device µs time kept);
// calibration/validation messages go to the sink as device messages, and
// text commands from the daemon (ET_CAL 9, ET_ACC, ET_VLS, ...) are sent from here.
// Silence past timeout_ms throws DeviceError; stop sends ET_EST.
#include "smi.h"

#include <algorithm>
#include <cmath>

#include "adaptor_util.h"
#include "recording.h"
#include "smi/codec.h"
#include "udp_link.h"

namespace fovea {
namespace {

struct SmiOptions {
    std::string host = "127.0.0.1";
    uint16_t command_port = 4444, data_port = 5555;
    std::string local_host = "0.0.0.0";
    std::string format_text = "%ET %TU %SX %SY %DX %DY";
    smi::Format format;
    int rate_hz = 0; // ET_STR argument; 0 = none (tracker's own rate)
    double nominal_rate_hz = 60;
    int ping_timeout_ms = 1000, timeout_ms = 1000;
    std::string log;
    std::string config_inline;
};

SmiOptions parse(const DeviceConfig& cfg) {
    const toml::table& t = *cfg.table;
    const std::string& f = cfg.source;
    reject_unknown_keys(t, f,
                        {"name", "driver", "host", "command_port", "data_port", "local_host",
                         "format", "rate_hz", "nominal_rate_hz", "ping_timeout_ms", "timeout_ms", "log"},
                        "an smi [[device]]");
    SmiOptions o;
    o.host = get_or<std::string>(t, f, "host", o.host);
    o.command_port = get_or<uint16_t>(t, f, "command_port", 4444, 1, 65535);
    o.data_port = get_or<uint16_t>(t, f, "data_port", 5555, 1, 65535);
    o.local_host = get_or<std::string>(t, f, "local_host", o.local_host);
    o.format_text = get_or<std::string>(t, f, "format", o.format_text);
    std::string err;
    if (!smi::parse_format(o.format_text, o.format, &err)) config_fail(f, t.get("format"), "format", err);
    if (!o.format.has(smi::Tok::SX) || !o.format.has(smi::Tok::SY))
        config_fail(f, t.get("format") ? t.get("format") : &t, "format", "needs %SX and %SY (gaze)");
    o.rate_hz = get_or<int>(t, f, "rate_hz", 0, 0, 2000);
    o.nominal_rate_hz = get_or<double>(t, f, "nominal_rate_hz", o.rate_hz ? double(o.rate_hz) : 60.0, 1.0, 2000.0);
    o.ping_timeout_ms = get_or<int>(t, f, "ping_timeout_ms", 1000, 10, 30000);
    o.timeout_ms = get_or<int>(t, f, "timeout_ms", 1000, 50, 60000);
    o.log = get_or<std::string>(t, f, "log", "");
    o.config_inline = inline_toml(t);
    return o;
}

class Smi final : public Adaptor {
public:
    Smi(const DeviceConfig& cfg, SmiOptions o) : cfg_(cfg), o_(std::move(o)) {}

    Capabilities capabilities() const override {
        Capabilities c;
        c.flags = FOVEA_CAP_GAZE | FOVEA_CAP_BINOCULAR | FOVEA_CAP_DEVICE_TIME | FOVEA_CAP_CALIBRATION;
        c.roles = {kRoleEye};
        c.text_commands = true; // its calibration dialogue, passed through
        if (o_.format.has(smi::Tok::PD)) c.flags |= FOVEA_CAP_PUPIL;
        if (o_.format.has(smi::Tok::EX)) c.flags |= FOVEA_CAP_EYE_POSITION;
        if (o_.format.has(smi::Tok::EZ)) c.flags |= FOVEA_CAP_EYE_DISTANCE;
        if (o_.format.has(smi::Tok::PX) || o_.format.has(smi::Tok::DX)) c.flags |= FOVEA_CAP_RAW_MEASURE;
        c.nominal_rate_hz = o_.nominal_rate_hz;
        c.model = "SMI iView X (UDP " + std::to_string(o_.command_port) + "/" + std::to_string(o_.data_port) + ")";
        return c;
    }

    void open() override {
        close();
        if (log_) log_->event(mono_ns(), "reopen");
        if (!log_) log_ = open_device_log(o_.log, "smi", "udp",
                               {{"command_port", std::to_string(o_.command_port)},
                                {"data_port", std::to_string(o_.data_port)}},
                               o_.config_inline, true);
        std::unique_ptr<DatagramLink> l =
            std::make_unique<UdpLink>(o_.local_host, o_.data_port, o_.host, o_.command_port);
        if (log_) l = std::make_unique<RecordingLink>(std::move(l), *log_);
        io_ = std::move(l);
        // UDP may lose the ping or its answer: ask again every 250 ms.
        int64_t deadline = mono_ns() + int64_t(o_.ping_timeout_ms) * 1000000, next_ping = 0;
        char buf[2048];
        for (;;) {
            if (mono_ns() >= next_ping) send("ET_PNG"), next_ping = mono_ns() + 250'000'000;
            int64_t left = std::min((deadline - mono_ns()) / 1000000, (next_ping - mono_ns()) / 1000000 + 1);
            if (mono_ns() >= deadline) left = 0;
            if (left <= 0)
                throw DeviceError(fmt::format("smi {}:{}: no ET_PNG reply within {} ms", o_.host, o_.command_port,
                                              o_.ping_timeout_ms), ETIMEDOUT);
            size_t n = io_->recv({reinterpret_cast<uint8_t*>(buf), sizeof buf}, int(left), nullptr);
            smi::Message m;
            if (n && smi::split_message({buf, n}, m) && (m.cmd == "ET_PNG" || m.cmd == "et_png")) break;
        }
        send("ET_FRM \"" + smi::format_text(o_.format) + "\"");
        send(o_.rate_hz ? fmt::format("ET_STR {}", o_.rate_hz) : std::string("ET_STR"));
    }

    void run(SampleSink& sink, const std::atomic<bool>& stop) override {
        if (!io_) throw DeviceError("smi: run() before open()");
        char buf[65536];
        int64_t last = mono_ns();
        bool streaming = false;
        uint64_t bad = 0;
        DeviceCommand cmd;
        while (!stop.load(std::memory_order_relaxed)) {
            while (sink.next_command(cmd))
                if (cmd.op == DeviceCommand::Text) send(cmd.text);
            int64_t t = 0;
            size_t n = io_->recv({reinterpret_cast<uint8_t*>(buf), sizeof buf}, 50, &t);
            int64_t now = n ? t : mono_ns();
            if (n) {
                last = now;
                std::string_view d(buf, n);
                size_t i = 0;
                while (i < d.size()) { // a datagram may hold several lines
                    size_t j = d.find('\n', i);
                    if (j == std::string_view::npos) j = d.size();
                    std::string_view line = smi::trim(d.substr(i, j - i));
                    i = j + 1;
                    if (line.empty()) continue;
                    smi::Sample s;
                    if (line.rfind("ET_SPL", 0) == 0) {
                        if (!smi::parse_sample(line, o_.format, s, nullptr)) {
                            ++bad;
                            continue;
                        }
                        if (!streaming) sink.status(FOVEA_DEV_STREAMING, 0, "streaming");
                        streaming = true;
                        fovea_gaze_sample g = to_sample(s, t);
                        sink.gaze(g);
                    } else {
                        sink.device_message(line); // ET_CAL, ET_PNT, ET_CHG, ET_FIN, ET_VLS ...
                    }
                }
            }
            if (now - last > int64_t(o_.timeout_ms) * 1000000)
                throw DeviceError(fmt::format("smi {}: no datagram for {} ms", o_.host, o_.timeout_ms), ETIMEDOUT);
        }
        try {
            send("ET_EST");
        } catch (const DeviceError&) {
        }
    }

    // The raw log stays open across reconnects: one file per adaptor lifetime.
    void close() noexcept override { io_.reset(); }

private:
    void send(const std::string& line) {
        std::string l = line + "\n";
        io_->send({reinterpret_cast<const uint8_t*>(l.data()), l.size()});
    }

    fovea_gaze_sample to_sample(const smi::Sample& s, int64_t t_host) {
        fovea_gaze_sample g = blank_gaze(cfg_.device_id);
        g.h.t_host_ns = t_host;
        g.h.t_device_ns = (s.has_tu || s.has_ts) ? s.t_us * 1000 : FOVEA_TIME_NONE;
        g.source_seq = seq_++;
        const Screen& sc = cfg_.screen;
        for (int e = 0; e < 2; ++e) {
            bool present = s.eye == 'b' || (e == FOVEA_EYE_LEFT ? s.eye == 'l' : s.eye == 'r');
            if (!present) continue;
            const double* v = e == FOVEA_EYE_LEFT ? s.left : s.right;
            fovea_eye& out = g.eye[e];
            double x = v[int(smi::Tok::SX)], y = v[int(smi::Tok::SY)];
            // iView X reports 0 0 when the eye is lost.
            if (x == 0 && y == 0) {
                out.valid = FOVEA_EYE_BLINK;
                continue;
            }
            out.x_px = float(x), out.y_px = float(y);
            out.x_norm = float(x / sc.width_px), out.y_norm = float(y / sc.height_px);
            out.valid = FOVEA_EYE_GAZE;
            if (o_.format.has(smi::Tok::PD)) out.pupil_mm = float(v[int(smi::Tok::PD)]), out.valid |= FOVEA_EYE_PUPIL;
            if (o_.format.has(smi::Tok::EX) && o_.format.has(smi::Tok::EY) && o_.format.has(smi::Tok::EZ)) {
                out.pos_mm[0] = float(v[int(smi::Tok::EX)]);
                out.pos_mm[1] = float(v[int(smi::Tok::EY)]);
                out.pos_mm[2] = float(v[int(smi::Tok::EZ)]);
                out.valid |= FOVEA_EYE_POSITION;
            }
            if (o_.format.has(smi::Tok::EZ)) out.distance_mm = float(v[int(smi::Tok::EZ)]), out.valid |= FOVEA_EYE_DISTANCE;
            if (o_.format.has(smi::Tok::PX) && o_.format.has(smi::Tok::PY)) {
                out.raw[0] = float(v[int(smi::Tok::PX)]), out.raw[1] = float(v[int(smi::Tok::PY)]);
                out.valid |= FOVEA_EYE_RAW;
            }
        }
        return g;
    }

    DeviceConfig cfg_;
    SmiOptions o_;
    std::unique_ptr<DeviceLogWriter> log_;
    std::unique_ptr<DatagramLink> io_;
    uint64_t seq_ = 0;
};

} // namespace

std::unique_ptr<Adaptor> make_smi(const DeviceConfig& cfg) { return std::make_unique<Smi>(cfg, parse(cfg)); }

} // namespace fovea

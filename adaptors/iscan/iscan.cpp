// ISCAN adaptor: termios serial at 115200 8N1, optional start/stop bytes
// (0x80/0x81 or 0x84/0x88, devices.md §2.2), the configured word list mapped
// onto fovea_gaze_sample. State machine: open -> start byte -> hunting ->
// locked (codec) -> stop byte; silence or bytes-without-records past the
// timeout throw DeviceError so the daemon retries with backoff.
#include "iscan.h"

#include <algorithm>
#include <cmath>

#include "adaptor_util.h"
#include "iscan/codec.h"
#include "recording.h"

namespace fovea {
namespace {

struct IscanOptions {
    std::string usb; // hotplug gate "VVVV:PPPP"
    std::string path;
    SerialSettings serial;
    std::vector<std::string> words;
    int start_byte = 0x80, stop_byte = 0x81; // -1 = none
    double rate_hz = 120;
    int timeout_ms = 1000;
    bool timing_sync = true;
    bool first_eye_left = false; // unsuffixed words belong to this eye
    double scale_x = 1, scale_y = 1, offset_x = 0, offset_y = 0; // POR units -> px
    double pupil_scale = 1; // pupil_d word -> mm (1 = device units)
    std::string log;
    std::string config_inline;
};

IscanOptions parse(const DeviceConfig& cfg) {
    const toml::table& t = *cfg.table;
    const std::string& f = cfg.source;
    reject_unknown_keys(t, f,
                        {"name", "driver", "path", "baud", "framing", "rtscts", "words",
                         "start_byte", "stop_byte", "rate_hz", "timeout_ms", "timing_sync",
                         "first_eye", "por_scale", "por_offset", "pupil_scale", "log", "usb"},
                        "an iscan [[device]]");
    IscanOptions o;
    o.usb = get_usb(t, f);
    o.path = get_or<std::string>(t, f, "path", "");
    if (o.path.empty()) config_fail(f, &t, "path", "iscan needs the serial device path");
    o.serial = get_serial(t, f, 115200);
    o.words = get_strings(t, f, "words");
    if (o.words.empty())
        config_fail(f, t.get("words") ? t.get("words") : &t, "words",
                    "iscan needs the word list configured in DQW, e.g. [\"por_h\", \"por_v\"]");
    if (o.words.size() > iscan::kMaxWords) config_fail(f, t.get("words"), "words", "at most 32 words");
    o.start_byte = get_or<int>(t, f, "start_byte", 0x80, -1, 255);
    o.stop_byte = get_or<int>(t, f, "stop_byte", 0x81, -1, 255);
    o.rate_hz = get_or<double>(t, f, "rate_hz", 120.0, 1.0, 2000.0);
    o.timeout_ms = get_or<int>(t, f, "timeout_ms", 1000, 50, 60000);
    o.timing_sync = get_or<bool>(t, f, "timing_sync", true);
    std::string fe = get_or<std::string>(t, f, "first_eye", "right");
    if (fe != "left" && fe != "right") config_fail(f, t.get("first_eye"), "first_eye", "expected \"left\" or \"right\"");
    o.first_eye_left = fe == "left";
    for (const char* k : {"por_scale", "por_offset"}) {
        if (const toml::node* n = t.get(k)) {
            const toml::array* a = n->as_array();
            if (!a || a->size() != 2) config_fail(f, n, k, "expected [x, y]");
            double x = finite_number(f, &(*a)[0], k), y = finite_number(f, &(*a)[1], k);
            if (std::string(k) == "por_scale") o.scale_x = x, o.scale_y = y;
            else o.offset_x = x, o.offset_y = y;
        }
    }
    o.pupil_scale = get_or<double>(t, f, "pupil_scale", 1.0, 1e-6, 1e6);
    o.log = get_or<std::string>(t, f, "log", "");
    o.config_inline = inline_toml(t);
    return o;
}

// Where each named word lands: eye 0/1 and a slot.
enum Slot { PorH, PorV, PupilD, RawH, RawV, Other };

class Iscan final : public Adaptor {
public:
    Iscan(const DeviceConfig& cfg, IscanOptions o) : cfg_(cfg), o_(std::move(o)), usb_(o_.usb) {
        for (const std::string& w : o_.words) {
            bool second = !w.empty() && w.back() == '2';
            std::string base = second ? w.substr(0, w.size() - 1) : w;
            int eye = (second != o_.first_eye_left) ? FOVEA_EYE_LEFT : FOVEA_EYE_RIGHT;
            Slot s = base == "por_h" ? PorH : base == "por_v" ? PorV : base == "pupil_d" ? PupilD
                     : (base == "pcr_h" || (base == "pupil_h" && !has(base2("pcr_h", second)))) ? RawH
                     : (base == "pcr_v" || (base == "pupil_v" && !has(base2("pcr_v", second)))) ? RawV
                                                                                                 : Other;
            map_.push_back({eye, s});
            eyes_ |= 1u << eye;
            if (s == PorH || s == PorV) caps_ |= FOVEA_CAP_GAZE;
            if (s == PupilD) caps_ |= FOVEA_CAP_PUPIL;
            if (s == RawH || s == RawV) caps_ |= FOVEA_CAP_RAW_MEASURE;
        }
        if (eyes_ == 3) caps_ |= FOVEA_CAP_BINOCULAR;
    }

    Capabilities capabilities() const override {
        Capabilities c;
        c.flags = caps_;
        c.roles = {kRoleEye};
        c.nominal_rate_hz = o_.rate_hz;
        c.lag_ns = 0; // unknown for ISCAN: host stamps on receipt
        c.model = "ISCAN serial (" + std::to_string(o_.words.size()) + " words)";
        return c;
    }

    void open() override {
        close();
        if (log_) log_->event(mono_ns(), "reopen");
        if (!log_) log_ = open_device_log(o_.log, "iscan", "serial",
                               {{"baud", std::to_string(o_.serial.baud)}, {"words", join(o_.words)}},
                               o_.config_inline, false);
        usb_.require();
        std::unique_ptr<ByteStream> s = std::make_unique<SerialPort>(o_.path, o_.serial);
        if (cfg_.wrap_stream) s = cfg_.wrap_stream(std::move(s));
        if (log_) s = std::make_unique<RecordingStream>(std::move(s), *log_);
        io_ = std::move(s);
        io_->flush_input();
        if (o_.start_byte >= 0) {
            uint8_t b = uint8_t(o_.start_byte);
            io_->write({&b, 1});
        }
    }

    void run(SampleSink& sink, const std::atomic<bool>& stop) override {
        if (!io_) throw DeviceError("iscan: run() before open()");
        const int64_t period = int64_t(1e9 / o_.rate_hz);
        iscan::Decoder dec(o_.words.size(), o_.timing_sync ? period / 2 : 0);
        uint8_t buf[4096];
        int64_t last_record = mono_ns(), last_byte = last_record;
        uint64_t bytes_since_record = 0;
        bool streaming = false;
        uint64_t k = 0;
        while (!stop.load(std::memory_order_relaxed)) {
            int64_t t = 0;
            size_t n = io_->read(buf, 50, &t);
            int64_t now = n ? t : mono_ns();
            if (n) {
                last_byte = now;
                bytes_since_record += n;
                dec.feed({buf, n}, t, [&](const iscan::Record& r) {
                    if (!streaming) sink.status(FOVEA_DEV_STREAMING, 0, "streaming");
                    streaming = true;
                    fovea_gaze_sample s = to_sample(r, k++);
                    sink.gaze(s);
                    last_record = r.t_ns;
                    bytes_since_record = 0;
                });
            }
            usb_.check();
            if (stop.load(std::memory_order_relaxed)) break; // silence after a stop is no loss
            if (now - last_byte > int64_t(o_.timeout_ms) * 1000000)
                throw DeviceError(fmt::format("iscan {}: no data for {} ms", o_.path, o_.timeout_ms), ETIMEDOUT);
            if (now - last_record > int64_t(o_.timeout_ms) * 1000000 && bytes_since_record > 0)
                throw DeviceError(fmt::format("iscan {}: {} bytes but no valid record in {} ms "
                                              "(check baud and the word list)",
                                              o_.path, bytes_since_record, o_.timeout_ms),
                                  EPROTO);
        }
        if (o_.stop_byte >= 0) {
            uint8_t b = uint8_t(o_.stop_byte);
            try {
                io_->write({&b, 1});
            } catch (const DeviceError&) {
            }
        }
        stats_ = dec.stats();
    }

    // The raw log stays open across reconnects: one file per adaptor lifetime.
    void close() noexcept override { io_.reset(); }

private:
    static std::string join(const std::vector<std::string>& v) {
        std::string s;
        for (auto& x : v) s += (s.empty() ? "" : ",") + x;
        return s;
    }
    static std::string base2(const char* b, bool second) { return second ? std::string(b) + "2" : b; }
    bool has(const std::string& w) const {
        return std::find(o_.words.begin(), o_.words.end(), w) != o_.words.end();
    }

    fovea_gaze_sample to_sample(const iscan::Record& r, uint64_t k) const {
        fovea_gaze_sample s = blank_gaze(cfg_.device_id);
        s.h.t_host_ns = r.t_ns;
        s.source_seq = k;
        bool any[2] = {false, false};
        for (size_t i = 0; i < map_.size(); ++i) any[map_[i].eye] |= r.w[i] != 0;
        for (int e = 0; e < 2; ++e) {
            if (!(eyes_ & (1u << e))) continue;
            if (!any[e]) {
                s.eye[e].valid = FOVEA_EYE_BLINK; // all-zero words: track loss
                continue;
            }
            fovea_eye& out = s.eye[e];
            for (size_t i = 0; i < map_.size(); ++i) {
                if (map_[i].eye != e) continue;
                double v = r.w[i];
                switch (map_[i].slot) {
                case PorH: out.x_px = float(v * o_.scale_x + o_.offset_x); break;
                case PorV: out.y_px = float(v * o_.scale_y + o_.offset_y); break;
                case PupilD: out.pupil_mm = float(v * o_.pupil_scale), out.valid |= FOVEA_EYE_PUPIL; break;
                case RawH: out.raw[0] = float(v), out.valid |= FOVEA_EYE_RAW; break;
                case RawV: out.raw[1] = float(v), out.valid |= FOVEA_EYE_RAW; break;
                default: break;
                }
            }
            if (std::isfinite(out.x_px) && std::isfinite(out.y_px)) {
                out.x_norm = float(out.x_px / cfg_.screen.width_px);
                out.y_norm = float(out.y_px / cfg_.screen.height_px);
                out.valid |= FOVEA_EYE_GAZE;
            }
        }
        return s;
    }

    struct Map {
        int eye;
        Slot slot;
    };
    DeviceConfig cfg_;
    IscanOptions o_;
    std::vector<Map> map_;
    uint32_t eyes_ = 0, caps_ = 0;
    std::unique_ptr<DeviceLogWriter> log_;
    UsbGate usb_;
    std::unique_ptr<ByteStream> io_;
    iscan::DecoderStats stats_;
};

} // namespace

std::unique_ptr<Adaptor> make_iscan(const DeviceConfig& cfg) {
    return std::make_unique<Iscan>(cfg, parse(cfg));
}

} // namespace fovea

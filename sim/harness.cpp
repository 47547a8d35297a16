#include "harness.h"

#include <arpa/inet.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <utility>

#include <fmt/format.h>

#include "config_error.h"
#include "device_loop.h"
#include "fovea_seat.h"

namespace fovea::sim {

std::unique_ptr<Adaptor> make_adaptor(const toml::table& t, const Screen& screen,
                                      std::function<std::unique_ptr<ByteStream>(std::unique_ptr<ByteStream>)> wrap) {
    auto drv = t["driver"].value<std::string>();
    if (!drv) throw std::runtime_error("device table has no driver");
    const Driver* d = find_driver(*drv);
    if (!d) throw std::runtime_error("unknown driver '" + *drv + "'");
    static thread_local toml::table keep; // DeviceConfig holds a pointer; factories copy what they need
    keep = t;
    DeviceConfig cfg;
    cfg.name = t["name"].value_or(std::string("dev"));
    cfg.driver = *drv;
    cfg.device_id = 1;
    cfg.table = &keep;
    cfg.source = "<inline>";
    cfg.screen = screen;
    cfg.wrap_stream = std::move(wrap);
    return d->create(cfg);
}

std::unique_ptr<Adaptor> make_adaptor(const std::string& inline_table, const Screen& screen, toml::table* parsed) {
    toml::table doc;
    try {
        doc = toml::parse("d = " + inline_table);
    } catch (const toml::parse_error& e) {
        throw std::runtime_error(fmt::format("bad device table '{}': {}", inline_table, e.description()));
    }
    const toml::table* t = doc["d"].as_table();
    if (!t) throw std::runtime_error("device config is not a table");
    if (parsed) *parsed = *t;
    return make_adaptor(*t, screen);
}

namespace {
std::string num(double v) {
    if (!std::isfinite(v)) return "null";
    return fmt::format("{:.4f}", v);
}
std::string eye_json(const fovea_eye& e) {
    return fmt::format("{{\"valid\":{},\"x_px\":{},\"y_px\":{},\"pupil_mm\":{},\"raw\":[{},{}]}}", e.valid, num(e.x_px),
                       num(e.y_px), num(e.pupil_mm), num(e.raw[0]), num(e.raw[1]));
}
} // namespace

std::string gaze_json(const fovea_gaze_sample& s) {
    return fmt::format("{{\"type\":\"gaze\",\"source_seq\":{},\"t_device_us\":{},\"left\":{},\"right\":{}}}", s.source_seq,
                       s.h.t_device_ns == FOVEA_TIME_NONE ? std::string("null") : std::to_string(s.h.t_device_ns / 1000),
                       eye_json(s.eye[0]), eye_json(s.eye[1]));
}

std::string pose_json(const fovea_head_pose& p) {
    return fmt::format("{{\"type\":\"head\",\"sensor\":{},\"flags\":{},\"position_m\":[{},{},{}],\"orientation\":[{},{},{},{}]}}",
                       p.sensor, p.h.flags, num(p.position_m[0]), num(p.position_m[1]), num(p.position_m[2]),
                       num(p.orientation[0]), num(p.orientation[1]), num(p.orientation[2]), num(p.orientation[3]));
}

std::string seat_json(const fovea_seat_state& s, bool rates) {
    // Rates come from host read times: a .chk leaves them out, as gaze_json
    // leaves out host times.
    const std::string r = rates ? fmt::format(",\"pitch_rate_dps\":{},\"roll_rate_dps\":{}", num(s.pitch_rate_dps),
                                              num(s.roll_rate_dps))
                                : std::string();
    return fmt::format("{{\"type\":\"seat\",\"flags\":{},\"fault_code\":{},\"command_seq\":{},\"pitch_deg\":{},"
                       "\"roll_deg\":{}{},\"cmd_pitch_deg\":{},\"cmd_roll_deg\":{}}}",
                       s.flags, s.fault_code, s.command_seq, num(s.pitch_deg), num(s.roll_deg), r, num(s.cmd_pitch_deg),
                       num(s.cmd_roll_deg));
}

void JsonSink::publish(uint32_t, void* record) {
    ++published_;
    const auto* h = static_cast<const fovea_record_header*>(record);
    if (h->type != FOVEA_REC_SEAT_STATE) return;
    const auto& s = *static_cast<const fovea_seat_state*>(record);
    if (on_seat) on_seat(s);
    if (!record_lines) return;
    std::lock_guard<std::mutex> l(m_);
    lines_.push_back(seat_json(s));
}

void JsonSink::gaze(fovea_gaze_sample& s) {
    ++gazes_;
    if (on_gaze) on_gaze(s);
    if (!record_lines) return;
    std::lock_guard<std::mutex> l(m_);
    lines_.push_back(gaze_json(s));
}

void JsonSink::head_pose(fovea_head_pose& p) {
    ++poses_;
    if (on_pose) on_pose(p);
    if (!record_lines) return;
    std::lock_guard<std::mutex> l(m_);
    lines_.push_back(pose_json(p));
}

void JsonSink::status(fovea_device_state st, uint32_t code, std::string_view m) {
    static const char* kState[] = {"absent", "opening", "streaming", "lost", "stopped", "error"};
    std::string msg(m);
    for (const std::string& r : redact)
        for (size_t at; !r.empty() && (at = msg.find(r)) != std::string::npos;) msg.replace(at, r.size(), "DEVICE");
    std::lock_guard<std::mutex> l(m_);
    // LOST carries a path-dependent message: keep only the code.
    lines_.push_back(st == FOVEA_DEV_LOST
                         ? fmt::format("{{\"type\":\"status\",\"state\":\"lost\",\"code\":{}}}", code)
                         : fmt::format("{{\"type\":\"status\",\"state\":\"{}\",\"code\":{},\"message\":\"{}\"}}",
                                       st < 6 ? kState[st] : "?", code, std::string(msg)));
}

void JsonSink::push_command(const DeviceCommand& c) {
    std::lock_guard<std::mutex> l(m_);
    commands_.push_back(c);
}

bool JsonSink::next_command(DeviceCommand& c) {
    std::lock_guard<std::mutex> l(m_);
    if (commands_.empty()) return false;
    c = commands_.front();
    commands_.pop_front();
    return true;
}

void JsonSink::device_message(std::string_view line) {
    std::lock_guard<std::mutex> l(m_);
    messages_.emplace_back(line);
}

std::vector<std::string> JsonSink::take_messages() {
    std::lock_guard<std::mutex> l(m_);
    return std::exchange(messages_, {});
}

void JsonSink::retry(int64_t delay_ns) {
    std::lock_guard<std::mutex> l(m_);
    lines_.push_back(fmt::format("{{\"type\":\"retry\",\"after_ms\":{}}}", delay_ns / 1'000'000));
}

std::vector<std::string> JsonSink::lines() const {
    std::lock_guard<std::mutex> l(m_);
    return lines_;
}

int run_with_retry(Adaptor& a, JsonSink& sink, const std::atomic<bool>& stop) {
    // fovead's own loop (adaptors/common/device_loop.h); each retry and its
    // wait becomes a line, so a .chk pins the daemon's backoff rules too.
    struct Observer final : DeviceLoopObserver {
        JsonSink& s;
        explicit Observer(JsonSink& x) : s(x) {}
        uint64_t delivered() const override { return s.gazes() + s.poses() + s.published(); }
        void retrying(Failure f, uint32_t, std::string_view what, int64_t delay) override {
            if (std::getenv("FOVEA_SIM_DEBUG"))
                std::fprintf(stderr, "%s: %.*s\n", f == Failure::Device ? "lost" : "bug", int(what.size()), what.data());
            s.retry(delay);
        }
    } obs(sink);
    return run_device_loop(a, sink, stop, obs);
}

uint16_t free_udp_port() {
    int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t l = sizeof a;
    getsockname(fd, reinterpret_cast<sockaddr*>(&a), &l);
    ::close(fd);
    return ntohs(a.sin_port);
}

} // namespace fovea::sim

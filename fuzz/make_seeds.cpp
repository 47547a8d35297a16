// Writes the seed corpora of every fuzz target into OUT/<target>/, from the
// regression device logs (tests/data/devices), the protocol's test vectors
// (protocol/vectors), the shipped configurations and the codecs' own
// encoders: `make fuzz` runs it before fuzzing. Usage: make_seeds SRC OUT
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "canopen/candump_log.h"
#include "dem.h"
#include "device_log.h"
#include "fovea_command.h"
#include "hid/codec.h"
#include "mouse/codec.h"
#include "fovea_protocol.h"
#include "sessions/channels/record_channels.h"
#include "sessions/xdf/encode.h"
#include "sessions/xdf/stream_info.h"
#include "skeleton/codec.h"

namespace fs = std::filesystem;
using namespace fovea;
using Bytes = std::vector<uint8_t>;

namespace {

fs::path g_out;
constexpr size_t kMaxSeed = 65536; // a segment; everything else stays under kSmall
constexpr size_t kSmall = 4096;    // small seeds keep the fuzzers fast

void put(const std::string& target, const std::string& name, const Bytes& b) {
    fs::create_directories(g_out / target);
    std::ofstream(g_out / target / name, std::ios::binary)
        .write(reinterpret_cast<const char*>(b.data()), std::streamsize(std::min(b.size(), kMaxSeed)));
}
void put(const std::string& target, const std::string& name, const std::string& s) {
    put(target, name, Bytes(s.begin(), s.end()));
}
std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

// The device -> host bytes of a regression log, one entry per element.
std::vector<Bytes> to_host(const fs::path& log, LogHeader* h) {
    std::vector<Bytes> out;
    DeviceLogReader r(log.string());
    *h = r.header();
    while (auto e = r.next())
        if (e->dir == LogDir::ToHost) out.push_back(e->bytes);
    return out;
}
Bytes joined(const std::vector<Bytes>& v, Bytes head) {
    for (const Bytes& b : v) {
        head.insert(head.end(), b.begin(), b.end());
        if (head.size() > kSmall) break;
    }
    return head;
}
size_t count_words(const std::string& list) {
    size_t n = list.empty() ? 0 : 1;
    for (char c : list) n += c == ',';
    return n;
}
// KEY = "VALUE" from the log's Fovea-Config line ("" if absent).
std::string config_string(const LogHeader& h, const std::string& key) {
    auto it = h.fields.find("Fovea-Config");
    if (it == h.fields.end()) return "";
    size_t a = it->second.find(key + " = \"");
    if (a == std::string::npos) return "";
    a += key.size() + 4;
    return it->second.substr(a, it->second.find('"', a) - a);
}
std::string smi_format(const LogHeader& h) {
    auto it = h.fields.find("Fovea-Config");
    if (it == h.fields.end()) return "%ET %TU %SX %SY %DX %DY %PD";
    size_t a = it->second.find("format = \"");
    if (a == std::string::npos) return "%ET %TU %SX %SY %DX %DY %PD";
    a += 10;
    return it->second.substr(a, it->second.find('"', a) - a);
}

// CANopen seat logs carry a device-log header over a candump body
// (docs/devices.md): the candump reader's, and the drives' frames for the
// CANopen codec.
bool is_can_log(const std::string& text) { return text.find("\n# Transport: can\n") != std::string::npos; }

// At most kSmall bytes of whole lines (a cut line would refuse the whole log).
std::string whole_lines(const std::string& text) {
    if (text.size() <= kSmall) return text;
    return text.substr(0, text.rfind('\n', kSmall) + 1);
}

// fuzz_seat_canopen's input: nodes 1, 2 (the driver's default), homed bit
// 15, e-stop bit 14 (each + 1), then the frames the drives sent.
void can_log(const std::string& stem, const fs::path& path, const std::string& text) {
    put("candump", stem, whole_lines(text));
    const seat_canopen::CandumpLog log = seat_canopen::read_candump_log(path.string());
    Bytes b{1, 2, 16, 15};
    for (const auto& e : log.entries) {
        if (e.kind != seat_canopen::CandumpEntry::Kind::Frame || e.tx) continue;
        b.insert(b.end(), {uint8_t(e.frame.id), uint8_t(e.frame.id >> 8), e.frame.len});
        b.insert(b.end(), e.frame.data, e.frame.data + e.frame.len);
        if (b.size() > kSmall) break;
    }
    put("seat_canopen", stem, b);
}

// fuzz_seat_modbus's input: the default register map (int16 at 0.01 deg,
// actual pitch and roll, status and alarm at 0..3 of the input registers,
// status bits 0..4), then the feedback blocks the drive answered (FC 04
// replies, TCP or RTU), 100 ms apart as recorded (rate_hz = 10).
void modbus_log(const std::string& stem, const std::vector<Bytes>& to_host, bool tcp) {
    Bytes b{0, 0, 0, 0, 1, 2, 3, 1, 2, 3, 4, 5};
    const double per_deg = 100, offset = 0;
    const auto* p = reinterpret_cast<const uint8_t*>(&per_deg);
    b.insert(b.end(), p, p + 8);
    p = reinterpret_cast<const uint8_t*>(&offset);
    b.insert(b.end(), p, p + 8);
    const size_t at = tcp ? 7 : 1; // the function code, after the MBAP header or the slave address
    for (const Bytes& c : to_host) {
        if (c.size() < at + 2 + 8 || c[at] != 0x04 || c[at + 1] != 8) continue; // a whole 4-register read reply
        b.push_back(100);
        for (int r = 0; r < 4; ++r) b.insert(b.end(), {c[at + 3 + 2 * r], c[at + 2 + 2 * r]}); // big- to little-endian
        if (b.size() > kSmall) break;
    }
    put("seat_modbus", stem, b);
}

void device_logs(const fs::path& src) {
    for (const auto& e : fs::directory_iterator(src / "tests/data/devices")) {
        if (e.path().extension() != ".log") continue;
        const std::string stem = e.path().stem().string(), text = slurp(e.path());
        put("device_log", stem, text.substr(0, kSmall));
        if (is_can_log(text)) {
            can_log(stem, e.path(), text);
            continue;
        }
        LogHeader h;
        const auto payload = to_host(e.path(), &h);
        if (h.device == "seat_modbus") {
            modbus_log(stem, payload, h.transport == "tcp");
        } else if (h.device == "seat_serial") {
            // fuzz_seat_serial's input: binary, 16 bits (the driver's default), a
            // 16-byte read, the log's feedback template, then what the seat sent.
            const std::string f = config_string(h, "feedback") + "\n";
            Bytes head{uint8_t(8 << 2), 15};
            head.insert(head.end(), f.begin(), f.end());
            put("seat_serial", stem, joined(payload, head));
        } else if (h.device == "iscan") {
            const size_t words = count_words(h.settings["words"]);
            put("iscan", stem, joined(payload, {uint8_t(words - 1), 1, 16}));
            put("iscan", stem + "-bytewise", joined(payload, {uint8_t(words - 1), 0, 0}));
        } else if (h.device == "fob") {
            const bool group = h.settings["group"] == "1";
            put("fob", stem, joined(payload, {uint8_t(6 | (group ? 0x10 : 0)), uint8_t(std::stoi(h.settings["birds"]) - 1), 16}));
        } else if (h.device == "smi") {
            const std::string f = smi_format(h) + "\n";
            put("smi", stem, joined(payload, Bytes(f.begin(), f.end())));
        } else if (h.device == "hid") {
            for (size_t i = 0; i < payload.size() && i < 8; ++i) {
                Bytes r{0};
                r.insert(r.end(), payload[i].begin(), payload[i].end());
                put("hid_report", stem + "-" + std::to_string(i), r);
            }
        }
    }
}

void hid_and_mouse() {
    put("hid_descriptor", "gazehid", hid::gazehid_descriptor(false));
    put("hid_descriptor", "gazehid-head", hid::gazehid_descriptor(true));
    hid::Descriptor d;
    d.parse(hid::gazehid_descriptor(true), nullptr);
    hid::TrackingData t;
    t.t_us = 1234567;
    t.gaze_um[0] = 250000, t.gaze_um[1] = 140000;
    Bytes r{1};
    auto rep = hid::encode_tracking(d, t);
    r.insert(r.end(), rep.begin(), rep.end());
    put("hid_report", "encoded-tracking", r);
    auto st = hid::encode_status(d, {1, 90});
    r.assign(1, 1);
    r.insert(r.end(), st.begin(), st.end());
    put("hid_report", "encoded-status", r);

    Bytes m(17, 0);
    const int32_t ranges[4] = {0, 32767, 0, 32767};
    std::memcpy(m.data(), ranges, sizeof ranges);
    m[16] = 24;
    uint8_t ev[mouse::kEventBytes];
    auto add = [&](uint16_t type, uint16_t code, int32_t v) {
        mouse::encode_event(type, code, v, 5'000'000'000, ev);
        m.insert(m.end(), ev, ev + sizeof ev);
    };
    add(EV_REL, REL_X, 12), add(EV_REL, REL_Y, -7), add(EV_SYN, SYN_REPORT, 0);
    add(EV_ABS, ABS_X, 16000), add(EV_ABS, ABS_Y, 100), add(EV_KEY, BTN_LEFT, 1), add(EV_SYN, SYN_REPORT, 0);
    add(EV_SYN, SYN_DROPPED, 0), add(EV_REL, REL_X, 3), add(EV_SYN, SYN_REPORT, 0);
    put("mouse", "rel-abs-key-dropped", m);
}

void protocol_vectors(const fs::path& src) {
    for (const auto& e : fs::directory_iterator(src / "protocol/vectors")) {
        if (e.path().extension() != ".bin" || e.path().stem().string().rfind("dgram_", 0) != 0) continue;
        const std::string b = slurp(e.path());
        put("daemon_datagram", e.path().stem().string(), b);
        put("client_datagram", e.path().stem().string(), b);
    }
}

// The skeleton's line protocol (its own encoder), with its start answer and
// the faults the decoder must count: byte 0 is the read size.
void skeleton_lines() {
    std::string text = "\x10OK\r\n";
    for (int k = 0; k < 4; ++k) text += skeleton::encode({1000 * k, 960.5 + k, 540.25 - k, 3.5});
    text += "G 1 2 3\nG x 1 2 3\nG 5 nan 1 3\nG 6 1 2 99\n" + std::string(120, 'G') + "\n";
    put("skeleton", "lines-and-faults", text);
}

void commands() {
    auto cmd = [](uint16_t op, uint32_t axes, double target) {
        fovea_command c{};
        c.magic = FOVEA_CMD_MAGIC;
        c.version = FOVEA_CMD_VERSION;
        c.op = op;
        c.size = sizeof c;
        c.axis_count = axes;
        c.client_seq = 42;
        std::snprintf(c.device, sizeof c.device, "arm");
        c.target[0] = target;
        const auto* p = reinterpret_cast<const uint8_t*>(&c);
        return Bytes(p, p + sizeof c);
    };
    put("command", "set-target", cmd(FOVEA_CMD_SET_TARGET, 1, 10.0));
    put("command", "set-target-clamped", cmd(FOVEA_CMD_SET_TARGET, 1, 99.0));
    put("command", "stop", cmd(FOVEA_CMD_STOP, 0, 0));
    put("command", "neutral", cmd(FOVEA_CMD_NEUTRAL, 0, 0));
    put("command", "release", cmd(FOVEA_CMD_RELEASE, 0, 0));
}

void configs(const fs::path& src) {
    put("config", "example", slurp(src / "config/fovead.example.toml"));
    put("config", "packaged", slurp(src / "packaging/fovead.toml"));
    for (const auto& e : fs::directory_iterator(src / "tests/service/data"))
        if (e.path().extension() == ".toml") put("config", e.path().stem().string(), slurp(e.path()));
    for (const auto& e : fs::directory_iterator(src / "tests/data/devices")) {
        // The device table each regression log was recorded with, as a config.
        if (e.path().extension() != ".log") continue;
        LogHeader h;
        if (is_can_log(slurp(e.path()))) h = seat_canopen::read_candump_log(e.path().string()).header;
        else (void)to_host(e.path(), &h);
        auto it = h.fields.find("Fovea-Config");
        if (it != h.fields.end()) put("config", "device-" + e.path().stem().string(), "device = [" + it->second + "]\n");
    }
}

// Every control request docs/protocol.md shows (`{"cmd":...}` in backquotes,
// placeholders and all: "N" and ".." are bytes for the fuzzer too), one per
// seed and all of them in one connection.
void control_requests(const fs::path& src) {
    const std::string doc = slurp(src / "docs/protocol.md");
    std::string all;
    int n = 0;
    for (size_t i = doc.find("`{\"cmd\":"); i != std::string::npos; i = doc.find("`{\"cmd\":", i + 1)) {
        const size_t end = doc.find('`', i + 1);
        if (end == std::string::npos) break;
        const std::string req = doc.substr(i + 1, end - i - 1) + "\n";
        put("control", "protocol-md-" + std::to_string(++n), req);
        all += req;
    }
    put("control", "protocol-md-all", all);
}

// Gaze and head in Fovea's channel layout (what the replay codec takes), the
// head's chunk written after the next gaze chunk, as the recorder may.
std::string fovea_gaze_and_head() {
    std::string f;
    xdf::append_file_start(f);
    for (uint32_t type : {uint32_t(FOVEA_REC_GAZE), uint32_t(FOVEA_REC_HEAD_POSE)}) {
        const sessions::RecordLayout* l = sessions::layout_for(type);
        xdf::StreamInfo i;
        i.name = type == FOVEA_REC_GAZE ? "gaze" : "head";
        i.type = l->stream_type;
        i.channel_count = uint32_t(l->channels.size());
        for (const auto& c : l->channels) i.channels.push_back({c.label, "", ""});
        xdf::append_stream_header(f, type, xdf::stream_header_xml(i));
    }
    const sessions::RecordLayout *gl = sessions::layout_for(FOVEA_REC_GAZE), *hl = sessions::layout_for(FOVEA_REC_HEAD_POSE);
    for (int k = 0; k < 3; ++k) {
        std::vector<double> ts, v(gl->channels.size() * 2), hv(hl->channels.size());
        fovea_gaze_sample g{};
        for (int i = 0; i < 2; ++i) {
            g.h.seq = uint64_t(k * 2 + i);
            g.h.t_host_ns = 1'000'000'000 + (k * 2 + i) * 600'000'000ll;
            ts.push_back(double(g.h.t_host_ns) * 1e-9);
            sessions::to_values(*gl, &g, v.data() + i * gl->channels.size());
        }
        xdf::append_samples(f, FOVEA_REC_GAZE, xdf::Format::double64, uint32_t(gl->channels.size()), ts, v);
        fovea_head_pose p{};
        p.h.t_host_ns = 1'000'000'000 + k * 1'200'000'000ll - 100;
        sessions::to_values(*hl, &p, hv.data());
        ts.resize(1);
        xdf::append_samples(f, FOVEA_REC_HEAD_POSE, xdf::Format::double64, uint32_t(hl->channels.size()), ts, hv);
    }
    return f;
}

// Recordings as `fovea record` writes them: a gaze stream with labels, a
// string stream, an int16 stream, clock offsets, a boundary and footers.
void xdf_recordings() {
    xdf::StreamInfo gaze;
    gaze.name = "gaze";
    gaze.type = "Gaze";
    gaze.channel_count = 2;
    gaze.nominal_srate = 250;
    gaze.source_id = "fovea:seed:gaze";
    gaze.channels = {{"x", "normalized", "ScreenX"}, {"y", "normalized", "ScreenY"}};
    gaze.desc_xml = "\t\t<fovea><config>" + xdf::xml_escape("rate_hz = 250") + "</config></fovea>\n";
    xdf::StreamInfo marks = gaze;
    marks.name = "markers";
    marks.type = "Markers";
    marks.channel_count = 1;
    marks.nominal_srate = 0;
    marks.format = xdf::Format::string;
    marks.channels = {{"label", "", "Marker"}};
    marks.desc_xml.clear();
    xdf::StreamInfo eeg = gaze;
    eeg.name = "eeg";
    eeg.format = xdf::Format::int16;
    eeg.channel_count = 3;
    eeg.channels.clear();
    const double ts[] = {1.0, 1.004, 1.008}, xy[] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6}, ch3[] = {1, -2, 3, 4, -5, 6, 7, 8, 9};
    const std::string words[] = {"start", "fix<1>", "end"};
    std::string f;
    xdf::append_file_start(f);
    xdf::append_stream_header(f, 1, xdf::stream_header_xml(gaze));
    xdf::append_stream_header(f, 2, xdf::stream_header_xml(marks));
    xdf::append_stream_header(f, 3, xdf::stream_header_xml(eeg));
    xdf::append_samples(f, 1, xdf::Format::double64, 2, ts, xy);
    xdf::append_string_samples(f, 2, 1, ts, words);
    xdf::append_samples(f, 3, xdf::Format::int16, 3, ts, ch3);
    xdf::append_clock_offset(f, 1, 1.0, 0.25);
    xdf::append_boundary(f);
    xdf::append_samples(f, 1, xdf::Format::double64, 2, ts, xy);
    const std::pair<double, double> offsets[] = {{1.0, 0.25}};
    xdf::append_stream_footer(f, 1, xdf::footer_xml(1.0, 1.008, 6, offsets));
    put("xdf", "three-streams", f);
    put("xdf", "truncated", f.substr(0, f.size() - 17));
    std::string one;
    xdf::append_file_start(one);
    xdf::append_stream_header(one, 0, xdf::stream_header_xml(gaze));
    xdf::append_samples(one, 0, xdf::Format::float32, 2, ts, xy);
    put("xdf", "float32", one);
    put("xdf", "fovea-gaze-head", fovea_gaze_and_head());
}

void renderer_seeds() {
    put("dem", "mars-33", render::format_dem(render::synthetic_mars_tile(33)));
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: make_seeds SRC OUT\n");
        return 2;
    }
    const fs::path src = argv[1];
    g_out = argv[2];
    device_logs(src);
    hid_and_mouse();
    protocol_vectors(src);
    skeleton_lines();
    commands();
    control_requests(src);
    configs(src);
    xdf_recordings();
    renderer_seeds();
    // Seeds written by hand live in fuzz/seeds/<target>/ and are copied as they are.
    for (const auto& t : fs::directory_iterator(src / "fuzz/seeds"))
        for (const auto& f : fs::directory_iterator(t.path())) put(t.path().filename().string(), f.path().filename().string(), slurp(f.path()));
    std::printf("seeds in %s\n", g_out.c_str());
    return 0;
}

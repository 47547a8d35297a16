#include "decode.h"

#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "device_log.h"
#include "fob/codec.h"
#include "hid/codec.h"
#include "iscan/codec.h"
#include "mouse/codec.h"
#include "smi/codec.h"

namespace fovea {
namespace {

using ojson = nlohmann::ordered_json;

struct Opts {
    std::string device;
    std::string words;                  // iscan
    std::string fob_format = "position/quaternion";
    bool group = false, button = false; // fob
    double scale_in = 36;
    std::string smi_format;             // smi
    std::string descriptor;             // hid: file with the report descriptor
    double width = 1920, height = 1080; // mouse
};

// Rounds to 6 significant decimals so output is stable and readable.
double r6(double v) { return std::round(v * 1e6) / 1e6; }

struct Counts {
    uint64_t records = 0, garbage = 0;
};

void emit(std::ostream& out, const ojson& j) { out << j.dump() << '\n'; }

// Streams device->host bytes in chunks: raw input as read (64 KiB at a
// time, so memory stays bounded whatever the capture size), or a log's '<'
// entries. Sets *bad when the input could not be read.
struct Input {
    std::istream& in;
    bool bad = false;
};

template <typename F>
void for_each_chunk(Input& input, F&& f) {
    static constexpr char kMagic[] = "# Fovea-Device-Log:";
    std::string head(sizeof kMagic - 1, '\0');
    input.in.read(head.data(), std::streamsize(head.size()));
    head.resize(size_t(input.in.gcount()));
    if (head == kMagic) {
        std::string line;
        LogEntry e;
        std::getline(input.in, line); // rest of the magic line
        while (std::getline(input.in, line)) {
            if (line.size() > DeviceLogReader::kMaxLine) continue;
            if (line.empty() || line[0] == '#') continue;
            if (parse_log_line(line, e, nullptr) && e.dir == LogDir::ToHost) f(e.bytes, e.t_ns);
        }
    } else {
        std::vector<uint8_t> b(head.begin(), head.end());
        if (!b.empty()) f(b, 0);
        b.resize(1 << 16);
        while (input.in) {
            input.in.read(reinterpret_cast<char*>(b.data()), std::streamsize(b.size()));
            size_t n = size_t(input.in.gcount());
            if (n) f(std::vector<uint8_t>(b.begin(), b.begin() + long(n)), 0);
        }
    }
    input.bad = input.in.bad();
}

Counts decode_iscan(const Opts& o, Input& input, std::ostream& out) {
    std::vector<std::string> names;
    std::string e;
    if (!iscan::parse_word_list(o.words, names, &e)) throw std::invalid_argument("--words: " + e);
    iscan::Decoder d(names.size());
    for_each_chunk(input, [&](const std::vector<uint8_t>& b, int64_t t) {
        d.feed(b, t, [&](const iscan::Record& r) {
            ojson j;
            j["valid"] = r.valid;
            for (size_t k = 0; k < names.size(); ++k) j[names[k]] = r.w[k];
            emit(out, j);
        });
    });
    return {d.stats().records, d.stats().garbage_bytes};
}

Counts decode_fob(const Opts& o, Input& input, std::ostream& out) {
    fob::Layout l;
    if (!fob::format_from_name(o.fob_format, &l.format))
        throw std::invalid_argument("--format: unknown Flock record format '" + o.fob_format + "'");
    l.group = o.group;
    l.button = o.button;
    fob::Decoder d(l);
    for_each_chunk(input, [&](const std::vector<uint8_t>& b, int64_t t) {
        d.feed(b, t, [&](const fob::Record& r) {
            ojson j;
            if (l.group) j["addr"] = r.addr;
            int k = 0;
            if (fob::has_position(l.format)) {
                j["x_in"] = r6(fob::to_inches(r.w[0], o.scale_in));
                j["y_in"] = r6(fob::to_inches(r.w[1], o.scale_in));
                j["z_in"] = r6(fob::to_inches(r.w[2], o.scale_in));
                k = 3;
            }
            switch (l.format) {
            case fob::Format::Angles:
            case fob::Format::PosAngles:
                j["azimuth_deg"] = r6(fob::to_degrees(r.w[k]));
                j["elevation_deg"] = r6(fob::to_degrees(r.w[k + 1]));
                j["roll_deg"] = r6(fob::to_degrees(r.w[k + 2]));
                break;
            case fob::Format::Quaternion:
            case fob::Format::PosQuat:
                for (int q = 0; q < 4; ++q) j[fmt::format("q{}", q)] = r6(fob::to_unit(r.w[k + q]));
                break;
            case fob::Format::Matrix:
            case fob::Format::PosMatrix:
                // Sent column by column: m11 m21 m31 m12 ... (devices.md §1.5).
                for (int c = 0; c < 3; ++c)
                    for (int rr = 0; rr < 3; ++rr)
                        j[fmt::format("m{}{}", rr + 1, c + 1)] = r6(fob::to_unit(r.w[k + 3 * c + rr]));
                break;
            default: break;
            }
            if (l.button) j["button"] = r.button;
            emit(out, j);
        });
    });
    return {d.stats().records, d.stats().garbage_bytes};
}

ojson eye_json(const smi::Format& f, const double* v) {
    ojson j = ojson::object();
    for (int i = 0; i < f.n; ++i)
        if (smi::per_eye(f.tok[i])) j[smi::tok_key(f.tok[i])] = r6(v[int(f.tok[i])]);
    return j;
}

Counts decode_smi(const Opts& o, Input& input, std::ostream& out) {
    smi::Format f;
    std::string e;
    if (!smi::parse_format(o.smi_format, f, &e)) throw std::invalid_argument("--format: " + e);
    Counts c;
    auto line = [&](std::string_view ln) {
        ln = smi::trim(ln);
        if (ln.empty()) return;
        smi::Sample s;
        if (ln.rfind("ET_SPL", 0) == 0) {
            if (!smi::parse_sample(ln, f, s, nullptr)) {
                ++c.garbage;
                return;
            }
            ojson j;
            if (s.has_tu || s.has_ts) j["t_us"] = s.t_us;
            j["eye"] = std::string(1, s.eye);
            if (s.eye != 'r') j["left"] = eye_json(f, s.left);
            if (s.eye != 'l') j["right"] = eye_json(f, s.right);
            if (s.has_scene) j["scene"] = s.scene;
            emit(out, j);
            ++c.records;
            return;
        }
        smi::Message m;
        if (ln.rfind("ET_", 0) == 0 && smi::split_message(ln, m)) {
            ojson j;
            j["message"] = std::string(m.cmd);
            j["args"] = ojson::array();
            for (int i = 0; i < m.nargs; ++i) j["args"].push_back(std::string(m.arg[i]));
            emit(out, j);
            ++c.records;
            return;
        }
        ++c.garbage;
    };
    std::string partial; // a line cut by a chunk boundary (bounded)
    for_each_chunk(input, [&](const std::vector<uint8_t>& b, int64_t) {
        std::string_view s(reinterpret_cast<const char*>(b.data()), b.size());
        size_t i = 0;
        while (i < s.size()) {
            size_t j = s.find_first_of("\r\n", i);
            if (j == std::string_view::npos) {
                partial.append(s.substr(i));
                if (partial.size() > (1u << 16)) partial.clear(), ++c.garbage; // no line is that long
                break;
            }
            if (!partial.empty()) {
                partial.append(s.substr(i, j - i));
                line(partial);
                partial.clear();
            } else {
                line(s.substr(i, j - i));
            }
            i = j + 1;
        }
    });
    if (!partial.empty()) line(partial);
    return c;
}

Counts decode_hid(const Opts& o, Input& input, std::ostream& out) {
    std::vector<uint8_t> desc = hid::gazehid_descriptor(false); // GazeHid: head fields are padding
    if (!o.descriptor.empty()) {
        std::ifstream f(o.descriptor, std::ios::binary);
        if (!f) throw std::runtime_error("--descriptor: cannot read " + o.descriptor);
        desc.assign(std::istreambuf_iterator<char>(f), {});
    }
    hid::Descriptor d;
    std::string e;
    if (!d.parse(desc, &e)) throw std::invalid_argument("--descriptor: " + e);
    Counts c;
    std::vector<uint8_t> b; // carried-over bytes of a report cut by a chunk boundary
    for_each_chunk(input, [&](const std::vector<uint8_t>& chunk, int64_t) {
        b.insert(b.end(), chunk.begin(), chunk.end());
        // A capture is a sequence of input reports, each starting with its id.
        size_t i = 0;
        while (i < b.size()) {
            size_t len = d.report_bytes(hid::Kind::Input, b[i]);
            if (len != 0 && i + len > b.size()) break; // the rest comes with the next chunk
            if (len == 0) {
                ++c.garbage;
                ++i;
                continue;
            }
            std::span<const uint8_t> r(b.data() + i, len);
            hid::TrackingData t;
            hid::StatusReport s;
            ojson j;
            if (hid::decode_tracking(d, r, t)) {
                j["t_us"] = t.t_us;
                if (t.has_gaze) j["gaze_x_um"] = t.gaze_um[0], j["gaze_y_um"] = t.gaze_um[1];
                if (t.has_left) j["left_um"] = {t.left_um[0], t.left_um[1], t.left_um[2]};
                if (t.has_right) j["right_um"] = {t.right_um[0], t.right_um[1], t.right_um[2]};
                if (t.has_head) j["head_um"] = {t.head_um[0], t.head_um[1], t.head_um[2]};
            } else if (hid::decode_status(d, r, s)) {
                j["config_status"] = s.config_status;
                j["sampling_hz"] = s.sampling_hz;
            } else {
                j["report_id"] = r[0];
            }
            emit(out, j);
            ++c.records;
            i += len;
        }
        b.erase(b.begin(), b.begin() + long(i));
    });
    c.garbage += b.size();
    return c;
}

Counts decode_mouse(const Opts& o, Input& input, std::ostream& out) {
    mouse::Decoder d(o.width, o.height);
    Counts c;
    for_each_chunk(input, [&](const std::vector<uint8_t>& b, int64_t) {
        d.feed(b, [&](const mouse::Pointer& p) {
            ojson j;
            j["t_event_us"] = p.t_event_ns / 1000;
            j["x_px"] = r6(p.x_px);
            j["y_px"] = r6(p.y_px);
            j["buttons"] = p.buttons;
            emit(out, j);
            ++c.records;
        });
    });
    return c;
}

} // namespace

std::string decode_usage() {
    return "usage: fovea decode DEVICE [options] < capture\n"
           "  iscan --words NAME,NAME,...        (header 44 44 + int16 LE words)\n"
           "  fob   [--format position/quaternion|position/angles|position|angles|matrix|\n"
           "         position/matrix|quaternion] [--group] [--button] [--scale 36|72|144]\n"
           "  smi   --format \"%ET %TU %SX %SY ...\"\n"
           "  hid   [--descriptor FILE]           (default: GazeHid layout)\n"
           "  mouse [--screen WxH]                (evdev input_event records)\n"
           "Input is raw bytes/lines or a Fovea device log. See docs/decode.md.\n";
}

int decode_main(const std::vector<std::string>& args, std::istream& in, std::ostream& out,
                std::ostream& err) {
    Opts o;
    try {
        if (args.empty()) throw std::invalid_argument("missing DEVICE");
        o.device = args[0];
        for (size_t i = 1; i < args.size(); ++i) {
            const std::string& a = args[i];
            auto val = [&]() -> std::string {
                if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value");
                return args[++i];
            };
            if (a == "--words") o.words = val();
            else if (a == "--format") (o.device == "smi" ? o.smi_format : o.fob_format) = val();
            else if (a == "--group") o.group = true;
            else if (a == "--button") o.button = true;
            else if (a == "--scale") {
                o.scale_in = std::stod(val());
                if (o.scale_in != 36 && o.scale_in != 72 && o.scale_in != 144)
                    throw std::invalid_argument("--scale must be 36, 72 or 144");
            } else if (a == "--descriptor") o.descriptor = val();
            else if (a == "--screen") {
                std::string v = val();
                if (std::sscanf(v.c_str(), "%lfx%lf", &o.width, &o.height) != 2 || o.width < 1 || o.height < 1)
                    throw std::invalid_argument("--screen expects WxH, e.g. 1920x1080");
            } else throw std::invalid_argument("unknown option " + a);
        }
        if (o.device == "iscan" && o.words.empty()) throw std::invalid_argument("iscan needs --words");
        if (o.device == "smi" && o.smi_format.empty()) throw std::invalid_argument("smi needs --format");
    } catch (const std::exception& e) {
        err << "fovea decode: " << e.what() << "\n" << decode_usage();
        return 2;
    }
    Input input{in};
    Counts c;
    try {
        if (o.device == "iscan") c = decode_iscan(o, input, out);
        else if (o.device == "fob") c = decode_fob(o, input, out);
        else if (o.device == "smi") c = decode_smi(o, input, out);
        else if (o.device == "hid") c = decode_hid(o, input, out);
        else if (o.device == "mouse") c = decode_mouse(o, input, out);
        else {
            err << "fovea decode: unknown device '" << o.device << "'\n" << decode_usage();
            return 2;
        }
    } catch (const std::invalid_argument& e) {
        err << "fovea decode: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        err << "fovea decode: " << e.what() << "\n";
        return 1;
    }
    if (input.bad) {
        err << "fovea decode: cannot read the input\n";
        return 1;
    }
    err << fmt::format("fovea decode: {} records, {} {} skipped\n", c.records, c.garbage,
                       o.device == "smi" ? "garbage lines" : "garbage bytes");
    return 0;
}

} // namespace fovea

// xdf_fixture write PATH: a file with every channel format and known values
// (the formulas are repeated in tests/python/test_xdf_pyxdf.py);
// xdf_fixture dump PATH: what fovea::xdf::read_file sees, as JSON;
// xdf_fixture session PATH SECONDS RATE_HZ: a Fovea recording (gaze at RATE_HZ,
// head at 100 Hz, chunks every 50 ms as `fovea record` writes them) of any
// length, for the replay tests (tests/python/test_replay.py).
#include "fovea_protocol.h"
#include "sessions/channels/record_channels.h"
#include "sessions/xdf/reader.h"
#include "sessions/xdf/writer.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>

namespace xdf = fovea::xdf;

static xdf::StreamInfo info(std::string name, xdf::Format f, uint32_t ch, double rate)
{
    xdf::StreamInfo i;
    i.name = name;
    i.type = "Test";
    i.channel_count = ch;
    i.format = f;
    i.nominal_srate = rate;
    i.source_id = "fixture-" + name;
    for (uint32_t c = 0; c < ch; ++c) i.channels.push_back({"c" + std::to_string(c), "unit" + std::to_string(c), "T"});
    return i;
}

static int write(const std::string &path)
{
    xdf::Writer w(path);
    const auto gaze = w.add_stream(info("gaze", xdf::Format::double64, 3, 1000));
    const auto ints = w.add_stream(info("ints", xdf::Format::int16, 2, 0));
    const auto marks = w.add_stream(info("markers", xdf::Format::string, 1, 0));
    const auto big = w.add_stream(info("big", xdf::Format::int64, 1, 10));
    const auto f32 = w.add_stream(info("f32", xdf::Format::float32, 4, 500));
    w.clock_offset(gaze, 100.0, 0.25);
    for (int chunk = 0; chunk < 25; ++chunk) {
        std::vector<double> ts, v;
        for (int k = 0; k < 100; ++k) {
            const int i = chunk * 100 + k;
            ts.push_back(100 + i / 1000.0);
            v.insert(v.end(), {double(i), std::sin(i), -0.5 * i});
        }
        w.samples(gaze, ts, v);
        if (chunk == 10) w.boundary();
        w.flush();
    }
    w.clock_offset(gaze, 105.0, 0.125);
    for (int i = 0; i < 10; ++i) {
        const double t[] = {200.0 + i * 0.37}, v[] = {double(i * 1000), double(-i)};
        w.samples(ints, t, v);
    }
    std::vector<double> mts;
    std::vector<std::string> ms;
    for (int i = 0; i < 5; ++i) {
        mts.push_back(300 + i);
        ms.push_back("m" + std::to_string(i));
    }
    mts.push_back(306);
    ms.push_back(std::string(300, 'x') + "<&>");
    w.string_samples(marks, mts, ms);
    for (int i = 0; i < 3; ++i) {
        const double t[] = {400.0 + i}, v[] = {double((1ll << 40) + i)};
        w.samples(big, t, v);
    }
    std::vector<double> fts, fv;
    for (int i = 0; i < 50; ++i) {
        fts.push_back(500 + i / 500.0);
        for (int c = 0; c < 4; ++c) fv.push_back(i + c * 0.25);
    }
    w.samples(f32, fts, fv);
    w.close();
    return 0;
}

static xdf::StreamInfo fovea_info(std::string name, uint32_t record_type, double rate)
{
    const fovea::sessions::RecordLayout *l = fovea::sessions::layout_for(record_type);
    xdf::StreamInfo i;
    i.name = name;
    i.type = l->stream_type;
    i.channel_count = uint32_t(l->channels.size());
    i.nominal_srate = rate;
    i.source_id = "fixture-" + name;
    for (const auto &c : l->channels) i.channels.push_back({c.label, c.unit, c.type});
    return i;
}

// Known values: gaze sample i has seq i, t_host_ns t0 + i / rate, x_norm
// (i % 1000) / 1000 in both eyes; head sample k has seq k and position_m[0] = k.
static int session(const std::string &path, double seconds, double rate)
{
    namespace ss = fovea::sessions;
    const ss::RecordLayout *gl = ss::layout_for(FOVEA_REC_GAZE), *hl = ss::layout_for(FOVEA_REC_HEAD_POSE);
    xdf::Writer w(path);
    const auto gaze = w.add_stream(fovea_info("gaze", FOVEA_REC_GAZE, rate));
    const auto head = w.add_stream(fovea_info("head", FOVEA_REC_HEAD_POSE, 100));
    const int64_t t0 = 1'000'000'000'000, chunk_ns = 50'000'000;
    const auto n = uint64_t(seconds * rate);
    const uint64_t heads = uint64_t(seconds * 100);
    uint64_t i = 0, k = 0;
    std::vector<double> gts, gv, hts, hv;
    for (int64_t end = t0 + chunk_ns; i < n || k < heads; end += chunk_ns) {
        gts.clear(), gv.clear(), hts.clear(), hv.clear();
        for (; i < n && t0 + int64_t(double(i) * 1e9 / rate) < end; ++i) {
            fovea_gaze_sample g{};
            g.h.seq = i;
            g.h.t_host_ns = t0 + int64_t(double(i) * 1e9 / rate);
            g.h.t_device_ns = g.h.t_host_ns - 5000;
            for (auto &e : g.eye) {
                e.x_norm = float(i % 1000) / 1000;
                e.y_norm = 0.5f;
                e.valid = 1;
            }
            g.source_seq = i;
            gts.push_back(double(g.h.t_host_ns) * 1e-9);
            gv.resize(gv.size() + gl->channels.size());
            ss::to_values(*gl, &g, gv.data() + gv.size() - gl->channels.size());
        }
        for (; k < heads && t0 + int64_t(k) * 10'000'000 < end; ++k) {
            fovea_head_pose p{};
            p.h.seq = k;
            p.h.t_host_ns = t0 + int64_t(k) * 10'000'000 + 1000;
            p.position_m[0] = float(k);
            p.orientation[0] = 1;
            hts.push_back(double(p.h.t_host_ns) * 1e-9);
            hv.resize(hv.size() + hl->channels.size());
            ss::to_values(*hl, &p, hv.data() + hv.size() - hl->channels.size());
        }
        w.samples(gaze, gts, gv);
        w.samples(head, hts, hv);
        if ((end - t0) % 10'000'000'000 == 0) w.boundary();
        if (w.bytes_buffered() > (4 << 20)) w.flush();
    }
    w.close();
    return 0;
}

static int dump(const std::string &path)
{
    const xdf::Recording r = xdf::read_file(path);
    nlohmann::json j;
    j["problems"] = r.problems;
    j["bytes_read"] = r.bytes_read;
    for (const xdf::Stream &s : r.streams) {
        nlohmann::json js;
        js["id"] = s.id;
        js["name"] = s.name;
        js["format"] = std::string(xdf::format_name(s.format));
        js["channel_count"] = s.channel_count;
        js["timestamps"] = s.timestamps;
        if (s.format == xdf::Format::string)
            js["strings"] = s.strings;
        else
            js["values"] = s.values;
        js["clock_offsets"] = s.clock_offsets;
        js["has_footer"] = !s.footer_xml.empty();
        js["labels"] = s.channel_labels();
        j["streams"].push_back(js);
    }
    std::cout << j.dump() << "\n";
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 3 && !(argc == 5 && std::string(argv[1]) == "session")) {
        std::fprintf(stderr, "usage: xdf_fixture write|dump PATH | session PATH SECONDS RATE_HZ\n");
        return 2;
    }
    try {
        const std::string cmd = argv[1];
        if (cmd == "session") return session(argv[2], std::stod(argv[3]), std::stod(argv[4]));
        if (cmd == "write") return write(argv[2]);
        if (cmd == "dump") return dump(argv[2]);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "xdf_fixture: %s\n", e.what());
        return 1;
    }
    return 2;
}

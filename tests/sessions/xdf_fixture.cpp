// xdf_fixture write PATH: a file with every channel format and known values
// (the formulas are repeated in tests/python/test_xdf_pyxdf.py);
// xdf_fixture dump PATH: what fovea::xdf::read_file sees, as JSON.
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
    if (argc != 3) {
        std::fprintf(stderr, "usage: xdf_fixture write|dump PATH\n");
        return 2;
    }
    try {
        const std::string cmd = argv[1];
        if (cmd == "write") return write(argv[2]);
        if (cmd == "dump") return dump(argv[2]);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "xdf_fixture: %s\n", e.what());
        return 1;
    }
    return 2;
}

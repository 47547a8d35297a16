// fovead with a scripted synthetic tracker -> a separate C client process and
// this process read raw and filtered gaze over shm and UDP; values follow the
// script and sequences are contiguous.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <sstream>

#include "daemon_process.h"
#include "fovea/fovea.hpp"
#include "scripted.h"

using namespace fovea::test;

namespace {

struct Line {
    std::string stream;
    uint64_t seq, source_seq;
    double lx, ly, rx, ry;
    uint64_t lost;
};

std::vector<Line> run_c_reader(const std::vector<std::string>& args) {
    std::string cmd = bin("fovea-test-c-reader");
    for (auto& a : args) cmd += " " + a;
    FILE* p = popen(cmd.c_str(), "r");
    std::vector<Line> out;
    char buf[512];
    while (p && fgets(buf, sizeof buf, p)) {
        std::istringstream in(buf);
        Line l;
        in >> l.stream >> l.seq >> l.source_seq >> l.lx >> l.ly >> l.rx >> l.ry >> l.lost;
        if (in) out.push_back(l);
    }
    EXPECT_EQ(p ? pclose(p) : -1, 0) << cmd;
    return out;
}

void check_stream(const std::vector<Line>& lines, const std::string& stream, size_t want) {
    std::vector<Line> s;
    for (auto& l : lines)
        if (l.stream == stream) s.push_back(l);
    ASSERT_GE(s.size(), want) << stream;
    size_t at_target = 0;
    for (size_t i = 0; i < s.size(); ++i) {
        if (i) {
            EXPECT_EQ(s[i].seq, s[i - 1].seq + 1) << stream << " seq gap at " << i;
        }
        EXPECT_TRUE(on_path(s[i].lx, s[i].ly, 0.03)) << stream << " left (" << s[i].lx << "," << s[i].ly << ")";
        EXPECT_NEAR(s[i].lx, s[i].rx, 1e-6) << "screen-depth vergence: both eyes on one point";
        at_target += target_distance(s[i].lx, s[i].ly) < 0.002;
        EXPECT_EQ(s[i].lost, 0u);
    }
    // 400 ms dwells around saccades of ~40 ms + 20 ms PSO: most samples sit on a target.
    EXPECT_GT(double(at_target) / double(s.size()), 0.6) << stream;
}

} // namespace

TEST(DataPath, CClientReadsRawAndFilteredOverShm) {
    DaemonProcess d(scripted_config(500));
    auto lines = run_c_reader({"shm", d.runtime(), "600"});
    check_stream(lines, "gaze", 600);
    check_stream(lines, "gaze.filtered", 600);
    // Each filtered record names the raw record it came from.
    std::map<uint64_t, const Line*> raw;
    for (auto& l : lines)
        if (l.stream == "gaze") raw[l.seq] = &l;
    size_t matched = 0;
    for (auto& l : lines)
        if (l.stream == "gaze.filtered" && raw.count(l.source_seq)) ++matched;
    EXPECT_GT(matched, 400u);
}

TEST(DataPath, CClientReadsRawAndFilteredOverUdp) {
    DaemonProcess d(scripted_config(500));
    auto lines = run_c_reader({"udp", std::to_string(d.udp_port()), "600"});
    check_stream(lines, "gaze", 550);
    check_stream(lines, "gaze.filtered", 550);
}

TEST(DataPath, CppWrapperLatestAndDeviceStatus) {
    DaemonProcess d(scripted_config(500));
    fovea::Client c(d.runtime());
    auto st = c.reader<fovea_device_status>(FOVEA_STREAM_DEVICE_STATUS);
    fovea_shm_header h = c.header();
    EXPECT_EQ(h.version, FOVEA_PROTOCOL_VERSION);
    EXPECT_EQ(h.generation, c.generation());
    EXPECT_NE(h.realtime_offset_ns, 0);
    // The device announced itself streaming on the status stream.
    auto last = st.latest();
    ASSERT_TRUE(last.has_value());
    EXPECT_STREQ(last->name, "scripted");
    EXPECT_EQ(last->state, FOVEA_DEV_STREAMING);
    EXPECT_EQ(last->nominal_rate_hz, 500.0f);
    auto gaze = c.reader<fovea_gaze_sample>(c.stream("gaze"));
    ASSERT_TRUE(gaze.wait(std::chrono::milliseconds(1000)));
    auto g = gaze.latest();
    ASSERT_TRUE(g.has_value());
    EXPECT_TRUE(g->eye[0].valid & FOVEA_EYE_GAZE);
    EXPECT_TRUE(on_path(g->eye[0].x_norm, g->eye[0].y_norm, 0.03));
}

// Several eye trackers and several head trackers in one fovead: the primary
// of each role feeds the classic streams, the others "KIND@DEVICE" streams,
// and each stream carries its own device's data. Eye truth: two synthetic
// trackers fixating known points; head truth: two Flock emulators on ptys
// whose seated positions are 20 inches apart.
#include <gtest/gtest.h>

#include <cmath>

#include "daemon_process.h"
#include "e2e_util.h"
#include "fob_emulator.h"
#include "segment_view.h"

using namespace fovea;
using namespace fovea::test;

namespace {

std::string four_devices(const std::string& fob_a, const std::string& fob_b, const std::string& extra_left = "") {
    // "right" comes first but "left" is marked primary; the first Flock is
    // the primary head by the first-of-its-role rule.
    return fmt::format(R"([udp]
port = 0

[[device]]
name = "right"
driver = "synthetic"
mode = "constant"
x = 0.8
y = 0.7
rate_hz = 250
derived = ["gaze.filtered", "events"]

[[device]]
name = "left"
driver = "synthetic"
mode = "constant"
x = 0.2
y = 0.3
rate_hz = 500
primary = true
{}

[[device]]
name = "flock_a"
driver = "fob"
path = "{}"
baud = 115200
boot_ms = 0
rts_ms = 0
timeout_ms = 300

[[device]]
name = "flock_b"
driver = "fob"
path = "{}"
baud = 115200
boot_ms = 0
rts_ms = 0
timeout_ms = 300
)",
                       extra_left, fob_a, fob_b);
}

double median(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
}

uint16_t device_id(DaemonProcess& d, const std::string& name) {
    auto st = d.status();
    for (auto& dev : st["devices"])
        if (dev["name"] == name) return dev["id"].get<uint16_t>();
    ADD_FAILURE() << "no device " << name << " in " << st["devices"].dump().substr(0, 400);
    return 0;
}

} // namespace

TEST(DaemonManyDevices, EachStreamCarriesItsOwnDevicesData) {
    std::string fa = unique_path("m-fob-a"), fb = unique_path("m-fob-b");
    sim::FobEmuOptions oa, ob;
    oa.serial.link = fa;
    ob.serial.link = fb;
    for (auto* o : {&oa, &ob}) o->serial.baud = 115200, o->serial.rate_hz = 100;
    ob.head.base_in[1] = 20.0; // 20 in to the right of flock_a's sensor
    sim::FobEmulator ea(oa), eb(ob);
    ea.start();
    eb.start();
    Background ba([&](std::atomic<bool>& s) { ea.run(s); });
    Background bb([&](std::atomic<bool>& s) { eb.run(s); });
    DaemonProcess d(four_devices(fa, fb));

    auto st = d.status();
    EXPECT_EQ(st["daemon"]["primary_eye"], "left") << "primary = true overrides the file order";
    EXPECT_EQ(st["daemon"]["primary_head"], "flock_a") << "first head source in the file";
    std::vector<std::string> names;
    for (auto& s : st["streams"]) names.push_back(s["name"]);
    const std::vector<std::string> want{"gaze", "gaze.filtered", "gaze.3d", "head", "events", "metrics", "status",
                                        "gaze@right", "gaze.filtered@right", "events@right", "gaze.predicted",
                                        "head.world", "head_pose@flock_b"};
    EXPECT_EQ(names, want);

    ASSERT_TRUE(eventually([&] {
        auto now = d.status();
        for (auto& dev : now["devices"])
            if (dev["state"] != "streaming") return false;
        return true;
    }, std::chrono::seconds(5)));
    auto r = d.request({{"cmd", "subscribe"}, {"streams", {"gaze.filtered", "gaze.filtered@right"}}});
    ASSERT_EQ(r["ok"], true) << r.dump();
    Control keep(d.runtime()); // holds the demand while we read
    ASSERT_EQ(keep.request({{"cmd", "subscribe"}, {"streams", {"gaze.filtered", "gaze.filtered@right"}}})["ok"], true);

    SegmentView v(d.runtime());
    std::map<std::string, uint64_t> from;
    for (auto& n : want) from[n] = v.write_seq(*v.find(n));
    sleep_ms(1200);

    const uint16_t left = device_id(d, "left"), right = device_id(d, "right");
    const uint16_t ha = device_id(d, "flock_a"), hb = device_id(d, "flock_b");
    struct Eye {
        std::string stream;
        uint16_t id;
        double x, y;
        size_t min_records;
    };
    for (const Eye& e : {Eye{"gaze", left, 0.2, 0.3, 400}, Eye{"gaze.filtered", left, 0.2, 0.3, 400},
                         Eye{"gaze@right", right, 0.8, 0.7, 200}, Eye{"gaze.filtered@right", right, 0.8, 0.7, 200}}) {
        SCOPED_TRACE(e.stream);
        auto recs = v.read_from<fovea_gaze_sample>(*v.find(e.stream), from[e.stream]);
        ASSERT_GT(recs.size(), e.min_records);
        std::vector<double> xs, ys;
        for (auto& g : recs) {
            ASSERT_EQ(g.h.device_id, e.id);
            ASSERT_EQ(g.h.type, e.stream.rfind("gaze.filtered", 0) == 0 ? FOVEA_REC_GAZE_FILTERED : FOVEA_REC_GAZE);
            if (g.eye[1].valid & FOVEA_EYE_GAZE) xs.push_back(g.eye[1].x_norm), ys.push_back(g.eye[1].y_norm);
        }
        ASSERT_GT(xs.size(), recs.size() / 2);
        EXPECT_NEAR(median(xs), e.x, 0.02);
        EXPECT_NEAR(median(ys), e.y, 0.02);
    }
    // The 500 Hz primary and the 250 Hz other each at their own rate.
    auto lg = v.read_from<fovea_gaze_sample>(FOVEA_STREAM_GAZE, from["gaze"]);
    auto rg = v.read_from<fovea_gaze_sample>(*v.find("gaze@right"), from["gaze@right"]);
    EXPECT_NEAR(double(lg.size()) / double(rg.size()), 2.0, 0.4);

    // Head streams: device ids, and the two seated positions 20 in (0.508 m) apart.
    auto mean_pos = [&](const std::string& stream, uint16_t id) {
        auto recs = v.read_from<fovea_head_pose>(*v.find(stream), from[stream]);
        EXPECT_GT(recs.size(), 60u) << stream;
        std::array<double, 3> m{};
        for (auto& p : recs) {
            EXPECT_EQ(p.h.device_id, id) << stream;
            EXPECT_EQ(p.h.type, FOVEA_REC_HEAD_POSE);
            for (int i = 0; i < 3; ++i) m[i] += p.position_m[i] / double(recs.size());
        }
        return m;
    };
    auto pa = mean_pos("head", ha), pb = mean_pos("head_pose@flock_b", hb);
    EXPECT_NEAR(std::hypot(pa[0] - pb[0], pa[1] - pb[1], pa[2] - pb[2]), 20 * 0.0254, 0.03);

    // The graph has a node set per source, named after it.
    std::vector<std::string> nodes;
    auto st2 = d.status();
    for (auto& n : st2["stages"]) nodes.push_back(n["name"]);
    EXPECT_NE(std::find(nodes.begin(), nodes.end(), "filter@right"), nodes.end());
    EXPECT_NE(std::find(nodes.begin(), nodes.end(), "events@right"), nodes.end());
}

TEST(DaemonManyDevices, PrimaryAndDerivedMistakesAreConfigErrors) {
    TempDir t;
    auto check = [&](const std::string& toml) {
        return run_fovead({"--check-config", "--config", t.file("c.toml", toml)});
    };
    auto [rc1, out1] = check("[[device]]\nname=\"a\"\ndriver=\"synthetic\"\nprimary=true\n"
                             "[[device]]\nname=\"b\"\ndriver=\"synthetic\"\nprimary=true\n");
    EXPECT_EQ(rc1, 2);
    EXPECT_NE(out1.find("both marked primary eye sources"), std::string::npos) << out1;
    EXPECT_NE(out1.find(":8:"), std::string::npos) << "names the line of the second primary: " << out1;
    auto [rc2, out2] = check("[[device]]\nname=\"a\"\ndriver=\"synthetic\"\nderived=[\"gaze.filtered\"]\n");
    EXPECT_EQ(rc2, 2);
    EXPECT_NE(out2.find("primary eye source"), std::string::npos) << out2;
    auto [rc3, out3] = check("[[device]]\nname=\"a\"\ndriver=\"synthetic\"\n"
                             "[[device]]\nname=\"b\"\ndriver=\"synthetic\"\nderived=[\"gaze.4d\"]\n");
    EXPECT_EQ(rc3, 2);
    EXPECT_NE(out3.find("derived"), std::string::npos) << out3;
    auto [rc4, out4] = check("[[device]]\nname=\"a\"\ndriver=\"synthetic\"\nprimary=\"yes\"\n");
    EXPECT_EQ(rc4, 2);
    EXPECT_NE(out4.find("expected true or false"), std::string::npos) << out4;
}

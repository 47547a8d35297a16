// fovea probe against each emulated device: claimed vs delivered verdicts.
#include <gtest/gtest.h>

#include <sstream>

#include "e2e_util.h"
#include "fob_emulator.h"
#include "iscan_emulator.h"
#include "probe.h"
#include "smi_emulator.h"

using namespace fovea;
using namespace fovea::test;
using nlohmann::json;

namespace {
json probe(std::vector<std::string> args) {
    std::ostringstream out, err;
    args.insert(args.begin(), {"--json", "--seconds", "1"});
    int rc = sim::probe_main(args, out, err);
    EXPECT_EQ(rc, 0) << err.str();
    return json::parse(out.str());
}
std::string verdict(const json& j, const char* cap) { return j["capabilities"][cap]["verdict"]; }
// fovea probe of an emulated ISCAN on its own pty (emulator options o,
// link set here), claimed at 240 Hz with both eyes' words and pupils.
json probe_iscan(const std::string& name, sim::IscanEmuOptions o) {
    std::string link = unique_path(name);
    o.serial.link = link;
    sim::IscanEmulator e(o);
    e.start();
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    return probe({"iscan", "path=\"" + link + "\"", "rate_hz=240",
                  "words=[\"por_h\",\"por_v\",\"pupil_d\",\"por_h2\",\"por_v2\",\"pupil_d2\"]"});
}
} // namespace

TEST(Probe, IscanBinocularWithPupil) {
    sim::IscanEmuOptions o;
    o.serial.rate_hz = 240;
    json j = probe_iscan("probe-iscan", o);
    EXPECT_EQ(verdict(j, "gaze"), "ok");
    EXPECT_EQ(verdict(j, "binocular"), "ok");
    EXPECT_EQ(verdict(j, "pupil"), "ok");
    EXPECT_EQ(verdict(j, "device_time"), "absent (not claimed)");
    EXPECT_EQ(j["rate"]["verdict"], "ok") << j.dump();
}

TEST(Probe, IscanSlowerThanClaimedIsOff) {
    // The tracker sends 150 Hz where 240 are claimed: the rate verdict says so.
    sim::IscanEmuOptions o;
    o.serial.rate_hz = 150;
    json j = probe_iscan("probe-iscan-slow", o);
    EXPECT_EQ(j["rate"]["verdict"], "off by more than 20%") << j.dump();
    EXPECT_NEAR(j["rate"]["measured_hz"].get<double>(), 150, 30) << j.dump();
}

TEST(Probe, IscanOutageIsReportedApartFromTheRate) {
    // The tracker stops for 300 ms mid-probe: an outage, not a slow rate.
    sim::IscanEmuOptions o;
    o.serial.rate_hz = 240;
    o.serial.faults.stall_at_s = 0.3;
    o.serial.faults.stall_ms = 300;
    json j = probe_iscan("probe-iscan-stall", o);
    EXPECT_EQ(j["rate"]["verdict"], "ok") << j.dump();
    EXPECT_EQ(j["rate"]["clock"], "host") << "ISCAN records carry no device time";
    EXPECT_GE(j["rate"]["outages"].get<int>(), 1) << j.dump();
    EXPECT_GE(j["rate"]["outage_s"].get<double>(), 0.25) << j.dump();
}

TEST(Probe, IscanClaimNotDeliveredWhenTheTrackerSendsFewerWords) {
    // Configured for 6 words, the tracker sends 3 (monocular): no record fits.
    std::string link = unique_path("probe-iscan3");
    sim::IscanEmuOptions o;
    o.serial.link = link;
    o.words = {"por_h", "por_v", "pupil_d"};
    sim::IscanEmulator e(o);
    e.start();
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    std::ostringstream out, err;
    int rc = sim::probe_main({"--json", "--seconds", "1", "iscan", "path=\"" + link + "\"", "timeout_ms=300",
                              "words=[\"por_h\",\"por_v\",\"pupil_d\",\"por_h2\",\"por_v2\",\"pupil_d2\"]"},
                             out, err);
    json j = json::parse(out.str());
    // 3-word records (8 bytes) are read as 14-byte ones: either nothing decodes
    // or what does is not binocular data; the verdicts say so.
    EXPECT_NE(verdict(j, "binocular"), "ok");
    (void)rc;
}

TEST(Probe, FlockTwoBirdsHeadPoseAndLag) {
    std::string link = unique_path("probe-fob");
    sim::FobEmuOptions o;
    o.serial.link = link;
    o.serial.baud = 38400;
    o.serial.rate_hz = 100;
    o.birds = 2;
    sim::FobEmulator e(o);
    e.start();
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    json j = probe({"fob", "path=\"" + link + "\"", "birds=2", "boot_ms=0", "rts_ms=0", "autoconfig_ms=20"});
    EXPECT_EQ(verdict(j, "head_pose"), "ok");
    EXPECT_EQ(verdict(j, "gaze"), "absent (not claimed)");
    EXPECT_EQ(j["rate"]["verdict"], "ok") << j.dump();
    EXPECT_EQ(j["lag_ms"], 7.5);
    EXPECT_NE(j["model"].get<std::string>().find("6DFOB"), std::string::npos) << "model id read from the bird";
}

TEST(Probe, SmiDeviceTimeAndPupil) {
    uint16_t cmd = sim::free_udp_port(), data = sim::free_udp_port();
    sim::SmiEmuOptions o;
    o.command_port = cmd;
    o.data_port = data;
    o.rate_hz = 250;
    sim::SmiEmulator e(o);
    e.start();
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    json j = probe({"smi", fmt::format("command_port={}", cmd), fmt::format("data_port={}", data), "rate_hz=250",
                    "format=\"%ET %TU %SX %SY %PD\""});
    EXPECT_EQ(verdict(j, "gaze"), "ok");
    EXPECT_EQ(verdict(j, "binocular"), "ok");
    EXPECT_EQ(verdict(j, "pupil"), "ok");
    EXPECT_EQ(verdict(j, "device_time"), "ok");
    EXPECT_EQ(j["rate"]["verdict"], "ok") << j.dump();
    EXPECT_EQ(j["rate"]["clock"], "device") << "the rate is judged on the device's own stamps";
}

TEST(Probe, BadArgumentsExit2) {
    std::ostringstream out, err;
    EXPECT_EQ(sim::probe_main({}, out, err), 2);
    EXPECT_EQ(sim::probe_main({"iscan", "path="}, out, err), 2);
    EXPECT_EQ(sim::probe_main({"nosuchdriver"}, out, err), 2);
}

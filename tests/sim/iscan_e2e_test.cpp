// ISCAN end to end: adaptor <-> real pty <-> emulator, checked against the
// emulator's ground truth; every fault flag; absent device.
#include <gtest/gtest.h>

#include <cmath>

#include "e2e_util.h"
#include "iscan_emulator.h"

using namespace fovea;
using namespace fovea::test;

namespace {

sim::IscanEmuOptions emu(const std::string& link) {
    sim::IscanEmuOptions o;
    o.serial.link = link;
    o.serial.rate_hz = 240;
    o.serial.baud = 115200;
    o.observer.blink_rate_hz = 2; // blinks within a second
    o.observer.seed = 5;
    return o;
}

std::unique_ptr<Adaptor> adaptor(const std::string& link, int timeout_ms = 300) {
    return sim::make_adaptor(fmt::format("{{driver=\"iscan\", path=\"{}\", rate_hz=240, timeout_ms={}, "
                                         "pupil_scale=0.1, words=[\"por_h\",\"por_v\",\"pupil_d\",\"por_h2\",\"por_v2\",\"pupil_d2\"]}}",
                                         link, timeout_ms));
}

} // namespace

TEST(IscanE2E, CleanStreamMatchesGroundTruthIncludingTrackLoss) {
    std::string link = unique_path("iscan");
    auto o = emu(link);
    o.serial.truth_path = link + ".truth";
    sim::IscanEmulator e(o);
    e.start();
    Running r(adaptor(link));
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    sleep_ms(1200);
    b.finish();
    auto truth = read_jsonl(o.serial.truth_path);
    ASSERT_GT(truth.size(), 200u);
    // What the emulator wrote may still be in the pty: wait for it before stopping the adaptor.
    r.wait_for_gaze(truth.size() - 2, 5000);
    r.finish();
    auto m = match_iscan_truth(r.gaze, truth);
    EXPECT_EQ(m.unmatched, "") << "a published sample matches no truth record";
    EXPECT_GE(m.matched, truth.size() - 2) << "clean stream: at most the last records may be cut";
    EXPECT_GT(m.blinks, 0u) << "the model blinked; all-zero words must publish BLINK, not (0,0)";
    EXPECT_EQ(r.lost_events(), 0u);
    EXPECT_TRUE(r.has_status("streaming"));
    // Arrival stamps are CLOCK_MONOTONIC, stamped per read: records that
    // arrive in one read (the host fell behind) share it; never decrease.
    for (size_t i = 1; i < r.gaze.size(); ++i) EXPECT_GE(r.gaze[i].h.t_host_ns, r.gaze[i - 1].h.t_host_ns);
    unlink(o.serial.truth_path.c_str());
}

TEST(IscanE2E, GarbageAndDroppedBytesNeverCorruptASample) {
    std::string link = unique_path("iscan-garbage");
    auto o = emu(link);
    o.serial.truth_path = link + ".truth";
    o.serial.faults.garbage_start = 57;
    o.serial.faults.garbage_every_s = 0.2;
    o.serial.faults.drop_every = 25;
    sim::IscanEmulator e(o);
    e.start();
    Running r(adaptor(link));
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    sleep_ms(1200);
    b.finish();
    r.finish();
    auto truth = read_jsonl(o.serial.truth_path);
    auto m = match_iscan_truth(r.gaze, truth);
    EXPECT_EQ(m.unmatched, "") << "a published sample matches no truth record";
    EXPECT_GT(m.matched, truth.size() * 8 / 10);
    EXPECT_LT(m.matched, truth.size()) << "dropped-byte records must be discarded";
    unlink(o.serial.truth_path.c_str());
}

TEST(IscanE2E, StallIsLostThenResumes) {
    std::string link = unique_path("iscan-stall");
    auto o = emu(link);
    o.serial.faults.stall_at_s = 0.3;
    o.serial.faults.stall_ms = 700;
    sim::IscanEmulator e(o);
    e.start();
    Running r(adaptor(link, 300));
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    sleep_ms(1100); // the stall is over at 1.0 s
    // Samples written before the stall (0.3 s at 240 Hz: ~72) and after it.
    const bool resumed = r.wait_for_gaze(100, 5000);
    b.finish();
    r.finish();
    EXPECT_GE(r.lost_events(), 1u);
    EXPECT_TRUE(resumed) << "samples did not resume after the stall without a restart: " << r.sink.gazes();
}

TEST(IscanE2E, DisconnectAndReconnectResumes) {
    std::string link = unique_path("iscan-disc");
    auto o = emu(link);
    o.serial.faults.disconnect_at_s = 0.3;
    o.serial.faults.reconnect_ms = 400;
    sim::IscanEmulator e(o);
    e.start();
    Running r(adaptor(link));
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    sleep_ms(1500);
    b.finish();
    r.finish();
    EXPECT_GE(r.lost_events(), 1u);
    // Samples on both sides of the outage.
    ASSERT_FALSE(r.gaze.empty());
    int64_t gap = 0;
    for (size_t i = 1; i < r.gaze.size(); ++i) gap = std::max(gap, r.gaze[i].h.t_host_ns - r.gaze[i - 1].h.t_host_ns);
    // The 400 ms outage, less whatever read delay the host added before it.
    EXPECT_GT(gap, 100'000'000);
    EXPECT_GT(r.gaze.back().h.t_host_ns - r.gaze.front().h.t_host_ns, 900'000'000);
}

TEST(IscanE2E, WrongBaudYieldsNoSamplesAndAnError) {
    std::string link = unique_path("iscan-baud");
    auto o = emu(link);
    o.serial.faults.wrong_baud = true;
    sim::IscanEmulator e(o);
    e.start();
    Running r(adaptor(link, 300));
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    sleep_ms(900);
    b.finish();
    r.finish();
    EXPECT_EQ(r.sink.gazes(), 0u);
    EXPECT_GE(r.lost_events(), 1u);
    EXPECT_TRUE(r.has_status(std::to_string(EPROTO)) || r.has_status(std::to_string(ETIMEDOUT)));
}

TEST(IscanE2E, AbsentDeviceFailsOpenCleanly) {
    auto a = adaptor("/tmp/fovea-no-such-tty");
    try {
        a->open();
        FAIL() << "open() must throw";
    } catch (const DeviceError& e) {
        EXPECT_NE(std::string(e.what()).find("/tmp/fovea-no-such-tty"), std::string::npos);
        EXPECT_EQ(e.code(), uint32_t(ENOENT));
    }
}

TEST(IscanE2E, ConfigErrorsNameTheKey) {
    EXPECT_THROW(sim::make_adaptor("{driver=\"iscan\", path=\"x\"}"), ConfigError);
    try {
        sim::make_adaptor("{driver=\"iscan\", path=\"x\", words=[\"a\"], rat=3}");
        FAIL();
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("'rat'"), std::string::npos) << e.what();
    }
}

TEST(IscanE2E, UsbGateKeepsAnAbsentUsbSerialAdaptorDown) {
    // A configured VID:PID that is not on the bus: open() fails cleanly with
    // ENODEV naming the device (libusb hotplug or polling decides presence).
    std::string link = unique_path("iscan-usb");
    sim::IscanEmulator e(emu(link));
    e.start();
    auto a = sim::make_adaptor(fmt::format("{{driver=\"iscan\", path=\"{}\", usb=\"dead:beef\", words=[\"por_h\"]}}", link));
    try {
        a->open();
        FAIL() << "open() must fail while the USB device is absent";
    } catch (const DeviceError& ex) {
        EXPECT_EQ(ex.code(), uint32_t(ENODEV));
        EXPECT_NE(std::string(ex.what()).find("dead:beef"), std::string::npos) << ex.what();
    }
    EXPECT_THROW(sim::make_adaptor("{driver=\"iscan\", path=\"x\", usb=\"12345\", words=[\"a\"]}"), ConfigError);
}

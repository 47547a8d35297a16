// What the configuration loader refuses (issue 11): numbers that are not
// finite (NaN passed every range check), a bind address the daemon cannot use
// (--check-config once accepted it), device names with control characters;
// and log lines that carry such text escape it. Also which head.world
// streams a configuration gets.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "config.h"
#include "config_check.h"
#include "device_set.h"
#include "foundation/escape.h"
#include "fovea_seat.h"
#include "log.h"

using namespace fovea;
using namespace std::literals;

namespace {

// The error parse_config + build_devices raise for text, "" when it passes.
std::string refusal(const std::string& text) {
    try {
        DaemonConfig cfg = parse_config(text, "t.toml");
        (void)build_devices(cfg);
        return "";
    } catch (const ConfigError& e) {
        return e.what();
    }
}

const char* kIscan = "[[device]]\nname = \"eye\"\ndriver = \"iscan\"\npath = \"/dev/null\"\nwords = [\"por_h\", \"por_v\"]\n";

} // namespace

TEST(Config, NumbersThatAreNotFiniteAreRefusedWithTheirKey) {
    for (const char* v : {"nan", "+nan", "-nan", "inf", "-inf"}) {
        SCOPED_TRACE(v);
        EXPECT_NE(refusal(std::string(kIscan) + "rate_hz = " + v + "\n").find("key 'rate_hz': "), std::string::npos);
        EXPECT_NE(refusal(std::string("[screen]\nwidth_px = ") + v + "\n").find("key 'width_px': "), std::string::npos);
        EXPECT_NE(refusal(std::string("[filter]\nbeta_per_deg = ") + v + "\n").find("t.toml:2:16: key 'beta_per_deg'"),
                  std::string::npos);
        EXPECT_NE(refusal(std::string("[vergence]\ntracker_offset_m = [0, ") + v + ", 0]\n").find("tracker_offset_m"),
                  std::string::npos);
        EXPECT_NE(refusal(std::string(kIscan) + "por_scale = [1, " + v + "]\n").find("key 'por_scale'"),
                  std::string::npos);
    }
    EXPECT_NE(refusal(std::string(kIscan) + "rate_hz = nan\n").find("nan is not a finite number"), std::string::npos);
    // Unbounded keys too: FOB's scale_in has no range, inf was taken.
    EXPECT_NE(refusal("[[device]]\ndriver = \"fob\"\npath = \"/dev/null\"\nscale_in = inf\n").find("key 'scale_in'"),
              std::string::npos);
    EXPECT_EQ(refusal(std::string(kIscan) + "rate_hz = 250\n"), "");
    EXPECT_EQ(refusal("[screen]\nwidth_px = 2560.0\n"), "");
}

TEST(Config, BindAddressesTheDaemonRefusesAreRefusedByTheCheckToo) {
    for (const char* bind : {"::1", "localhost", "127.0.0.1:80", "", "1.2.3"}) {
        SCOPED_TRACE(bind);
        const std::string text = std::string("[udp]\nbind = \"") + bind + "\"\n";
        EXPECT_NE(refusal(text).find("t.toml:2:8: key 'bind': udp bind address"), std::string::npos) << refusal(text);
        // Even with UDP off: a later reload that turns it on must not meet a bad address.
        EXPECT_NE(refusal(text + "enabled = false\n").find("is not an IPv4 address"), std::string::npos);
        char path[] = "/tmp/fovea-config-test-XXXXXX";
        int fd = mkstemp(path);
        ASSERT_GE(fd, 0);
        close(fd);
        std::ofstream(path) << text << "enabled = false\n";
        ConfigCheck c = check_config(path, "");
        unlink(path);
        ASSERT_EQ(c.errors.size(), 1u);
        EXPECT_NE(c.errors[0].find("is not an IPv4 address"), std::string::npos) << c.errors[0];
    }
    EXPECT_EQ(refusal("[udp]\nbind = \"0.0.0.0\"\n"), "");
}

TEST(Config, DeviceNamesAreLettersDigitsAndPunctuationOnly) {
    auto named = [](const std::string& toml_string) {
        return refusal("[[device]]\ndriver = \"synthetic\"\nname = " + toml_string + "\n");
    };
    for (const char* bad : {R"("a\u0000b")", R"("eye\u001b[31m")", R"("two\nlines")", R"("gaze@hmd")", R"("a b")",
                            R"("")", R"("é")", "\"abcdefghijklmnopqrstuvwxyz012345\""}) {
        SCOPED_TRACE(bad);
        const std::string err = named(bad);
        EXPECT_NE(err.find("key 'name': "), std::string::npos) << err;
        for (char c : err) EXPECT_FALSE(needs_escape(static_cast<unsigned char>(c))) << err;
    }
    EXPECT_NE(named(R"("eye\u001b[31m")").find(R"("eye\x1b[31m": device names are)"), std::string::npos);
    for (const char* good : {R"("raw-tracker")", R"("flock_a")", R"("eye.2")", "\"abcdefghijklmnopqrstuvwxyz01234\""})
        EXPECT_EQ(named(good), "") << good;
}

// A device that gets KIND@NAME streams (a non-primary source, an actuator) is
// refused when the stream table cannot carry its name: stream names are
// lowercase and at most 31 bytes. The refusal names the device and the rule
// (it once said "at most 31 bytes" for "gaze@HMD").
TEST(Config, ADeviceWithKindAtNameStreamsNeedsANameTheStreamTableCarries) {
    const std::string eye = "[[device]]\ndriver = \"synthetic\"\nname = \"eye\"\n";
    auto second = [&](const std::string& name) {
        return eye + "[[device]]\ndriver = \"synthetic\"\nname = \"" + name + "\"\n";
    };
    EXPECT_EQ(refusal("[[device]]\ndriver = \"synthetic\"\nname = \"HMD\"\n"), "") << "a primary's streams are classic";
    EXPECT_EQ(refusal(second("hmd")), "");

    const std::string caps = refusal(second("HMD"));
    EXPECT_NE(caps.find("t.toml:6:8: key 'name': device \"HMD\" gets KIND@HMD streams, but stream name \"gaze@HMD\": "
                        "the device part after '@' may hold only a-z 0-9 _ . - (not 'H'); give the device a lowercase "
                        "name"),
              std::string::npos)
        << caps;
    EXPECT_EQ(caps.find("31"), std::string::npos) << caps;
    EXPECT_NE(refusal("[[device]]\ndriver = \"synthetic_actuator\"\nname = \"Arm\"\n")
                  .find("\"actuator.state@Arm\": the device part"),
              std::string::npos);

    const std::string name27(27, 'a'); // "gaze@" + 27 = 32 bytes
    const std::string len = refusal(second(name27));
    EXPECT_NE(len.find("is 32 bytes, at most 31; shorten the device name"), std::string::npos) << len;
    EXPECT_EQ(refusal(second(name27.substr(1))), "");

    // fovead --check-config reads a file through the same rules.
    char path[] = "/tmp/fovea-config-test-XXXXXX";
    int fd = mkstemp(path);
    ASSERT_GE(fd, 0);
    close(fd);
    std::ofstream(path) << second("HMD");
    ConfigCheck c = check_config(path, "");
    unlink(path);
    ASSERT_EQ(c.errors.size(), 1u);
    EXPECT_NE(c.errors[0].find("device \"HMD\" gets KIND@HMD streams"), std::string::npos) << c.errors[0];
}

TEST(Log, ControlCharactersAreEscapedSoALineStaysOneLine) {
    EXPECT_EQ(escape_control("a\0b\x1b[2J\nfake\r\t\x7f" "\xc3\xa9"sv), "a\\x00b\\x1b[2J\\nfake\\r\\t\\x7f\xc3\xa9");
    testing::internal::CaptureStderr();
    log_warn("device said {}", "ok\nfovead: error: forged\x1b]0;x\x07"sv);
    const std::string got = testing::internal::GetCapturedStderr();
    EXPECT_EQ(got, "fovead: warning: device said ok\\nfovead: error: forged\\x1b]0;x\\x07\n");
}

// head.world: the primary head source's always; another head source's when
// its derived asks (as for a non-primary eye source's derived streams).
TEST(Config, HeadWorldStreamsFollowTheDerivedRules) {
    const std::string fob_a = "[[device]]\nname = \"a\"\ndriver = \"fob\"\npath = \"/dev/null\"\n";
    auto fob_b = [](const std::string& extra) {
        return "[[device]]\nname = \"b\"\ndriver = \"fob\"\npath = \"/dev/null\"\n" + extra;
    };
    auto names = [](const std::string& text) {
        DevicePlan p = build_devices(parse_config(text, "t.toml"));
        std::vector<std::string> out;
        for (size_t i = FOVEA_STREAM_COUNT; i < p.streams.size(); ++i) out.push_back(p.streams[i].name);
        for (const StreamSpec& s : p.streams) {
            if (s.name.rfind("head.world", 0) == 0) {
                EXPECT_EQ(s.record_type, FOVEA_REC_HEAD_WORLD) << s.name;
            }
        }
        return out;
    };
    EXPECT_EQ(names(fob_a), (std::vector<std::string>{"head.world"}));
    EXPECT_EQ(names(fob_a + fob_b("")), (std::vector<std::string>{"head.world", "head_pose@b"}));
    EXPECT_EQ(names(fob_a + fob_b("derived = [\"head.world\"]\n")),
              (std::vector<std::string>{"head.world", "head_pose@b", "head.world@b"}));
    EXPECT_EQ(names(kIscan), (std::vector<std::string>{"gaze.predicted"})) << "no head source, no head.world";
    EXPECT_NE(refusal(fob_a + "derived = [\"head.world\"]\n").find("primary head source: its head.world exists already"),
              std::string::npos);
    EXPECT_NE(std::string(refusal(std::string(kIscan) + "primary = false\nderived = [\"head.world\"]\n"))
                  .find("not a head source"),
              std::string::npos);
    EXPECT_NE(refusal("[vergence]\ntransmitter = \"seat\"\n" + fob_a).find("needs a seat device"), std::string::npos);
}

// [daemon] cpu_wake_latency_us: an integer the kernel's s32 holds, 0 to 1 s; absent = no request.
TEST(Config, CpuWakeLatencyIsAnIntegerFromZeroToOneSecond) {
    EXPECT_FALSE(parse_config("", "t.toml").daemon.cpu_wake_latency_us.has_value());
    EXPECT_EQ(parse_config("[daemon]\ncpu_wake_latency_us = 0\n", "t.toml").daemon.cpu_wake_latency_us, 0);
    EXPECT_EQ(parse_config("[daemon]\ncpu_wake_latency_us = 1000000\n", "t.toml").daemon.cpu_wake_latency_us,
              1'000'000);
    const std::pair<const char*, const char*> bad[] = {
        {"-1", "t.toml:2:23: key 'cpu_wake_latency_us': -1 is out of range [0, 1000000]"},
        {"1000001", "key 'cpu_wake_latency_us': 1000001 is out of range [0, 1000000]"},
        {"4294967296", "key 'cpu_wake_latency_us': integer out of range"},
        {"2.5", "key 'cpu_wake_latency_us': expected an integer"},
        {"\"0\"", "key 'cpu_wake_latency_us': expected an integer"},
        {"true", "key 'cpu_wake_latency_us': expected an integer"},
    };
    for (auto [value, want] : bad) {
        SCOPED_TRACE(value);
        const std::string err = refusal(std::string("[daemon]\ncpu_wake_latency_us = ") + value + "\n");
        EXPECT_NE(err.find(want), std::string::npos) << err;
    }
    EXPECT_NE(refusal("[daemon]\ncpu_wake_latency = 0\n").find("t.toml:2:1: key 'cpu_wake_latency': unknown key in "
                                                               "[daemon]"),
              std::string::npos);
    EXPECT_NE(refusal("daemon = 0\n").find("key 'daemon': expected a table"), std::string::npos);
}

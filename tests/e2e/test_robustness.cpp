// A slow reader loses records without delaying the writer; a daemon restart
// under a client is followed; malformed datagrams, garbage control lines and
// bad configurations get clear errors while well-behaved clients lose nothing.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <thread>

#include "daemon_process.h"
#include "fovea/fovea.hpp"
#include "scripted.h"

using namespace fovea::test;
using namespace std::chrono_literals;

namespace {

double measured_rate(DaemonProcess& d) {
    auto st = d.status();
    return st["devices"][0]["measured_rate_hz"].get<double>();
}

int udp_socket_to(int port, sockaddr_in& a) {
    int s = socket(AF_INET, SOCK_DGRAM, 0);
    a = {};
    a.sin_family = AF_INET;
    a.sin_port = htons(uint16_t(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    return s;
}

} // namespace

TEST(Robustness, SlowReaderIsToldItsLossAndNeverDelaysTheWriter) {
    // The reader stops reading until the writer has lapped it by more than a
    // ring (8192 slots, ~2 s at 4 kHz): the writer never waited for it.
    DaemonProcess d(scripted_config(4000));
    fovea::Client c(d.runtime());
    auto r = c.reader<fovea_gaze_sample>(FOVEA_STREAM_GAZE);
    ASSERT_TRUE(r.wait(5s));
    const auto newest = r.latest();
    ASSERT_TRUE(newest.has_value());
    const uint64_t cursor0 = newest->h.seq + 1; // latest() moved the cursor past it
    const uint64_t slots = c.header().streams[FOVEA_STREAM_GAZE].slot_count;
    auto write_seq = [&] { return c.header().streams[FOVEA_STREAM_GAZE].write_seq; };
    ASSERT_TRUE(eventually([&] { return write_seq() >= cursor0 + slots + 2000; }, 30s))
        << "the writer did not lap a reader that stopped reading: " << write_seq() - cursor0 << " records";
    const uint64_t end = write_seq();
    std::vector<fovea_gaze_sample> buf(2 * slots);
    uint64_t lost = 0;
    auto got = r.read_new(buf, &lost);
    ASSERT_FALSE(got.empty()) << "the newest ring-full should still be readable";
    for (size_t i = 1; i < got.size(); ++i) ASSERT_EQ(got[i].h.seq, got[i - 1].h.seq + 1);
    // Exact accounting: each record since the cursor is read or counted lost, once.
    EXPECT_EQ(got.front().h.seq, cursor0 + lost) << "the loss count is not the gap before the first record read";
    EXPECT_EQ(lost + got.size(), got.back().h.seq + 1 - cursor0);
    EXPECT_GE(got.back().h.seq + 1, end) << "the read stopped short of the newest record";
    // Everything a ring older than `end` was overwritten before the read began;
    // the writer may overwrite a few more during it (host stalls: allow a quarter ring).
    EXPECT_GE(lost, end - cursor0 - slots);
    EXPECT_LE(got.size(), slots);
    EXPECT_GE(got.size(), slots * 3 / 4) << "the newest ring-full should still be readable";
}

TEST(Robustness, DaemonRestartUnderAClientIsFollowed) {
    DaemonProcess d(scripted_config(500));
    fovea::Client c(d.runtime());
    c.subscribe(FOVEA_STREAM_GAZE_FILTERED);
    auto r = c.reader<fovea_gaze_sample>(FOVEA_STREAM_GAZE_FILTERED);
    ASSERT_TRUE(r.wait(1s));
    uint64_t gen1 = c.generation();
    for (int sig : {SIGTERM, SIGKILL}) {
        SCOPED_TRACE(sig == SIGTERM ? "clean stop" : "crash");
        d.stop(sig);
        d.start();
        // The reader reattaches, redeclares its need (filtered gaze flows
        // again only if it did) and reads the new daemon's records from seq 0.
        fovea_gaze_sample buf[64];
        bool resumed = eventually([&] {
            r.wait(100ms);
            auto got = r.read_new(buf);
            return !got.empty() && c.generation() != gen1;
        }, 5s);
        EXPECT_TRUE(resumed);
        EXPECT_NE(c.generation(), gen1);
        gen1 = c.generation();
        EXPECT_EQ(d.status()["streams"][FOVEA_STREAM_GAZE_FILTERED]["demand"], 1);
    }
}

TEST(Robustness, MalformedDatagramsAreIgnoredAndSubscribersLoseNothing) {
    DaemonProcess d(scripted_config(1000));
    fovea_udp_options o{};
    o.port = uint16_t(d.udp_port());
    o.stream_mask = 1u << FOVEA_STREAM_GAZE;
    fovea::UdpSubscriber good(o);
    sockaddr_in a;
    int s = udp_socket_to(d.udp_port(), a);
    std::mt19937 rng(7);
    std::atomic<bool> done{false};
    std::thread attacker([&] {
        uint8_t junk[1500];
        for (int i = 0; i < 3000 && !done; ++i) {
            size_t n = rng() % sizeof junk;
            for (size_t k = 0; k < n; ++k) junk[k] = uint8_t(rng());
            if (i % 3 == 0 && n >= sizeof(fovea_dgram_header)) { // valid magic, broken rest
                fovea_dgram_header h{};
                h.magic = FOVEA_DGRAM_MAGIC;
                h.version = FOVEA_PROTOCOL_VERSION;
                h.kind = uint16_t(rng() % 8);
                std::memcpy(junk, &h, sizeof h);
            }
            sendto(s, junk, n, 0, reinterpret_cast<sockaddr*>(&a), sizeof a);
            if (i % 50 == 0) std::this_thread::sleep_for(1ms);
        }
    });
    uint64_t last = 0, records = 0;
    bool first = true;
    auto until = std::chrono::steady_clock::now() + 1500ms;
    while (std::chrono::steady_clock::now() < until) {
        auto b = good.recv(200ms);
        ASSERT_TRUE(b.has_value()) << "the well-behaved subscriber starved";
        for (auto& rec : b->as<fovea_gaze_sample>()) {
            if (!first) {
                EXPECT_EQ(rec.h.seq, last + 1);
            }
            first = false;
            last = rec.h.seq;
            ++records;
        }
    }
    done = true;
    attacker.join();
    close(s);
    EXPECT_EQ(good.lost(), 0u);
    EXPECT_GT(records, 1000u);
    EXPECT_GT(d.status()["udp"]["bad_datagrams"].get<uint64_t>(), 100u);
}

TEST(Robustness, GarbageControlLinesGetErrorsAndTheConnectionCarriesOn) {
    DaemonProcess d(scripted_config(250));
    Control c(d.runtime());
    auto err = [&](const std::string& line, const std::string& needle) {
        c.send_raw(line + "\n");
        auto j = nlohmann::json::parse(c.read_line());
        EXPECT_EQ(j["ok"], false) << line.substr(0, 80);
        EXPECT_NE(j["error"].get<std::string>().find(needle), std::string::npos) << j.dump();
    };
    err("this is not json", "not valid JSON");
    err("[1,2,3]", "\"cmd\"");
    err("{\"cmd\":42}", "\"cmd\"");
    err("{\"cmd\":\"frobnicate\"}", "unknown cmd");
    err("{\"cmd\":\"subscribe\"}", "streams");
    err("{\"cmd\":\"subscribe\",\"streams\":[\"nope\"]}", "unknown stream");
    err("{\"cmd\":\"subscribe\",\"streams\":[99]}", "bad stream");
    err(std::string(200000, 'x'), "longer than");
    std::string bin_junk;
    for (int i = 0; i < 256; ++i) bin_junk.push_back(char(i == '\n' ? 0 : i));
    err(bin_junk, "not valid JSON");
    auto ok = c.request({{"cmd", "status"}});
    EXPECT_EQ(ok["ok"], true);
    EXPECT_EQ(ok["devices"][0]["state"], "streaming");
}

TEST(Robustness, BadConfigurationsNameFileLineAndKeyAndExit2) {
    TempDir t;
    struct Case {
        std::string toml, needle;
    } cases[] = {
        {"[udp]\nprot = 4747\n", ":2:1: key 'prot': unknown key in [udp]"},
        {"[udp]\nport = \"x\"\n", ":2:8: key 'port': expected an integer"},
        {"[udp]\nport = 70000\n", "key 'port': 70000 is out of range"},
        {"[[device]]\ndriver = \"nonesuch\"\n", "key 'driver': unknown driver \"nonesuch\""},
        {"[[device]]\ndriver = \"synthetic\"\nrate_hz = -5\n", ":3:11: key 'rate_hz'"},
        {"[[device]]\ndriver = \"synthetic\"\nmode = \"scripted\"\n", "needs a 'script'"},
        {"[screen\nwidth_px = 3\n", ":1:"},
        {"[[device]]\nname=\"a\"\ndriver=\"synthetic\"\nprimary=true\n[[device]]\nname=\"b\"\ndriver=\"synthetic\"\n"
         "primary=true\n",
         ":8:9: key 'primary': \"a\" and \"b\" are both marked primary eye sources"},
    };
    for (auto& c : cases) {
        std::string path = t.file("bad.toml", c.toml);
        auto [code, out] = run_fovead({"--config", path, "--runtime-dir", t.path + "/run"});
        EXPECT_EQ(code, 2) << c.toml << out;
        EXPECT_NE(out.find(path), std::string::npos) << out;
        EXPECT_NE(out.find(c.needle), std::string::npos) << "wanted '" << c.needle << "' in: " << out;
    }
    auto [code, out] = run_fovead({"--config", t.path + "/missing.toml"});
    EXPECT_EQ(code, 2);
    EXPECT_NE(out.find("cannot open"), std::string::npos);
}

TEST(Robustness, ReloadOnSighupAppliesGoodConfigsAndKeepsServingOnBadOnes) {
    DaemonProcess d(scripted_config(250));
    EXPECT_TRUE(eventually([&] { return std::abs(measured_rate(d) - 250) < 60; }, 4s));
    d.rewrite_config(scripted_config(1000));
    d.signal(SIGHUP);
    EXPECT_TRUE(eventually([&] { return std::abs(measured_rate(d) - 1000) < 250; }, 4s)) << measured_rate(d);
    ASSERT_TRUE(eventually([&] { return d.log().find("configuration reloaded") != std::string::npos; }, 10s));
    d.rewrite_config("[udp]\nport = \"broken\"\n");
    d.signal(SIGHUP);
    // Wait for the daemon to have handled the signal, then check it kept the
    // running configuration and its devices: records keep coming after it.
    ASSERT_TRUE(eventually([&] { return d.log().find("reload failed") != std::string::npos; }, 10s)) << d.log();
    EXPECT_NE(d.log().find("key 'port'"), std::string::npos) << d.log();
    fovea::Client c(d.runtime());
    auto gaze_seq = [&] { return c.header().streams[FOVEA_STREAM_GAZE].write_seq; };
    const uint64_t after_failure = gaze_seq();
    EXPECT_TRUE(eventually([&] { return gaze_seq() >= after_failure + 500; }, 10s))
        << "the devices stopped publishing after a failed reload";
    auto st = d.status();
    EXPECT_EQ(st["devices"][0]["state"], "streaming");
    EXPECT_EQ(st["devices"][0]["nominal_rate_hz"], 1000.0);
    // The same through the control socket, with the error in the answer.
    auto r = d.request({{"cmd", "reload"}});
    EXPECT_EQ(r["ok"], false);
    EXPECT_NE(r["error"].get<std::string>().find("key 'port'"), std::string::npos);
}

TEST(Robustness, ScriptFilesAreReadAndTheirErrorsNameTheLine) {
    TempDir t;
    t.file("path.txt", "# x y dwell_ms [depth_m]\n0.25 0.5 300\n0.75 0.3 300 1.5\n");
    t.file("bad.txt", "0.25 0.5 300\n0.75 oops 300\n");
    std::string good = t.file("good.toml", "[[device]]\ndriver = \"synthetic\"\nmode = \"scripted\"\nscript_file = \"path.txt\"\n");
    auto [code, out] = run_fovead({"--check-config", "--config", good});
    EXPECT_EQ(code, 0) << out;
    std::string bad = t.file("bad.toml", "[[device]]\ndriver = \"synthetic\"\nmode = \"scripted\"\nscript_file = \"bad.txt\"\n");
    std::tie(code, out) = run_fovead({"--check-config", "--config", bad});
    EXPECT_EQ(code, 2);
    EXPECT_NE(out.find("bad.txt:2: expected 'x y dwell_ms [depth_m]'"), std::string::npos) << out;
}

TEST(Robustness, ShippedExampleConfigurationIsValid) {
    auto [code, out] = run_fovead({"--check-config", "--config", std::string(FOVEA_SOURCE_DIR) + "/config/fovead.example.toml"});
    EXPECT_EQ(code, 0) << out;
    EXPECT_NE(out.find("ok (1 device)"), std::string::npos) << out;
}

TEST(Robustness, OneDaemonPerRuntimeFolder) {
    DaemonProcess d(scripted_config(250));
    auto [code, out] = run_fovead({"--runtime-dir", d.runtime()});
    EXPECT_EQ(code, 1);
    EXPECT_NE(out.find("already runs in"), std::string::npos) << out;
    EXPECT_EQ(d.request({{"cmd", "ping"}})["ok"], true);
}

// Each device's thread and the UDP publisher carry names (top -H, ps -L,
// taskset by name): "dev:" and the device's name, cut to the kernel's 15 bytes.
TEST(Robustness, DaemonThreadsAreNamed) {
    DaemonProcess d(scripted_config(250, "\n[[device]]\nname = \"a-long-device-name\"\ndriver = \"synthetic\"\n"));
    std::vector<std::string> names;
    for (const auto& t : std::filesystem::directory_iterator("/proc/" + std::to_string(d.pid()) + "/task")) {
        std::string n = read_file(t.path() / "comm");
        if (!n.empty() && n.back() == '\n') n.pop_back();
        names.push_back(n);
    }
    auto has = [&](const std::string& n) { return std::find(names.begin(), names.end(), n) != names.end(); };
    EXPECT_TRUE(has("dev:scripted")) << ::testing::PrintToString(names);
    EXPECT_TRUE(has("dev:a-long-devi")) << ::testing::PrintToString(names);
    EXPECT_TRUE(has("udp-publisher")) << ::testing::PrintToString(names);
}

// The fixtures' own rule: what spawn() starts gets SIGTERM when the process
// that started it dies, so a test binary killed mid-run (piped into head, a
// ctest timeout) leaves no daemon reading later tests' ptys.
TEST(Robustness, ASpawnedProcessDiesWithTheTestThatStartedIt) {
    int p[2];
    ASSERT_EQ(pipe(p), 0);
    const pid_t starter = fork();
    if (starter == 0) {
        const pid_t child = spawn({"/bin/sleep", "30"}, "/dev/null");
        (void)!write(p[1], &child, sizeof child);
        _exit(0); // no teardown: as if killed
    }
    pid_t child = -1;
    ASSERT_EQ(read(p[0], &child, sizeof child), ssize_t(sizeof child));
    close(p[0]);
    close(p[1]);
    waitpid(starter, nullptr, 0);
    auto gone = [&] { // exited, or a zombie its new parent has not reaped yet
        std::ifstream st("/proc/" + std::to_string(child) + "/stat");
        std::string s((std::istreambuf_iterator<char>(st)), {});
        return s.empty() || s.substr(s.rfind(')') + 2, 1) == "Z";
    };
    EXPECT_TRUE(eventually(gone, 10s)) << "pid " << child << " outlived its starter";
    if (!gone()) kill(child, SIGKILL);
}

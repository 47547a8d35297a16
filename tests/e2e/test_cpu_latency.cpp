// [daemon] cpu_wake_latency_us through a real fovead and the kernel's own
// PM QoS device: the request is in force while the daemon runs (the
// aggregate read back from /dev/cpu_dma_latency is at most the value, and the
// daemon holds the device open), a reload changes or drops it, it ends with
// the process, and a daemon that may not open the device (a second,
// unprivileged uid) warns and serves on. Other processes may hold requests of
// their own (the latency benchmarks hold 0), so each test requests a value of
// its own and compares with what it can know; root is needed to read the device.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <grp.h>
#include <pwd.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include "daemon_process.h"
#include "foundation/cpu_latency_qos.h"

using namespace fovea::test;

namespace {

const char* kDevice = fovea::kCpuLatencyDevice;

// The smallest request any process holds, or nothing when it cannot be read.
std::optional<int32_t> aggregate() {
    const int64_t v = fovea::read_cpu_latency();
    return v >= 0 ? std::optional<int32_t>(int32_t(v)) : std::nullopt;
}

// How many of pid's descriptors are open on the device.
int descriptors_on_device(pid_t pid) {
    int n = 0;
    const std::string dir = "/proc/" + std::to_string(pid) + "/fd";
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        std::error_code ec;
        if (std::filesystem::read_symlink(e.path(), ec) == kDevice) ++n;
    }
    return n;
}

std::string config(const std::string& daemon_table) {
    return daemon_table + "[udp]\nenabled = false\n\n[[device]]\nname = \"eye\"\ndriver = \"synthetic\"\n";
}

std::string requesting(int us) { return config("[daemon]\ncpu_wake_latency_us = " + std::to_string(us) + "\n"); }

const char* kUnreadable = "/dev/cpu_dma_latency is absent or not readable: reading the PM QoS aggregate needs root";

} // namespace

TEST(CpuLatencyE2E, FoveadHoldsTheRequestWhileItRunsAndNotAfter) {
    const auto before = aggregate();
    if (!before) GTEST_SKIP() << kUnreadable;
    constexpr int32_t kMine = 7;
    DaemonProcess d(requesting(kMine));
    EXPECT_EQ(d.status()["daemon"]["cpu_wake_latency"],
              (nlohmann::json{{"requested_us", kMine}, {"held", true}, {"device", kDevice}}));
    EXPECT_EQ(descriptors_on_device(d.pid()), 1);
    EXPECT_LE(*aggregate(), kMine) << "the kernel has the request";
    EXPECT_NE(d.log().find("cpu wake latency: holding 7 µs through /dev/cpu_dma_latency"), std::string::npos)
        << d.log();
    EXPECT_EQ(d.stop(), 0);
    if (*before != kMine) {
        EXPECT_NE(*aggregate(), kMine) << "the request went with the process";
    }
}

TEST(CpuLatencyE2E, AReloadChangesTheRequestAndRemovingTheKeyDropsIt) {
    const auto before = aggregate();
    if (!before) GTEST_SKIP() << kUnreadable;
    constexpr int32_t kFirst = 6, kSecond = 4;
    DaemonProcess d(requesting(kFirst));
    EXPECT_LE(*aggregate(), kFirst);
    d.rewrite_config(requesting(kSecond));
    ASSERT_EQ(d.request({{"cmd", "reload"}})["ok"], true);
    EXPECT_EQ(d.status()["daemon"]["cpu_wake_latency"]["requested_us"], kSecond);
    EXPECT_EQ(descriptors_on_device(d.pid()), 1) << "the new value went to the descriptor already held";
    EXPECT_LE(*aggregate(), kSecond);

    d.rewrite_config(config(""));
    d.signal(SIGHUP); // the same reload, by signal
    ASSERT_TRUE(eventually([&] { return d.status()["daemon"]["cpu_wake_latency"]["requested_us"].is_null(); }));
    EXPECT_EQ(d.status()["daemon"]["cpu_wake_latency"],
              (nlohmann::json{{"requested_us", nullptr}, {"held", false}, {"device", kDevice}}));
    EXPECT_EQ(descriptors_on_device(d.pid()), 0);
    if (*before != kSecond) {
        EXPECT_NE(*aggregate(), kSecond) << "the dropped request is gone while fovead runs";
    }
    EXPECT_TRUE(eventually([&] { return d.status()["devices"][0]["state"] == "streaming"; })) << "and it serves";
}

// The service user without the udev rule of docs/service.md: a warning, no request, the daemon serves.
TEST(CpuLatencyE2E, ADaemonThatMayNotOpenTheDeviceWarnsAndServes) {
    if (geteuid() != 0 || !getpwnam("nobody") || !getgrnam("nogroup") || access("/usr/bin/setpriv", X_OK) != 0)
        GTEST_SKIP() << "needs root, setpriv and the nobody/nogroup ids to run fovead as a second uid";
    struct stat st{};
    if (stat(kDevice, &st) != 0 || (st.st_mode & S_IWOTH))
        GTEST_SKIP() << kDevice << " is absent or writable by anyone: nothing to refuse nobody";
    TempDir t;
    chmod(t.path.c_str(), 0755);
    const std::string cfg = t.file("fovead.toml", requesting(3)), run = t.path + "/run", log = t.path + "/fovead.log";
    chmod(cfg.c_str(), 0644);
    mkdir(run.c_str(), 0750);
    ASSERT_EQ(chown(run.c_str(), getpwnam("nobody")->pw_uid, getgrnam("nogroup")->gr_gid), 0);
    const pid_t pid = spawn({"/usr/bin/setpriv", "--reuid=nobody", "--regid=nogroup", "--clear-groups", bin("fovead"),
                             "--config", cfg, "--runtime-dir", run},
                            log);
    auto status = [&] { return Control(run).request({{"cmd", "status"}}); };
    const bool up = eventually(
        [&] {
            try {
                return status()["devices"][0]["state"] == "streaming";
            } catch (const std::exception&) {
                return false;
            }
        },
        std::chrono::seconds(10));
    nlohmann::json c = up ? status()["daemon"]["cpu_wake_latency"] : nlohmann::json();
    kill(pid, SIGTERM);
    int ws = 0;
    waitpid(pid, &ws, 0);
    ASSERT_TRUE(up) << "fovead as nobody did not serve: " << read_file(log);
    EXPECT_TRUE(WIFEXITED(ws) && WEXITSTATUS(ws) == 0) << read_file(log);
    EXPECT_EQ(c["requested_us"], 3);
    EXPECT_EQ(c["held"], false);
    const std::string why = std::string("cannot open /dev/cpu_dma_latency: ") + std::strerror(EACCES);
    EXPECT_EQ(c["error"].get<std::string>().rfind(why, 0), 0u) << c.dump();
    EXPECT_NE(read_file(log).find("warning: cpu_wake_latency_us = 3: " + why), std::string::npos) << read_file(log);
}

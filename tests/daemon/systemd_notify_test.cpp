// SystemdNotifier and take_activated_socket against real Unix sockets playing
// the service manager: what arrives on $NOTIFY_SOCKET, when the watchdog
// pings (driven by explicit clock values, not by sleeping), and which passed
// socket is taken.
#include <fcntl.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "systemd_notify.h"

namespace fovea {
namespace {

struct Manager { // the receiving end of $NOTIFY_SOCKET
    std::string path = "/tmp/fovea-notify-test-" + std::to_string(getpid());
    int fd = -1;
    Manager() {
        fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
        sockaddr_un a{};
        a.sun_family = AF_UNIX;
        std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
        unlink(path.c_str());
        EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
        setenv("NOTIFY_SOCKET", path.c_str(), 1);
    }
    ~Manager() {
        close(fd);
        unlink(path.c_str());
        unsetenv("NOTIFY_SOCKET");
        unsetenv("WATCHDOG_USEC");
        unsetenv("WATCHDOG_PID");
    }
    std::string next() { // "" when nothing is queued
        char buf[512];
        ssize_t n = recv(fd, buf, sizeof buf, 0);
        return n > 0 ? std::string(buf, size_t(n)) : std::string();
    }
};

TEST(SystemdNotify, ReadyStatusAndStoppingReachTheManager) {
    Manager m;
    SystemdNotifier n;
    ASSERT_TRUE(n.enabled());
    n.ready("running");
    EXPECT_EQ(m.next(), "READY=1\nSTATUS=running");
    n.reloading(true);
    EXPECT_EQ(m.next(), "RELOADING=1");
    n.reloading(false);
    EXPECT_EQ(m.next(), "READY=1");
    n.stopping();
    EXPECT_EQ(m.next(), "STOPPING=1");
    EXPECT_EQ(m.next(), "");
}

TEST(SystemdNotify, WatchdogPingsAtHalfTheInterval) {
    Manager m;
    setenv("WATCHDOG_USEC", "2000000", 1); // 2 s: a ping per second
    setenv("WATCHDOG_PID", std::to_string(getpid()).c_str(), 1);
    SystemdNotifier n;
    ASSERT_EQ(n.watchdog_interval_ns(), 2'000'000'000);
    const int64_t t0 = 10'000'000'000;
    n.watchdog_tick(t0);
    EXPECT_EQ(m.next(), "WATCHDOG=1");
    n.watchdog_tick(t0 + 999'999'999); // the loop turns often; pings stay at one per second
    EXPECT_EQ(m.next(), "");
    n.watchdog_tick(t0 + 1'000'000'000);
    EXPECT_EQ(m.next(), "WATCHDOG=1");
    n.watchdog_tick(t0 + 1'500'000'000);
    EXPECT_EQ(m.next(), "");
}

TEST(SystemdNotify, WatchdogForAnotherPidIsNotOurs) {
    Manager m;
    setenv("WATCHDOG_USEC", "2000000", 1);
    setenv("WATCHDOG_PID", std::to_string(getpid() + 1).c_str(), 1);
    SystemdNotifier n;
    EXPECT_EQ(n.watchdog_interval_ns(), 0);
    n.watchdog_tick(10'000'000'000);
    EXPECT_EQ(m.next(), "");
}

TEST(SystemdNotify, WithoutAManagerNothingIsSent) {
    unsetenv("NOTIFY_SOCKET");
    SystemdNotifier n;
    EXPECT_FALSE(n.enabled());
    n.ready("running"); // must not fail or block
}

// Puts a listening socket bound to path at fd 3, as systemd passes it.
int listen_at_fd3(const std::string& path, int* saved) {
    *saved = fcntl(3, F_GETFD) >= 0 ? dup(3) : -1; // whatever the test runner had there
    int s = socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    unlink(path.c_str());
    EXPECT_EQ(bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    EXPECT_EQ(listen(s, 4), 0);
    if (s != 3) { // a free fd 3 is where socket() put it already
        EXPECT_EQ(dup2(s, 3), 3);
        close(s);
    }
    setenv("LISTEN_PID", std::to_string(getpid()).c_str(), 1);
    setenv("LISTEN_FDS", "1", 1);
    return 3;
}

void restore_fd3(int saved) {
    if (saved >= 0) {
        dup2(saved, 3);
        close(saved);
    }
}

TEST(SocketActivation, TakesThePassedSocketForItsPath) {
    std::string path = "/tmp/fovea-activation-test-" + std::to_string(getpid());
    int saved = -1;
    listen_at_fd3(path, &saved);
    int fd = take_activated_socket(path);
    EXPECT_EQ(fd, 3);
    EXPECT_EQ(getenv("LISTEN_FDS"), nullptr); // not inherited by children
    // It is the live listener: a client connects.
    int c = socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    EXPECT_EQ(connect(c, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    close(c);
    close(3);
    restore_fd3(saved);
    unlink(path.c_str());
}

TEST(SocketActivation, APassedSocketForAnotherPathIsAnError) {
    std::string path = "/tmp/fovea-activation-other-" + std::to_string(getpid());
    int saved = -1;
    listen_at_fd3(path, &saved);
    EXPECT_THROW(take_activated_socket("/run/fovea/control"), std::runtime_error);
    restore_fd3(saved);
    unlink(path.c_str());
}

TEST(SocketActivation, NothingPassedMeansBindItYourself) {
    unsetenv("LISTEN_PID");
    unsetenv("LISTEN_FDS");
    EXPECT_EQ(take_activated_socket("/run/fovea/control"), -1);
    setenv("LISTEN_PID", std::to_string(getpid() + 1).c_str(), 1); // for another process
    setenv("LISTEN_FDS", "1", 1);
    EXPECT_EQ(take_activated_socket("/run/fovea/control"), -1);
    unsetenv("LISTEN_PID");
    unsetenv("LISTEN_FDS");
}

} // namespace
} // namespace fovea

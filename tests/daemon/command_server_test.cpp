// CommandServer against hostile or careless clients (issue 11), over a real
// Unix SOCK_SEQPACKET socket and a real EventLoop, with the daemon's limits:
// one uid's idle connections cannot lock another uid out and are refused
// with the reason; a client that does not read its replies loses none of
// them, stops being read, and is closed after the stall time; a 250 Hz
// command stream next to such neighbours is served in full.
#include "command_server.h"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <algorithm>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "foundation/clock.h"

namespace {

using fovea::CommandServer;

fovea_command set_target(uint64_t seq) {
    fovea_command c{};
    c.magic = FOVEA_CMD_MAGIC;
    c.version = FOVEA_CMD_VERSION;
    c.op = FOVEA_CMD_SET_TARGET;
    c.size = sizeof c;
    c.axis_count = 1;
    c.client_seq = seq;
    std::strcpy(c.device, "arm");
    c.target[0] = double(seq % 20);
    return c;
}

// One byte carrying one file descriptor (SCM_RIGHTS), both ways.
struct FdMessage {
    char byte = 0;
    iovec iov{&byte, 1};
    alignas(cmsghdr) char ctl[CMSG_SPACE(sizeof(int))] = {};
    msghdr m{};
    FdMessage() {
        m.msg_iov = &iov;
        m.msg_iovlen = 1;
        m.msg_control = ctl;
        m.msg_controllen = sizeof ctl;
    }
    FdMessage(const FdMessage&) = delete;
};

bool send_fd(int sock, int fd) {
    FdMessage f;
    cmsghdr* cm = CMSG_FIRSTHDR(&f.m);
    cm->cmsg_level = SOL_SOCKET;
    cm->cmsg_type = SCM_RIGHTS;
    cm->cmsg_len = CMSG_LEN(sizeof(int));
    std::memcpy(CMSG_DATA(cm), &fd, sizeof fd);
    return sendmsg(sock, &f.m, 0) == 1;
}

// The descriptor a send_fd put on sock, or -1 (nothing there yet).
int recv_fd(int sock) {
    FdMessage f;
    int fd = -1;
    if (recvmsg(sock, &f.m, MSG_DONTWAIT) == 1 && CMSG_FIRSTHDR(&f.m))
        std::memcpy(&fd, CMSG_DATA(CMSG_FIRSTHDR(&f.m)), sizeof fd);
    return fd;
}

class CommandServerTest : public ::testing::Test {
protected:
    void SetUp() override {
        char tmpl[] = "/tmp/fovea-cmd-XXXXXX";
        ASSERT_TRUE(mkdtemp(tmpl));
        dir_ = tmpl;
        path_ = dir_ + "/command";
        server_ = std::make_unique<CommandServer>(
            loop_, path_,
            [](const fovea_command& c, const fovea::Peer&, uint64_t) {
                fovea_command_reply r{};
                r.magic = FOVEA_CMD_MAGIC;
                r.version = FOVEA_CMD_VERSION;
                r.size = sizeof r;
                r.status = FOVEA_CMD_ACCEPTED;
                r.client_seq = c.client_seq;
                r.command_seq = c.client_seq + 1;
                r.axis_count = 1;
                r.applied[0] = c.target[0];
                return r;
            },
            [](uint64_t) {}, next_);
    }
    void TearDown() override {
        for (int fd : fds_) close(fd);
        server_.reset();
        rmdir(dir_.c_str());
    }
    int connect_fd() {
        int fd = socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
        sockaddr_un a{};
        a.sun_family = AF_UNIX;
        std::strcpy(a.sun_path, path_.c_str());
        if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
            close(fd);
            return -1;
        }
        return fd;
    }
    int connect_one() {
        int fd = connect_fd();
        EXPECT_GE(fd, 0) << std::strerror(errno);
        fds_.push_back(fd);
        spin(2);
        return fd;
    }
    // A connection whose credentials (SO_PEERCRED, taken at connect) are
    // uid:gid: a child drops to them, connects and passes the socket back.
    int connect_as(uid_t uid, gid_t gid) {
        chmod(dir_.c_str(), 0711);
        chmod(path_.c_str(), 0666);
        int sp[2];
        EXPECT_EQ(socketpair(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0, sp), 0);
        pid_t pid = fork();
        if (pid == 0) {
            if (setresgid(gid, gid, gid) != 0 || setresuid(uid, uid, uid) != 0) _exit(2);
            int fd = connect_fd();
            if (fd < 0) _exit(3);
            _exit(send_fd(sp[1], fd) ? 0 : 4);
        }
        close(sp[1]);
        int status = -1;
        waitpid(pid, &status, 0);
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
        const int fd = recv_fd(sp[0]);
        close(sp[0]);
        if (fd >= 0) fds_.push_back(fd);
        spin();
        return fd;
    }
    void close_fd(int fd) {
        std::erase(fds_, fd);
        close(fd);
    }
    void spin(int rounds = 5) {
        for (int i = 0; i < rounds; ++i) loop_.run_once(5);
    }
    // The next reply, running the server meanwhile; nullopt at end of file
    // or after ms.
    std::optional<fovea_command_reply> read_reply(int fd, int ms = 5000) {
        const int64_t end = fovea::mono_ns() + int64_t(ms) * 1'000'000;
        while (fovea::mono_ns() < end) {
            loop_.run_once(0);
            pollfd p{fd, POLLIN, 0};
            if (poll(&p, 1, 2) <= 0) continue;
            fovea_command_reply r;
            ssize_t n = recv(fd, &r, sizeof r, MSG_DONTWAIT);
            if (n == ssize_t(sizeof r)) return r;
            if (n == 0 || (n < 0 && errno != EAGAIN)) return std::nullopt;
        }
        return std::nullopt;
    }
    std::optional<fovea_command_reply> round_trip(int fd, uint64_t seq) {
        fovea_command c = set_target(seq);
        if (send(fd, &c, sizeof c, MSG_NOSIGNAL) != ssize_t(sizeof c)) return std::nullopt;
        return read_reply(fd);
    }
    bool eventually_no_sessions() {
        const int64_t end = fovea::mono_ns() + 5'000'000'000;
        while (server_->sessions() != 0 && fovea::mono_ns() < end) loop_.run_once(5);
        return server_->sessions() == 0;
    }
    bool at_eof(int fd) {
        spin();
        pollfd p{fd, POLLIN, 0};
        if (poll(&p, 1, 100) <= 0) return false;
        char c;
        return recv(fd, &c, 1, MSG_DONTWAIT) == 0;
    }
    // Sends commands and reads no reply until the client's own sends block:
    // the server's reply waits and it reads nothing more. Returns how many
    // were sent.
    uint64_t send_until_blocked(int fd) {
        uint64_t sent = 0;
        for (int blocked = 0; blocked < 20 && sent < 100000;) {
            fovea_command c = set_target(sent);
            if (send(fd, &c, sizeof c, MSG_DONTWAIT | MSG_NOSIGNAL) == ssize_t(sizeof c)) {
                ++sent;
                blocked = 0;
                if (sent % 32 == 0) loop_.run_once(0);
            } else {
                EXPECT_EQ(errno, EAGAIN) << std::strerror(errno);
                ++blocked;
                spin(2);
            }
        }
        return sent;
    }

    fovea::EventLoop loop_;
    uint64_t next_ = 0;
    std::string dir_, path_;
    std::unique_ptr<CommandServer> server_;
    std::vector<int> fds_;
};

constexpr auto kLimits = CommandServer::kLimits;

// Before: 64 idle connections of one uid took every slot.
TEST_F(CommandServerTest, OneUidCannotTakeEverySlotAndIsToldWhy) {
    std::vector<int> mine;
    for (size_t i = 0; i < kLimits.max_total; ++i) mine.push_back(connect_one());
    EXPECT_EQ(server_->sessions(), kLimits.max_per_uid);
    const std::string why = "too many command connections from uid " + std::to_string(geteuid()) + " (" +
                            std::to_string(kLimits.max_per_uid) + " at most per uid)";
    for (size_t i = kLimits.max_per_uid; i < mine.size(); ++i) {
        auto r = read_reply(mine[i], 2000);
        ASSERT_TRUE(r) << "connection " << i << " got no refusal";
        EXPECT_EQ(r->status, FOVEA_CMD_REFUSED);
        EXPECT_EQ(r->error, FOVEA_CMD_EQUEUE);
        EXPECT_EQ(std::string(r->reason), why);
        EXPECT_TRUE(at_eof(mine[i]));
    }
    auto r = round_trip(mine[0], 7); // the connections it holds are served
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, FOVEA_CMD_ACCEPTED);
    EXPECT_EQ(r->client_seq, 7u);
    for (size_t i = 0; i < 4; ++i) close_fd(mine[i]); // slots given back are taken again
    spin();
    EXPECT_EQ(server_->sessions(), kLimits.max_per_uid - 4);
    for (size_t i = 0; i < 4; ++i) ASSERT_TRUE(round_trip(connect_one(), i));
    EXPECT_EQ(server_->sessions(), kLimits.max_per_uid);
}

TEST_F(CommandServerTest, AnotherUidIsServedWhileOneUidHoldsEveryConnectionItMay) {
    if (geteuid() != 0) GTEST_SKIP() << "needs root to connect as a second uid (nobody, 65534)";
    for (size_t i = 0; i < kLimits.max_total; ++i) connect_one(); // one uid tries to take them all
    int other = connect_as(65534, 65534);
    ASSERT_GE(other, 0);
    auto r = round_trip(other, 42);
    ASSERT_TRUE(r) << "the second uid was locked out";
    EXPECT_EQ(r->status, FOVEA_CMD_ACCEPTED) << r->reason;
    EXPECT_EQ(r->client_seq, 42u);
    EXPECT_EQ(server_->sessions(), kLimits.max_per_uid + 1);
}

// Before: a reply the socket did not take was dropped (a gap in client_seq),
// and the connection was read on forever. Now it waits, and so does the client.
TEST_F(CommandServerTest, AClientThatDoesNotReadKeepsEveryReplyAndIsClosedAfterTheStallTime) {
    int fd = connect_one();
    const uint64_t sent = send_until_blocked(fd);
    server_->expire(fovea::mono_ns() + kLimits.stall_ns / 2);
    EXPECT_EQ(server_->sessions(), 1u);
    server_->expire(fovea::mono_ns() + kLimits.stall_ns + 1'000'000'000);
    EXPECT_EQ(server_->sessions(), 0u);
    // The kernel says first that commands went unread (ECONNRESET), then
    // hands over the replies queued before the close, then end of file.
    fovea_command_reply r;
    EXPECT_EQ(recv(fd, &r, sizeof r, MSG_DONTWAIT), -1);
    EXPECT_EQ(errno, ECONNRESET);
    uint64_t got = 0;
    while (recv(fd, &r, sizeof r, MSG_DONTWAIT) == ssize_t(sizeof r)) {
        ASSERT_EQ(r.client_seq, got) << "reply " << got << " was lost";
        ++got;
    }
    EXPECT_TRUE(at_eof(fd));
    EXPECT_GT(got, 50u);   // the socket's worth of replies ...
    EXPECT_LT(got, sent);  // ... and the server stopped reading when they were not taken
}

TEST_F(CommandServerTest, AClientThatReadsLateGetsEveryReplyInOrderAndIsServedOn) {
    int fd = connect_one();
    const uint64_t sent = send_until_blocked(fd);
    server_->expire(fovea::mono_ns() + kLimits.stall_ns / 2); // not long enough to be closed
    for (uint64_t i = 0; i < sent; ++i) { // the waiting reply goes out, then the commands left are read
        auto r = read_reply(fd);
        ASSERT_TRUE(r) << "reply " << i << " of " << sent << " never came";
        ASSERT_EQ(r->client_seq, i);
    }
    auto r = round_trip(fd, sent);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->client_seq, sent);
    EXPECT_EQ(server_->sessions(), 1u);
}

TEST_F(CommandServerTest, A250HzStreamIsServedNextToIdleAndStalledConnectionsOfItsUid) {
    int stalled = connect_one();
    send_until_blocked(stalled);
    for (size_t i = 2; i < kLimits.max_per_uid; ++i) connect_one();
    int stream = connect_one();
    EXPECT_EQ(server_->sessions(), kLimits.max_per_uid);
    const uint64_t n = 125; // half a second at 250 Hz
    int64_t next = fovea::mono_ns();
    for (uint64_t i = 0; i < n; ++i) {
        next += 4'000'000;
        while (fovea::mono_ns() < next) loop_.run_once(1);
        auto r = round_trip(stream, i);
        ASSERT_TRUE(r) << "command " << i << " got no reply";
        EXPECT_EQ(r->client_seq, i);
        EXPECT_EQ(r->status, FOVEA_CMD_ACCEPTED);
        server_->expire(fovea::mono_ns()); // the daemon's tick
    }
    server_->expire(fovea::mono_ns() + 2 * kLimits.stall_ns); // long after: only the stalled one goes
    EXPECT_EQ(server_->sessions(), kLimits.max_per_uid - 1);
    auto r = round_trip(stream, n);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->client_seq, n);
}

} // namespace

// Before: a packet of 0 bytes read as end of file; the connection closed with
// no reply, and with it the client's control of its actuators.
TEST_F(CommandServerTest, AnEmptyPacketIsRefusedNamingWhatWasWrongAndTheConnectionStays) {
    int fd = connect_one();
    ASSERT_EQ(send(fd, "", 0, MSG_NOSIGNAL), 0) << std::strerror(errno);
    auto r = read_reply(fd);
    ASSERT_TRUE(r) << "no reply to an empty packet";
    EXPECT_EQ(r->status, uint32_t(FOVEA_CMD_REFUSED));
    EXPECT_EQ(r->error, uint32_t(FOVEA_CMD_EMALFORMED));
    EXPECT_STREQ(r->reason, "command of 0 bytes is shorter than its 24-byte header");
    auto next = round_trip(fd, 7);
    ASSERT_TRUE(next) << "the connection was closed";
    EXPECT_EQ(next->client_seq, 7u);
    EXPECT_EQ(server_->sessions(), 1u);
}

// The end of a connection is still one: closed after an empty packet, or
// shut down for writing after its last command, which is answered first.
TEST_F(CommandServerTest, AClosedConnectionEndsItsSessionAfterItsLastCommand) {
    int fd = connect_one();
    ASSERT_EQ(send(fd, "", 0, MSG_NOSIGNAL), 0);
    close_fd(fd);
    EXPECT_TRUE(eventually_no_sessions());
    fd = connect_one();
    fovea_command c = set_target(3);
    ASSERT_EQ(send(fd, &c, sizeof c, MSG_NOSIGNAL), ssize_t(sizeof c));
    ASSERT_EQ(shutdown(fd, SHUT_WR), 0);
    auto r = read_reply(fd);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->client_seq, 3u);
    EXPECT_TRUE(eventually_no_sessions());
}

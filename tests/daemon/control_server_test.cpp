// ControlServer against hostile or careless clients (issue 11), over a real
// Unix socket and a real EventLoop: per-uid connection cap, half-written
// requests expired, answers queued (never dropped or glued) when a client
// does not read, and every refusal an {"ok":false,...} line.
#include "control_server.h"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "foundation/clock.h"

namespace {

using fovea::ControlServer;
using fovea::ControlSession;

class ControlServerTest : public ::testing::Test {
protected:
    void SetUp() override {
        char tmpl[] = "/tmp/fovea-ctl-XXXXXX";
        ASSERT_TRUE(mkdtemp(tmpl));
        dir_ = tmpl;
        path_ = dir_ + "/control";
        server_ = std::make_unique<ControlServer>(
            loop_, path_,
            [](const nlohmann::json& req, ControlSession&) {
                // A big answer (like a full status) that echoes the request's n.
                return nlohmann::json{{"ok", true}, {"n", req.value("n", -1)}, {"pad", std::string(30000, 'x')}};
            },
            [](ControlSession&) {}, next_);
    }
    void TearDown() override {
        for (int fd : fds_) close(fd);
        server_.reset();
        rmdir(dir_.c_str());
    }
    int connect_one() {
        int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
        sockaddr_un a{};
        a.sun_family = AF_UNIX;
        std::strcpy(a.sun_path, path_.c_str());
        EXPECT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
        fds_.push_back(fd);
        spin();
        return fd;
    }
    void spin(int rounds = 5) {
        for (int i = 0; i < rounds; ++i) loop_.run_once(5);
    }
    void send_text(int fd, const std::string& s) {
        ASSERT_EQ(send(fd, s.data(), s.size(), MSG_NOSIGNAL), ssize_t(s.size()));
    }
    // Reads one line, running the server meanwhile; "" if the peer closed.
    std::string read_line(int fd, int ms = 5000) {
        std::string& buf = pending_[fd];
        const int64_t end = fovea::mono_ns() + int64_t(ms) * 1'000'000;
        for (;;) {
            size_t nl = buf.find('\n');
            if (nl != std::string::npos) {
                std::string line = buf.substr(0, nl);
                buf.erase(0, nl + 1);
                return line;
            }
            if (fovea::mono_ns() >= end) return buf;
            loop_.run_once(0);
            pollfd p{fd, POLLIN, 0};
            if (poll(&p, 1, 2) <= 0) continue;
            char chunk[65536];
            ssize_t n = recv(fd, chunk, sizeof chunk, 0);
            if (n <= 0) return buf;
            buf.append(chunk, size_t(n));
        }
    }
    bool closed_by_server(int fd) {
        spin();
        pollfd p{fd, POLLIN, 0};
        if (poll(&p, 1, 100) <= 0) return false;
        char c;
        return recv(fd, &c, 1, MSG_DONTWAIT) == 0;
    }

    fovea::EventLoop loop_;
    uint64_t next_ = 0;
    std::string dir_, path_;
    std::unique_ptr<ControlServer> server_;
    std::vector<int> fds_;
    std::map<int, std::string> pending_;
};

TEST_F(ControlServerTest, OneUidCannotTakeEverySlotAndIsToldWhy) {
    for (size_t i = 0; i < ControlServer::kLimits.max_per_uid; ++i) connect_one();
    EXPECT_EQ(server_->sessions(), ControlServer::kLimits.max_per_uid);
    int extra = connect_one();
    std::string refusal = read_line(extra);
    EXPECT_EQ(refusal.rfind("{\"ok\":false,\"error\":\"too many control connections from uid", 0), 0u) << refusal;
    EXPECT_EQ(server_->sessions(), ControlServer::kLimits.max_per_uid);
}

TEST_F(ControlServerTest, HalfWrittenRequestsAreClosedAfterTheStallTime) {
    int half = connect_one();
    int quiet = connect_one(); // idle without a partial request: a subscriber, kept
    send_text(half, "{\"cmd\":\"sta");
    spin();
    server_->expire(fovea::mono_ns() + ControlServer::kLimits.stall_ns / 2);
    EXPECT_FALSE(closed_by_server(half));
    server_->expire(fovea::mono_ns() + ControlServer::kLimits.stall_ns + 1'000'000'000);
    EXPECT_TRUE(closed_by_server(half));
    EXPECT_FALSE(closed_by_server(quiet));
    EXPECT_EQ(server_->sessions(), 1u);
}

TEST_F(ControlServerTest, AnswersToAClientThatDoesNotReadAreQueuedWholeAndInOrder) {
    int fd = connect_one();
    const int n = 60; // 60 x 30 kB: far more than the socket buffer takes
    std::string burst;
    for (int i = 0; i < n; ++i) burst += "{\"cmd\":\"status\",\"n\":" + std::to_string(i) + "}\n";
    send_text(fd, burst);
    spin(20); // the server answers everything while the client reads nothing
    for (int i = 0; i < n; ++i) {
        std::string line = read_line(fd);
        auto j = nlohmann::json::parse(line, nullptr, false);
        ASSERT_FALSE(j.is_discarded()) << "answer " << i << " is not one JSON line (" << line.size() << " bytes)";
        EXPECT_EQ(j.value("n", -2), i);
    }
}

TEST_F(ControlServerTest, TooLongRequestIsRefusedWithOkFalseFirst) {
    int fd = connect_one();
    send_text(fd, std::string(ControlServer::kMaxLine + 10, 'a') + "\n");
    std::string line = read_line(fd);
    EXPECT_EQ(line.rfind("{\"ok\":false,\"error\":\"request longer than", 0), 0u) << line.substr(0, 100);
    send_text(fd, "{\"cmd\":\"ping\",\"n\":7}\n"); // the connection carries on
    EXPECT_NE(read_line(fd).find("\"n\":7"), std::string::npos);
}

} // namespace

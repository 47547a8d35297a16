// Test support: runs a real fovead in a private runtime folder, talks to it
// over its control socket, and stops it. Used by every end-to-end test.
#pragma once

#include <signal.h>
#include <stdlib.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace fovea::test {

inline std::string bin(const std::string& name) { return std::string(FOVEA_BIN_DIR) + "/" + name; }

// Every TempDir's path starts with this.
inline constexpr const char* kTempPrefix = "/tmp/fovea-test-";

// A fresh temporary folder, removed on destruction.
struct TempDir {
    std::string path;
    TempDir() {
        char t[] = "/tmp/fovea-test-XXXXXX"; // kTempPrefix
        if (!mkdtemp(t)) throw std::runtime_error("mkdtemp");
        path = t;
    }
    ~TempDir() { std::filesystem::remove_all(path); }
    std::string file(const std::string& name, const std::string& content) const {
        std::string p = path + "/" + name;
        std::ofstream(p) << content;
        return p;
    }
};

// Runs argv, capturing stdout+stderr into a file; returns the pid. The child
// gets SIGTERM when the test process dies: a test killed mid-run (piped into
// head, a ctest timeout) must not leave a daemon or emulator on ptys and
// sockets that later tests reuse (one once read another test's pty).
inline pid_t spawn(const std::vector<std::string>& argv, const std::string& log) {
    const pid_t parent = getpid();
    pid_t pid = fork();
    if (pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGTERM);
        if (getppid() != parent) _exit(127); // died before the prctl

        FILE* f = fopen(log.c_str(), "w");
        if (f) {
            dup2(fileno(f), 1);
            dup2(fileno(f), 2);
        }
        std::vector<char*> v;
        for (auto& s : argv) v.push_back(const_cast<char*>(s.c_str()));
        v.push_back(nullptr);
        execv(v[0], v.data());
        _exit(127);
    }
    return pid;
}

inline std::string read_file(const std::string& p) {
    std::ifstream in(p);
    return {std::istreambuf_iterator<char>(in), {}};
}

// One control-socket connection (JSON lines).
class Control {
public:
    explicit Control(const std::string& runtime) {
        fd_ = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
        sockaddr_un a{};
        a.sun_family = AF_UNIX;
        std::string p = runtime + "/control";
        std::memcpy(a.sun_path, p.c_str(), p.size() + 1);
        if (connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
            close(fd_);
            throw std::runtime_error("cannot connect to " + p);
        }
        timeval tv{5, 0};
        setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    }
    ~Control() { close(fd_); }
    Control(const Control&) = delete;
    Control& operator=(const Control&) = delete;

    void send_raw(const std::string& bytes) {
        size_t off = 0;
        while (off < bytes.size()) {
            ssize_t n = ::send(fd_, bytes.data() + off, bytes.size() - off, MSG_NOSIGNAL);
            if (n <= 0) throw std::runtime_error("control send failed");
            off += size_t(n);
        }
    }
    std::string read_line() {
        for (;;) {
            size_t nl = buf_.find('\n');
            if (nl != std::string::npos) {
                std::string line = buf_.substr(0, nl);
                buf_.erase(0, nl + 1);
                return line;
            }
            char b[65536];
            ssize_t n = recv(fd_, b, sizeof b, 0);
            if (n <= 0) throw std::runtime_error("control socket closed or timed out");
            buf_.append(b, size_t(n));
        }
    }
    nlohmann::json request(const nlohmann::json& req) {
        send_raw(req.dump() + "\n");
        return nlohmann::json::parse(read_line());
    }

private:
    int fd_ = -1;
    std::string buf_;
};

// fovead with a configuration, in its own runtime folder.
class DaemonProcess {
public:
    explicit DaemonProcess(const std::string& config_toml, const std::string& runtime = "") {
        runtime_ = runtime.empty() ? dir_.path + "/run" : runtime;
        config_ = dir_.file("fovead.toml", config_toml);
        start();
    }
    ~DaemonProcess() { stop(); }

    void start() {
        log_ = dir_.path + "/fovead." + std::to_string(starts_++) + ".log";
        pid_ = spawn({bin("fovead"), "--config", config_, "--runtime-dir", runtime_}, log_);
        wait_ready();
    }
    // SIGTERM (clean) or SIGKILL (crash); returns the exit status or -signal.
    int stop(int sig = SIGTERM) {
        if (pid_ <= 0) return 0;
        kill(pid_, sig);
        int st = 0;
        waitpid(pid_, &st, 0);
        pid_ = -1;
        return WIFEXITED(st) ? WEXITSTATUS(st) : -WTERMSIG(st);
    }
    void signal(int sig) { kill(pid_, sig); }
    void rewrite_config(const std::string& toml) { std::ofstream(config_) << toml; }

    nlohmann::json request(const nlohmann::json& r) {
        Control c(runtime_);
        return c.request(r);
    }
    nlohmann::json status() { return request({{"cmd", "status"}}); }
    int udp_port() { return status()["udp"]["port"].get<int>(); }
    const std::string& runtime() const { return runtime_; }
    std::string log() const { return read_file(log_); }
    pid_t pid() const { return pid_; }

private:
    void wait_ready() {
        auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
        while (std::chrono::steady_clock::now() < until) {
            int st;
            if (waitpid(pid_, &st, WNOHANG) == pid_) {
                pid_ = -1;
                throw std::runtime_error("fovead exited during start-up: " + read_file(log_));
            }
            try {
                Control c(runtime_);
                if (c.request({{"cmd", "ping"}})["ok"] == true) return;
            } catch (const std::exception&) {
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        throw std::runtime_error("fovead did not answer within 10 s: " + read_file(log_));
    }

    TempDir dir_;
    std::string runtime_, config_, log_;
    pid_t pid_ = -1;
    int starts_ = 0;
};

// Runs fovead to completion (e.g. with a bad config): exit status and output.
inline std::pair<int, std::string> run_fovead(const std::vector<std::string>& args) {
    TempDir d;
    std::string log = d.path + "/out.log";
    std::vector<std::string> argv{bin("fovead")};
    argv.insert(argv.end(), args.begin(), args.end());
    pid_t pid = spawn(argv, log);
    int st = 0;
    waitpid(pid, &st, 0);
    return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, read_file(log)};
}

// Runs a shell command to completion: its exit status (as pclose gives it,
// 0 = success) and its standard output.
inline std::pair<int, std::string> run_stdout(const std::string& cmd) {
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return {-1, ""};
    std::string out;
    char buf[4096];
    while (size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
    return {pclose(p), out};
}

// Waits until pred() is true or the timeout passes.
template <typename F>
bool eventually(F pred, std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
        if (pred()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return pred();
}

} // namespace fovea::test

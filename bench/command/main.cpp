// fovea bench command: the command path's round trip, client -> fovead ->
// reply, for a 250 Hz set_target stream to a synthetic actuator, over the
// binary command socket and over JSON on the control socket. Starts its own
// fovead in a private runtime folder. Prints JSON (µs, p50/p99); not a test.
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "fovea_command.h"
#include "foundation/clock.h"
#include "stats.h"
#include "subprocess.h"

namespace {

int connect_unix(const std::string& path, int type) {
    int fd = socket(AF_UNIX, type | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        close(fd);
        return -1;
    }
    return fd;
}

std::string json_line(int fd, const std::string& req) {
    std::string line = req + "\n";
    if (send(fd, line.data(), line.size(), MSG_NOSIGNAL) != ssize_t(line.size())) return "";
    std::string out;
    char c;
    while (recv(fd, &c, 1, 0) == 1 && c != '\n') out.push_back(c);
    return out;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"fovea bench command: command round trip at a fixed rate"};
    double rate = 250, seconds = 5;
    bool json_out = false;
    app.add_option("--rate", rate, "commands per second (250)");
    app.add_option("--seconds", seconds, "seconds per path (5)");
    app.add_flag("--json", json_out, "JSON only");
    CLI11_PARSE(app, argc, argv);

    char tmpl[] = "/tmp/fovea-bench-command-XXXXXX";
    std::string dir = mkdtemp(tmpl);
    std::string cfg = dir + "/fovead.toml", run = dir + "/run";
    std::ofstream(cfg) << "[udp]\nenabled = false\n\n[[device]]\nname = \"arm\"\ndriver = \"synthetic_actuator\"\n"
                          "rate_hz = 500\naxes = [{name = \"pitch\", min = -20, max = 20, max_rate = 60}, "
                          "{name = \"roll\", min = -20, max = 20, max_rate = 60}]\n";
    pid_t d = fovea::bench::spawn({fovea::bench::self_dir() + "/fovead", "--quiet", "--config", cfg, "--runtime-dir", run});
    int cmd_fd = -1, ctl_fd = -1;
    for (int i = 0; i < 500 && (cmd_fd < 0 || ctl_fd < 0); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        if (cmd_fd < 0) cmd_fd = connect_unix(run + "/" FOVEA_COMMAND_SOCKET, SOCK_SEQPACKET);
        if (ctl_fd < 0) ctl_fd = connect_unix(run + "/control", SOCK_STREAM);
    }
    if (cmd_fd < 0 || ctl_fd < 0) {
        std::fprintf(stderr, "fovea bench command: fovead did not come up in %s\n", run.c_str());
        kill(d, SIGTERM);
        return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300)); // the actuator streams
    const int64_t period = int64_t(1e9 / rate);
    const int n = int(seconds * rate);
    std::vector<double> bin_us, json_us;
    uint64_t refused = 0;

    fovea_command c{};
    c.magic = FOVEA_CMD_MAGIC;
    c.version = FOVEA_CMD_VERSION;
    c.size = sizeof c;
    c.op = FOVEA_CMD_SET_TARGET;
    c.axis_count = 2;
    std::snprintf(c.device, sizeof c.device, "arm");
    int64_t next = fovea::mono_ns();
    for (int i = 0; i < n; ++i) {
        fovea::sleep_until_ns(next += period);
        c.client_seq = uint64_t(i);
        c.target[0] = 10 * std::sin(i * 0.01);
        c.target[1] = 5 * std::cos(i * 0.01);
        fovea_command_reply r{};
        int64_t t0 = fovea::mono_ns();
        send(cmd_fd, &c, sizeof c, MSG_NOSIGNAL);
        ssize_t got = recv(cmd_fd, &r, sizeof r, 0);
        int64_t t1 = fovea::mono_ns();
        if (got != ssize_t(sizeof r) || r.client_seq != c.client_seq) {
            std::fprintf(stderr, "fovea bench command: lost the binary reply\n");
            break;
        }
        refused += r.status == FOVEA_CMD_REFUSED;
        bin_us.push_back(double(t1 - t0) * 1e-3);
    }
    // Release control so the JSON connection (another session) may take it.
    c.op = FOVEA_CMD_RELEASE;
    fovea_command_reply r{};
    send(cmd_fd, &c, sizeof c, MSG_NOSIGNAL);
    (void)!recv(cmd_fd, &r, sizeof r, 0);
    next = fovea::mono_ns();
    for (int i = 0; i < n; ++i) {
        fovea::sleep_until_ns(next += period);
        char req[160];
        std::snprintf(req, sizeof req, R"({"cmd":"actuator","device":"arm","op":"set_target","target":[%.4f,%.4f]})",
                      10 * std::sin(i * 0.01), 5 * std::cos(i * 0.01));
        int64_t t0 = fovea::mono_ns();
        std::string rep = json_line(ctl_fd, req);
        int64_t t1 = fovea::mono_ns();
        if (rep.empty()) break;
        refused += rep.find("\"ok\":true") == std::string::npos;
        json_us.push_back(double(t1 - t0) * 1e-3);
    }
    close(cmd_fd);
    close(ctl_fd);
    kill(d, SIGTERM);
    waitpid(d, nullptr, 0);
    std::filesystem::remove_all(dir);

    nlohmann::json out{{"bench", "command"},
                       {"rate_hz", rate},
                       {"commands_per_path", n},
                       {"refused", refused},
                       {"binary_round_trip_us", fovea::bench::summary_us(bin_us)},
                       {"json_round_trip_us", fovea::bench::summary_us(json_us)}};
    std::printf("%s\n", out.dump(json_out ? -1 : 2).c_str());
    return refused ? 1 : 0;
}

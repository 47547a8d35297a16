// fovea doctor: what stands between this user and a working setup, each
// finding with its fix. Checks in the order a connection needs them: the
// runtime folder, the control socket, the daemon's answer, the segment, the
// user's groups, the configured device nodes, the CPU wake-latency request,
// the UDP port's stream listing, realtime limits.
#include <fcntl.h>
#include <grp.h>
#include <pwd.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "fovea/fovea.h"
#include "fovea_names.h"
#include "fovea_os.h"
#include "options.h"

namespace fovea::cli {

namespace {

constexpr const char* kServiceUser = "fovea";
constexpr const char* kReaderGroup = "fovea";
constexpr const char* kOperatorGroup = "fovea-operator";
constexpr const char* kSystemRuntime = "/run/fovea";
// Device classes fovead.service allows (DeviceAllow=), by /proc/devices name.
const std::set<std::string> kAllowedMajors = {"ttyS", "ttyUSB", "ttyACM", "hidraw", "usb_device", "input"};

struct Report {
    int problems = 0;
    void ok(const std::string& what) { std::printf("ok    %s\n", what.c_str()); }
    void info(const std::string& what) { std::printf("info  %s\n", what.c_str()); }
    void fail(const std::string& what, const std::string& fix) {
        ++problems;
        std::printf("FAIL  %s\n      fix: %s\n", what.c_str(), fix.c_str());
    }
};

std::string group_name(gid_t g) {
    const group* gr = getgrgid(g);
    return gr ? gr->gr_name : std::to_string(g);
}
std::string user_name(uid_t u) {
    const passwd* pw = getpwuid(u);
    return pw ? pw->pw_name : std::to_string(u);
}
std::string describe(const struct stat& st) {
    return fmt::format("{}:{} {:04o}", user_name(st.st_uid), group_name(st.st_gid), st.st_mode & 07777);
}

bool in_process_groups(gid_t g) {
    if (getegid() == g) return true;
    std::vector<gid_t> gs(size_t(NGROUPS_MAX));
    int n = getgroups(int(gs.size()), gs.data());
    for (int i = 0; i < n; ++i)
        if (gs[size_t(i)] == g) return true;
    return false;
}

// Member by /etc/group (or primary group) but the session predates it?
bool listed_member(const group* gr, const passwd* pw) {
    if (!gr || !pw) return false;
    if (pw->pw_gid == gr->gr_gid) return true;
    for (char** m = gr->gr_mem; m && *m; ++m)
        if (std::strcmp(*m, pw->pw_name) == 0) return true;
    return false;
}

void check_group(Report& r, const char* name, const char* role, bool required) {
    const group* gr = getgrnam(name);
    const passwd* pw = getpwuid(getuid());
    if (!gr) {
        if (required) r.fail(fmt::format("group {} does not exist (the package was not installed?)", name),
                             "install the fovea package, or run: sudo systemd-sysusers");
        return;
    }
    if (getuid() == 0) return;
    if (in_process_groups(gr->gr_gid)) {
        r.ok(fmt::format("you are in group {} ({})", name, role));
    } else if (listed_member(gr, pw)) {
        r.fail(fmt::format("you were added to group {} but this session started before", name),
               "log out and in again (or run: newgrp " + std::string(name) + ")");
    } else if (required) {
        r.fail(fmt::format("you are not in group {} ({})", name, role),
               fmt::format("sudo usermod -aG {} {}   # then log in again", name, pw ? pw->pw_name : "$USER"));
    } else {
        r.info(fmt::format("you are not in group {} ({}): sudo usermod -aG {},{} {}", name, role, kReaderGroup, name,
                           pw ? pw->pw_name : "$USER"));
    }
}

// Connects to the control socket; on success returns the daemon's status.
bool check_daemon(Report& r, const std::string& dir, nlohmann::json& status) {
    std::string path = dir + "/" FOVEA_CONTROL_SOCKET;
    struct stat st;
    if (stat(path.c_str(), &st) != 0) {
        r.fail(fmt::format("no control socket at {} ({})", path, std::strerror(errno)),
               dir == kSystemRuntime ? "sudo systemctl enable --now fovead.socket"
                                     : fmt::format("start fovead --runtime-dir {} (or the user unit: systemctl --user "
                                                   "enable --now fovead.socket)", dir));
        return false;
    }
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0 || connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        int e = errno;
        if (fd >= 0) close(fd);
        if (e == EACCES)
            r.fail(fmt::format("{} ({}) refuses you: permission denied", path, describe(st)),
                   fmt::format("join group {} (see the group check below)", group_name(st.st_gid)));
        else if (e == ECONNREFUSED)
            r.fail(fmt::format("{} exists but nothing listens (a daemon that died?)", path),
                   "sudo systemctl restart fovead.socket fovead   # journalctl -u fovead says why it stopped");
        else
            r.fail(fmt::format("connect {}: {}", path, std::strerror(e)), "see journalctl -u fovead");
        return false;
    }
    timeval tv{5, 0}; // socket activation starts the daemon on this connection
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    const char req[] = "{\"cmd\":\"status\"}\n";
    std::string line;
    if (send(fd, req, sizeof req - 1, MSG_NOSIGNAL) == ssize_t(sizeof req - 1)) {
        char buf[4096];
        ssize_t n;
        while (line.find('\n') == std::string::npos && (n = recv(fd, buf, sizeof buf, 0)) > 0) line.append(buf, size_t(n));
    }
    close(fd);
    status = nlohmann::json::parse(line, nullptr, false);
    if (status.is_discarded() || !status.value("ok", false)) {
        r.fail(fmt::format("{} accepted the connection but the daemon did not answer status", path),
               "journalctl -u fovead -p warning   # the daemon's errors");
        return false;
    }
    const auto& d = status["daemon"];
    r.ok(fmt::format("fovead {} answers on {} (pid {}, config {})", d.value("version", "?"), path, d.value("pid", 0),
                     d.value("config", "?")));
    return true;
}

void check_runtime_dir(Report& r, const std::string& dir) {
    struct stat st;
    if (stat(dir.c_str(), &st) != 0) {
        r.fail(fmt::format("runtime folder {}: {}", dir, std::strerror(errno)),
               dir == kSystemRuntime ? "sudo systemd-tmpfiles --create fovea.conf   # or reinstall the package"
                                     : "start the daemon (it creates the folder)");
        return;
    }
    if (access(dir.c_str(), X_OK) != 0)
        r.fail(fmt::format("runtime folder {} ({}): you may not enter it", dir, describe(st)),
               fmt::format("join group {}: sudo usermod -aG {} $USER, then log in again", group_name(st.st_gid),
                           group_name(st.st_gid)));
    else
        r.ok(fmt::format("runtime folder {} ({})", dir, describe(st)));
    if (st.st_mode & 0007)
        r.fail(fmt::format("runtime folder {} is open to every user", dir),
               fmt::format("sudo chmod o-rwx {}   # the service's UMask=0027 keeps it closed", dir));
}

void check_segment(Report& r, const nlohmann::json& status) {
    std::string name = status["daemon"].value("shm", "");
    if (name.empty()) return;
    int fd = shm_open(name.c_str(), O_RDONLY | O_CLOEXEC, 0);
    if (fd < 0) {
        r.fail(fmt::format("segment /dev/shm{}: {}", name, std::strerror(errno)),
               "join the segment's group (ls -l /dev/shm" + name + ")");
        return;
    }
    struct stat st;
    fstat(fd, &st);
    close(fd);
    r.ok(fmt::format("segment /dev/shm{} readable ({})", name, describe(st)));
}

std::string major_name(unsigned maj) {
    std::ifstream in("/proc/devices");
    std::string line;
    bool chr = false;
    while (std::getline(in, line)) {
        if (line == "Character devices:") chr = true;
        else if (line == "Block devices:") chr = false;
        else if (chr) {
            unsigned m = 0;
            char name[64];
            if (std::sscanf(line.c_str(), "%u %63s", &m, name) == 2 && m == maj) return name;
        }
    }
    return "";
}

// May the service user (group fovea, plus dialout) open the node read-write?
bool service_may_open(const struct stat& st) {
    const passwd* pw = getpwnam(kServiceUser);
    if (!pw) return false;
    if (st.st_uid == pw->pw_uid) return (st.st_mode & 0600) == 0600;
    std::vector<gid_t> gs(64);
    int n = int(gs.size());
    getgrouplist(pw->pw_name, pw->pw_gid, gs.data(), &n);
    gs.resize(size_t(std::max(n, 0)));
    if (const group* d = getgrnam("dialout")) gs.push_back(d->gr_gid); // SupplementaryGroups=
    for (gid_t g : gs)
        if (g == st.st_gid) return (st.st_mode & 0060) == 0060;
    return (st.st_mode & 0006) == 0006;
}

void check_devices(Report& r, const std::string& config_path, const nlohmann::json* status) {
    if (status)
        for (const auto& d : (*status)["devices"]) {
            std::string state = d.value("state", "");
            if (state == "streaming") r.ok(fmt::format("device {} ({}) streaming", d.value("name", ""), d.value("driver", "")));
            else
                r.fail(fmt::format("device {} ({}) is {}: {}", d.value("name", ""), d.value("driver", ""), state,
                                   d.value("message", "")),
                       "check the cable and the node below; fovea devices shows it live");
        }
    toml::table cfg;
    try {
        cfg = toml::parse_file(config_path);
    } catch (const std::exception& e) {
        r.info(fmt::format("configuration {} not read here ({}): device nodes not checked", config_path,
                           std::string(e.what()).substr(0, 80)));
        return;
    }
    const toml::array* devs = cfg["device"].as_array();
    if (!devs) return;
    for (const toml::node& n : *devs) {
        const toml::table* t = n.as_table();
        if (!t) continue;
        std::string name = t->get_as<std::string>("name") ? t->get_as<std::string>("name")->get() : "?";
        const toml::value<std::string>* p = t->get_as<std::string>("path");
        if (!p || p->get().rfind("/dev/", 0) != 0) continue;
        const std::string& path = p->get();
        struct stat st;
        if (stat(path.c_str(), &st) != 0) {
            r.fail(fmt::format("device {}: {}: {}", name, path, std::strerror(errno)),
                   "plug it in; a USB adapter may have another name (ls /dev/serial/by-id/)");
            continue;
        }
        std::string maj = S_ISCHR(st.st_mode) ? major_name(major(st.st_rdev)) : "";
        if (!kAllowedMajors.count(maj))
            r.fail(fmt::format("device {}: {} is a {} node the service's DevicePolicy does not allow", name, path,
                               maj.empty() ? "non-character" : maj),
                   fmt::format("sudo systemctl edit fovead   # add: DeviceAllow=char-{} rw", maj.empty() ? "NAME" : maj));
        else if (!service_may_open(st))
            r.fail(fmt::format("device {}: {} ({}) cannot be opened by the service user {}", name, path, describe(st),
                               kServiceUser),
                   "the udev rules give group fovea known adapters; for others add a rule with GROUP=\"fovea\" "
                   "(docs/service.md) and run: sudo udevadm trigger");
        else
            r.ok(fmt::format("device {}: {} ({}) open to the service", name, path, describe(st)));
    }
}

// [daemon] cpu_wake_latency_us: whether the running daemon holds what it was asked to.
void check_cpu_latency(Report& r, const nlohmann::json& status) {
    const auto& d = status["daemon"];
    if (!d.contains("cpu_wake_latency") || d["cpu_wake_latency"].value("requested_us", nlohmann::json()).is_null())
        return;
    const auto& c = d["cpu_wake_latency"];
    const int us = c["requested_us"].get<int>();
    if (c.value("held", false))
        r.ok(fmt::format("cpu wake latency {} us held through {}", us, c.value("device", "")));
    else
        r.fail(fmt::format("cpu_wake_latency_us = {} is configured but not held: {}", us, c.value("error", "")),
               "give group fovea the device with a udev rule (docs/service.md \"CPU wake latency\"), then "
               "sudo systemctl reload fovead");
}

// The UDP port answers the stream table (docs/protocol.md §5.3) as a client
// on another host would ask it, and lists what the control socket lists. A
// bind of 0.0.0.0 is asked on loopback, which it includes.
void check_udp(Report& r, const nlohmann::json& status) {
    const auto& u = status["udp"];
    if (!u.contains("port")) return; // [udp] enabled = false
    std::string host = u.value("bind", "127.0.0.1");
    if (host == "0.0.0.0") host = "127.0.0.1";
    const uint16_t port = u["port"].get<uint16_t>();
    fovea_udp_query q{};
    q.size = sizeof q;
    q.host = host.c_str();
    q.port = port;
    size_t total = 0;
    if (fovea_udp_streams(&q, nullptr, 0, 0, &total) != FOVEA_OK) {
        r.fail(fmt::format("UDP {}:{} does not answer the stream listing: {}", host, port, fovea_last_error()),
               "a firewall on the port? (UDP clients on other hosts need it open; docs/service.md)");
        return;
    }
    const size_t listed = status["streams"].size();
    if (total != listed)
        r.fail(fmt::format("UDP {}:{} lists {} streams, the control socket {}", host, port, total, listed),
               "another daemon on that port? (fovea status names this one's)");
    else
        r.ok(fmt::format("UDP {}:{} answers ({} streams listed)", host, port, total));
}

void check_realtime(Report& r) {
    rlimit rl{};
    getrlimit(RLIMIT_RTPRIO, &rl);
    if (rl.rlim_cur == 0)
        r.info("no realtime priority for your processes (RLIMIT_RTPRIO 0): fine for readers; fovead.service "
               "runs with RestrictRealtime=yes unless a drop-in grants it (docs/service.md)");
    else
        r.info(fmt::format("your processes may use realtime priority up to {}", (unsigned long long)rl.rlim_cur));
}

} // namespace

int cmd_doctor(const Args& a) {
    Options o(a);
    std::string dir = o.runtime_dir();
    if (dir.empty()) {
        char buf[PATH_MAX];
        fovea_default_runtime_dir(buf, sizeof buf);
        dir = buf;
    }
    Report r;
    std::printf("fovea doctor: user %s, runtime folder %s\n", user_name(getuid()).c_str(), dir.c_str());
    // A session's $XDG_RUNTIME_DIR wins over /run/fovea: say so when only the
    // system daemon is there.
    struct stat st;
    std::string sys = std::string(kSystemRuntime) + "/" FOVEA_CONTROL_SOCKET;
    if (dir != kSystemRuntime && stat((dir + "/" FOVEA_CONTROL_SOCKET).c_str(), &st) != 0 && stat(sys.c_str(), &st) == 0)
        r.fail(fmt::format("clients look in {} but the system daemon listens in {}", dir, kSystemRuntime),
               "export FOVEA_RUNTIME_DIR=/run/fovea   # e.g. in ~/.profile (or pass --runtime-dir)");
    check_runtime_dir(r, dir);
    nlohmann::json status;
    bool up = check_daemon(r, dir, status);
    if (up) check_segment(r, status);
    check_group(r, kReaderGroup, "reader: status, streams, tail", dir == kSystemRuntime);
    check_group(r, kOperatorGroup, "operator: calibrate, reload, device commands", false);
    std::string config = o.value("--config").value_or(
        up ? status["daemon"].value("config", "/etc/fovea/fovead.toml") : std::string("/etc/fovea/fovead.toml"));
    check_devices(r, config, up ? &status : nullptr);
    if (up) check_cpu_latency(r, status);
    if (up) check_udp(r, status);
    check_realtime(r);
    std::printf(r.problems ? "%d problem%s found\n" : "no problems found\n", r.problems, r.problems == 1 ? "" : "s");
    return r.problems ? 1 : 0;
}

} // namespace fovea::cli

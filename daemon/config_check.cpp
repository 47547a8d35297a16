#include "config_check.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "access.h"
#include "config.h"
#include "device_set.h"
#include "fovea_names.h"

namespace fovea {

namespace {

constexpr int kMaxErrors = 100;
constexpr double kSeatExitWarnS = 15; // fovead.service: TimeoutStopSec=20s

bool same(const toml::source_position& a, const toml::source_position& b) {
    return a.line == b.line && a.column == b.column;
}

enum class Erased { no, yes, whole_table };

// Removes the key, table or array element whose source starts at pos, the
// innermost one where several start there (an array of tables and its first
// table do). A bad `driver` takes its whole table along: every other key of
// a [[device]] means something only to its driver.
Erased erase_at(toml::node& n, const toml::source_position& pos) {
    if (toml::table* t = n.as_table()) {
        for (auto it = t->begin(); it != t->end(); ++it) {
            if (same(it->first.source().begin, pos) || same(it->second.source().begin, pos)) {
                if (it->first.str() == "driver") return Erased::whole_table;
                t->erase(it);
                return Erased::yes;
            }
            Erased e = erase_at(it->second, pos);
            if (e == Erased::whole_table) {
                t->erase(it);
                return Erased::yes;
            }
            if (e == Erased::yes) return e;
        }
    } else if (toml::array* a = n.as_array()) {
        for (size_t i = 0; i < a->size(); ++i) {
            Erased e = erase_at((*a)[i], pos);
            if (e == Erased::whole_table || same((*a)[i].source().begin, pos)) {
                a->erase(a->begin() + std::ptrdiff_t(i));
                return Erased::yes;
            }
            if (e == Erased::yes) return e;
        }
    }
    return Erased::no;
}

std::string where_key(const std::string& file, const toml::node* n, std::string_view key) {
    return fmt::format("{}: key '{}'", n ? where(file, n->source()) : file, key);
}

// bind(2) to host:port the way the daemon will; "" when it would succeed.
std::string try_bind(const std::string& host, uint16_t port, int* err) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    *err = 0;
    if (inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1) return "is not an IPv4 address";
    int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return fmt::format("socket: {}", std::strerror(errno));
    std::string out;
    if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        *err = errno;
        out = *err == EADDRNOTAVAIL ? "is not an address of this machine" : std::strerror(*err);
    }
    close(fd);
    return out;
}

void check_binds(const DaemonConfig& cfg, ConfigCheck& out) {
    const toml::table* udp = cfg.root->get_as<toml::table>("udp");
    const toml::node* bind_node = udp ? udp->get("bind") : nullptr;
    if (cfg.udp.enabled) {
        int err = 0;
        std::string why = try_bind(cfg.udp.bind, 0, &err);
        if (!why.empty()) {
            out.errors.push_back(fmt::format("{}: udp bind address \"{}\" {}", where_key(cfg.source, bind_node, "bind"),
                                             cfg.udp.bind, why));
            return;
        }
        // fovead.service filters IP traffic to loopback (IPAddressAllow=localhost).
        if (cfg.udp.bind.rfind("127.", 0) != 0)
            out.warnings.push_back(fmt::format("{}: udp bind \"{}\" serves other machines, but fovead.service allows "
                                               "only localhost traffic: add their network with `systemctl edit fovead` "
                                               "(IPAddressAllow=, docs/service.md)",
                                               where_key(cfg.source, bind_node, "bind"), cfg.udp.bind));
        if (cfg.udp.port != 0) {
            why = try_bind(cfg.udp.bind, cfg.udp.port, &err);
            // In use is what a running fovead looks like: warn, since checking
            // a file before `systemctl reload` is the common case.
            if (err == EADDRINUSE)
                out.warnings.push_back(fmt::format("udp {}:{} is in use now (by a running fovead? otherwise choose "
                                                   "another port)", cfg.udp.bind, cfg.udp.port));
            else if (!why.empty())
                out.errors.push_back(fmt::format("udp {}:{}: {}", cfg.udp.bind, cfg.udp.port, why));
        }
    }
    // Devices that bind a local address of their own (SMI's data port).
    for (const DeviceEntry& d : cfg.devices) {
        const toml::node* n = d.table->get("local_host");
        auto host = n ? n->value<std::string>() : std::nullopt;
        if (!host || host->empty() || *host == "0.0.0.0") continue;
        int err = 0;
        std::string why = try_bind(*host, 0, &err);
        if (!why.empty())
            out.errors.push_back(fmt::format("{}: device \"{}\" local address \"{}\" {}",
                                             where_key(cfg.source, n, "local_host"), d.name, *host, why));
    }
}

// fovead.service gives a stop 20 s (TimeoutStopSec): a seat's drive home
// must fit in it with time to close.
void check_seat_exit(const DevicePlan& plan, ConfigCheck& out) {
    for (const BuiltDevice& d : plan.devices)
        if (d.seat && d.seat->exit_timeout_s > kSeatExitWarnS)
            out.warnings.push_back(fmt::format(
                "device \"{}\": exit_timeout_s = {:g} s: fovead.service kills a stop after 20 s "
                "(TimeoutStopSec), possibly before the seat is home; raise it with `systemctl edit fovead`",
                d.entry->name, d.seat->exit_timeout_s));
}

// Groups that do not resolve grant nobody a role: a typo locks operators out.
void check_access_groups(const DaemonConfig& cfg, ConfigCheck& out) {
    const toml::table* access = cfg.root->get_as<toml::table>("access");
    for (const std::string& w : resolve_groups(cfg.access).warnings)
        out.warnings.push_back(fmt::format("{}: {}", access ? where(cfg.source, access->source()) : cfg.source, w));
}

void check_runtime_dir(const std::string& dir, ConfigCheck& out) {
    if (dir.empty()) return;
    std::string sock = dir + "/" FOVEA_CONTROL_SOCKET;
    if (sock.size() >= sizeof(sockaddr_un{}.sun_path))
        out.errors.push_back(fmt::format("runtime folder {}: the control socket path {} is longer than {} bytes",
                                         dir, sock, sizeof(sockaddr_un{}.sun_path) - 1));
}

} // namespace

ConfigCheck check_config(const std::string& path, const std::string& runtime_dir) {
    ConfigCheck out;
    check_runtime_dir(runtime_dir, out);
    std::string text, source = path.empty() ? std::string("<built-in defaults>") : path;
    if (!path.empty()) {
        std::ifstream in(path);
        if (!in) {
            out.errors.push_back(fmt::format("{}: cannot open configuration file", path));
            out.complete = false;
            return out;
        }
        std::stringstream ss;
        ss << in.rdbuf();
        text = ss.str();
    }
    // Each round parses afresh (a toml++ copy drops source positions) and
    // removes every node already reported.
    std::vector<toml::source_position> reported;
    for (int round = 0; round < kMaxErrors; ++round) {
        auto root = std::make_shared<toml::table>();
        try {
            *root = toml::parse(text, source);
        } catch (const toml::parse_error& e) {
            // The TOML parser stops at its first fault: nothing after it is known.
            out.errors.push_back(fmt::format("{}: {}", where(source, e.source()), e.description()));
            out.complete = false;
            return out;
        }
        for (const auto& pos : reported) (void)erase_at(*root, pos);
        try {
            DaemonConfig cfg = parse_config_table(root, source);
            const DevicePlan plan = build_devices(cfg);
            out.devices = cfg.devices.size();
            check_binds(cfg, out);
            check_seat_exit(plan, out);
            check_access_groups(cfg, out);
            return out;
        } catch (const ConfigError& e) {
            out.errors.push_back(e.what());
            if (!e.at() || erase_at(*root, e.at()) == Erased::no) {
                out.complete = false;
                return out;
            }
            reported.push_back(e.at());
        } catch (const std::exception& e) {
            out.errors.push_back(fmt::format("{}: {}", source, e.what()));
            out.complete = false;
            return out;
        }
    }
    out.complete = false;
    return out;
}

} // namespace fovea

#include "access.h"

#include <grp.h>
#include <pwd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>

#include <fmt/format.h>

namespace fovea {

namespace {
std::vector<gid_t> resolve(const std::vector<std::string>& names) {
    std::vector<gid_t> out;
    for (const std::string& n : names) {
        group g{}, *res = nullptr;
        char buf[16384];
        if (getgrnam_r(n.c_str(), &g, buf, sizeof buf, &res) == 0 && res) out.push_back(res->gr_gid);
    }
    return out;
}
} // namespace

std::string Peer::user() const {
    passwd pw{}, *res = nullptr;
    char buf[16384];
    if (getpwuid_r(uid, &pw, buf, sizeof buf, &res) == 0 && res) return res->pw_name;
    return std::to_string(uid);
}

std::string Peer::describe() const {
    if (!known) return "a peer of unknown credentials";
    return fmt::format("uid {} ({}) pid {}", uid, user(), pid);
}

Peer read_peer(int fd) {
    Peer p;
    ucred c{};
    socklen_t len = sizeof c;
    if (getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &c, &len) != 0 || len != sizeof c) return p;
    p.pid = c.pid;
    p.uid = c.uid;
    p.gid = c.gid;
    p.known = true;
    gid_t g[256];
    len = sizeof g;
    if (getsockopt(fd, SOL_SOCKET, SO_PEERGROUPS, g, &len) == 0) p.groups.assign(g, g + len / sizeof(gid_t));
    return p;
}

const char* role_name(Role r) {
    switch (r) {
    case Role::Reader: return "reader";
    case Role::Operator: return "operator";
    default: return "none";
    }
}

Access::Access(const AccessConfig& cfg)
    : cfg_(cfg), reader_gids_(resolve(cfg.reader_groups)), operator_gids_(resolve(cfg.operator_groups)),
      self_(geteuid()) {}

bool Access::in_any(const Peer& p, const std::vector<gid_t>& gids) const {
    for (gid_t g : gids)
        if (p.gid == g || std::find(p.groups.begin(), p.groups.end(), g) != p.groups.end()) return true;
    return false;
}

Role Access::role(const Peer& p) const {
    if (!p.known) return Role::None;
    if (p.uid == 0 || p.uid == self_ || in_any(p, operator_gids_)) return Role::Operator;
    // Without an [access] table anyone who can connect (the socket's own
    // permissions decide) is a reader.
    if (!cfg_.configured || in_any(p, reader_gids_)) return Role::Reader;
    return Role::None;
}

std::string Access::group_list(const std::vector<std::string>& names) {
    if (names.empty()) return "any group (none is configured)";
    std::string out;
    for (size_t i = 0; i < names.size(); ++i)
        out += (i ? (i + 1 == names.size() ? " or " : ", ") : "") + names[i];
    return out;
}

std::string Access::check(std::string_view cmd, Role need, const Peer& p) const {
    Role have = role(p);
    if (int(have) >= int(need)) return "";
    if (!p.known) return fmt::format("{} needs the {} role; the peer's credentials could not be read", cmd, role_name(need));
    // Operators come from the operator groups (and root, the daemon's uid);
    // readers from either list.
    std::string groups = group_list(need == Role::Operator ? cfg_.operator_groups : cfg_.reader_groups);
    return fmt::format("{} needs the {} role; uid {} ({}) is not in {}", cmd, role_name(need), p.uid, p.user(), groups);
}

} // namespace fovea

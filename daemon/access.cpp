#include "access.h"

#include <grp.h>
#include <pwd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <fmt/format.h>

#include "log.h"

namespace fovea {

namespace {

// Calls lookup(buf, size) with a buffer grown while it answers ERANGE (a
// group with many members, as LDAP's are, outgrows any fixed size); returns
// its last answer.
template <typename F>
int with_growing_buffer(size_t first, F lookup) {
    std::vector<char> buf(first);
    for (;;) {
        const int e = lookup(buf.data(), buf.size());
        if (e != ERANGE || buf.size() >= kMaxNssBuffer) return e;
        buf.resize(buf.size() * 2);
    }
}

} // namespace

GroupLookup lookup_group(const std::string& name, size_t first_buffer) {
    GroupLookup out;
    const int e = with_growing_buffer(first_buffer, [&](char* buf, size_t n) {
        group g{}, *res = nullptr;
        const int r = getgrnam_r(name.c_str(), &g, buf, n, &res);
        if (r == 0 && res) out.gid = res->gr_gid;
        return r;
    });
    if (!out.gid) out.error = e ? std::strerror(e) : "no such group on this machine";
    return out;
}

std::string Peer::user() const {
    std::string name = std::to_string(uid);
    with_growing_buffer(16384, [&](char* buf, size_t n) {
        passwd pw{}, *res = nullptr;
        const int r = getpwuid_r(uid, &pw, buf, n, &res);
        if (r == 0 && res) name = res->pw_name;
        return r;
    });
    return name;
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
    // Up to NGROUPS_MAX (65536) groups: on ERANGE the kernel says how many
    // bytes it needs (a fixed 256 gave a member of more an empty list, then a
    // false "not in group").
    p.groups.resize(256);
    for (int tries = 0; tries < 4; ++tries) {
        len = socklen_t(p.groups.size() * sizeof(gid_t));
        if (getsockopt(fd, SOL_SOCKET, SO_PEERGROUPS, p.groups.data(), &len) == 0) {
            p.groups.resize(len / sizeof(gid_t));
            return p;
        }
        if (errno != ERANGE) break;
        p.groups.resize(len / sizeof(gid_t) + 1); // it may have joined more since
    }
    p.groups.clear();
    return p;
}

const char* role_name(Role r) {
    switch (r) {
    case Role::Reader: return "reader";
    case Role::Operator: return "operator";
    default: return "none";
    }
}

namespace {
void resolve(const std::vector<std::string>& names, const char* key, std::vector<gid_t>& gids,
             std::vector<std::string>& warnings) {
    for (const std::string& n : names) {
        GroupLookup g = lookup_group(n);
        if (g.gid) gids.push_back(*g.gid);
        else
            warnings.push_back(fmt::format("[access] {}: group \"{}\" does not resolve ({}); it grants nobody a role "
                                           "until it exists and the configuration is reloaded",
                                           key, n, g.error));
    }
}
} // namespace

AccessGroups resolve_groups(const AccessConfig& cfg) {
    AccessGroups out;
    resolve(cfg.reader_groups, "reader_groups", out.reader, out.warnings);
    resolve(cfg.operator_groups, "operator_groups", out.operators, out.warnings);
    // Without an [access] table the defaults name groups a deployment may
    // not have made (configuration.md): nothing to warn about.
    if (!cfg.configured) out.warnings.clear();
    return out;
}

Access::Access(const AccessConfig& cfg) : cfg_(cfg), self_(geteuid()) {
    AccessGroups g = resolve_groups(cfg);
    reader_gids_ = std::move(g.reader);
    operator_gids_ = std::move(g.operators);
    for (const std::string& w : g.warnings) log_warn("{}", w); // at start and at every reload
}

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

// Roles for people on the control and command sockets: the peer's
// credentials come from the kernel (SO_PEERCRED, SO_PEERGROUPS), its role
// from the [access] groups. Readers may look (ping, status, devices,
// streams, subscribe, unsubscribe); operators may also act (calibrate,
// validate, reload, device and actuator commands). Root and the daemon's own
// uid are always operators.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "config.h"

namespace fovea {

struct Peer {
    pid_t pid = 0;
    uid_t uid = 0;
    gid_t gid = 0;
    std::vector<gid_t> groups; // supplementary groups of the peer process
    bool known = false;        // credentials were read
    std::string user() const;  // "alice", or the number
    std::string describe() const; // "uid 1001 (alice) pid 4242"
};

// Reads the connected peer of a Unix socket. known = false if the kernel
// would not say (then the peer gets no role).
Peer read_peer(int fd);

// A group name looked up (getgrnam_r, its buffer grown on ERANGE up to
// kMaxNssBuffer): the gid, or why not.
constexpr size_t kMaxNssBuffer = size_t(16) << 20;
struct GroupLookup {
    std::optional<gid_t> gid;
    std::string error;
};
GroupLookup lookup_group(const std::string& name, size_t first_buffer = 16384);

// The [access] group names as gids, and (when an [access] table was given)
// a warning naming each one that does not resolve (a typo, a group not
// created yet): it grants nobody a role.
struct AccessGroups {
    std::vector<gid_t> reader, operators;
    std::vector<std::string> warnings;
};
AccessGroups resolve_groups(const AccessConfig& cfg);

enum class Role { None = 0, Reader = 1, Operator = 2 };
const char* role_name(Role r);

class Access {
public:
    // Group names are resolved now (and again on reload): a group created
    // later counts after the next reload. One that does not resolve is
    // logged as a warning (resolve_groups).
    explicit Access(const AccessConfig& cfg = {});
    Role role(const Peer& p) const;
    // "" if p may run cmd needing `need`; else the refusal, naming the
    // missing right: "reload needs the operator role; uid 1001 (alice) is
    // not in fovea-operator".
    std::string check(std::string_view cmd, Role need, const Peer& p) const;

private:
    bool in_any(const Peer& p, const std::vector<gid_t>& gids) const;
    static std::string group_list(const std::vector<std::string>& names);

    AccessConfig cfg_;
    std::vector<gid_t> reader_gids_, operator_gids_;
    uid_t self_;
};

} // namespace fovea

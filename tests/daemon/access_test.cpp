// Access (daemon/access.h) against the machine's real group database and a
// real peer: a name looked up with too small a buffer is looked up again
// with a larger one (before: a group with many members, as LDAP's are,
// silently resolved to nothing); a name that does not resolve is a warning
// naming it; a peer in more than 256 supplementary groups keeps them all
// (before: an empty list and a false "not in group").
#include "access.h"

#include <grp.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>

#include <gtest/gtest.h>

using namespace fovea;

TEST(Access, AGroupIsLookedUpAgainWithALargerBuffer) {
    const group* root = getgrgid(0);
    ASSERT_TRUE(root);
    GroupLookup g = lookup_group(root->gr_name, 1); // far too small: ERANGE first
    ASSERT_TRUE(g.gid) << g.error;
    EXPECT_EQ(*g.gid, 0u);
}

TEST(Access, AGroupThatDoesNotResolveIsAWarningNamingIt) {
    GroupLookup g = lookup_group("fovea-no-such-group");
    EXPECT_FALSE(g.gid);
    EXPECT_EQ(g.error, "no such group on this machine");
    AccessConfig cfg;
    cfg.configured = true;
    cfg.reader_groups = {getgrgid(0)->gr_name};
    cfg.operator_groups = {"fovea-no-such-group"};
    AccessGroups r = resolve_groups(cfg);
    EXPECT_EQ(r.reader, std::vector<gid_t>{0});
    EXPECT_TRUE(r.operators.empty());
    ASSERT_EQ(r.warnings.size(), 1u);
    EXPECT_NE(r.warnings[0].find("[access] operator_groups: group \"fovea-no-such-group\" does not resolve"),
              std::string::npos)
        << r.warnings[0];
    cfg.configured = false; // the built-in defaults: groups a deployment may not have made
    EXPECT_TRUE(resolve_groups(cfg).warnings.empty());
}

// A child in 300 supplementary groups connects; the server reads them all,
// and the last one grants its role.
TEST(Access, APeerInManyGroupsKeepsThemAll) {
    if (geteuid() != 0) GTEST_SKIP() << "needs root (setgroups) to make a peer in 300 groups";
    const group* member = getgrgid(0);
    ASSERT_TRUE(member);
    std::vector<gid_t> gids;
    for (gid_t g = 0; g < 299; ++g) gids.push_back(200000 + g);
    gids.push_back(member->gr_gid);

    int lfd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    const std::string name = "fovea-access-test-" + std::to_string(getpid()); // abstract: no file
    std::memcpy(a.sun_path + 1, name.data(), name.size());
    const socklen_t alen = socklen_t(offsetof(sockaddr_un, sun_path) + 1 + name.size());
    ASSERT_EQ(bind(lfd, reinterpret_cast<sockaddr*>(&a), alen), 0) << std::strerror(errno);
    ASSERT_EQ(listen(lfd, 1), 0);
    const pid_t pid = fork();
    if (pid == 0) {
        if (setgroups(gids.size(), gids.data()) != 0) _exit(2);
        int c = socket(AF_UNIX, SOCK_STREAM, 0);
        if (connect(c, reinterpret_cast<sockaddr*>(&a), alen) != 0) _exit(3);
        char b;
        (void)!read(c, &b, 1); // until the server is done with it
        _exit(0);
    }
    const int fd = accept4(lfd, nullptr, nullptr, SOCK_CLOEXEC);
    ASSERT_GE(fd, 0);
    Peer p = read_peer(fd);
    close(fd);
    close(lfd);
    int status = -1;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
    ASSERT_TRUE(p.known);
    std::sort(gids.begin(), gids.end()); // the kernel keeps them sorted
    std::sort(p.groups.begin(), p.groups.end());
    EXPECT_EQ(p.groups, gids);
    p.uid = 4242; // not root nor the daemon's uid: the role comes from the groups alone
    p.gid = 4242;
    AccessConfig cfg;
    cfg.configured = true;
    cfg.reader_groups = {};
    cfg.operator_groups = {member->gr_name};
    EXPECT_EQ(Access(cfg).role(p), Role::Operator);
}

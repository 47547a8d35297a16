// Roles for people: the control and command sockets read the peer's
// credentials (SO_PEERCRED). A second, unprivileged uid (nobody, through
// setpriv) is a reader when its group is a reader group: it may look, and
// every operator command it sends is refused naming the missing right and
// changes nothing. Needs root (to switch uid); skipped with a message
// otherwise.
#include <gtest/gtest.h>

#include <grp.h>
#include <pwd.h>
#include <sys/stat.h>

#include "daemon_process.h"
#include "fovea_command.h"
#include "segment_view.h"

using namespace fovea::test;

namespace {

// The client, run as nobody: JSON lines and one binary command, one answer per line on stdout.
const char* kClient = R"(import json, socket, struct, sys
run = sys.argv[1]
c = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
c.connect(run + "/control")
f = c.makefile("rwb")
for line in sys.argv[2:]:
    f.write(line.encode() + b"\n"); f.flush()
    print(f.readline().decode().strip())
s = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
s.connect(run + "/command")
cmd = struct.pack("<IHHIIQ32s8d", 0x444D4346, 1, 1, 120, 1, 5, b"arm", 9.0, 0, 0, 0, 0, 0, 0, 0)
s.send(cmd)
r = s.recv(256)
status, size, error = struct.unpack_from("<HII", r, 6)
print(json.dumps({"status": status, "error": error, "reason": r[104:200].split(b"\0")[0].decode()}))
)";

bool can_switch_uid() {
    return geteuid() == 0 && getpwnam("nobody") && getgrnam("nogroup") && access("/usr/bin/setpriv", X_OK) == 0 &&
           access("/usr/bin/python3", X_OK) == 0;
}

std::string config(const std::string& access) {
    return "[udp]\nenabled = false\n\n" + access +
           "\n[[device]]\nname = \"arm\"\ndriver = \"synthetic_actuator\"\n";
}

// Lets nobody reach the sockets (as a deployment's socket group would):
// opens the folders from the runtime folder up to the test's own temporary
// folder, and nothing above it (/tmp must keep its sticky bit).
void open_to_nogroup(const std::string& runtime) {
    gid_t g = getgrnam("nogroup")->gr_gid;
    for (std::string p = runtime; p.rfind(kTempPrefix, 0) == 0; p = p.substr(0, p.rfind('/'))) chmod(p.c_str(), 0755);
    for (const char* s : {"/control", "/command"}) {
        std::string p = runtime + s;
        (void)!chown(p.c_str(), 0, g);
    }
    struct stat tmp{};
    ASSERT_EQ(stat("/tmp", &tmp), 0);
    EXPECT_EQ(tmp.st_mode & 07777, 01777u) << "/tmp is left as the system made it";
}

std::vector<nlohmann::json> as_nobody(const std::string& runtime, const std::vector<std::string>& lines) {
    TempDir t;
    chmod(t.path.c_str(), 0755);
    std::string script = t.file("client.py", kClient);
    chmod(script.c_str(), 0644);
    std::vector<std::string> argv{"/usr/bin/setpriv", "--reuid=nobody", "--regid=nogroup", "--clear-groups",
                                  "/usr/bin/python3", script, runtime};
    argv.insert(argv.end(), lines.begin(), lines.end());
    std::string out = t.path + "/out";
    pid_t pid = spawn(argv, out);
    int st = 0;
    waitpid(pid, &st, 0);
    std::vector<nlohmann::json> got;
    std::istringstream in(read_file(out));
    for (std::string l; std::getline(in, l);) {
        auto j = nlohmann::json::parse(l, nullptr, false);
        if (j.is_discarded()) ADD_FAILURE() << "client said: " << l;
        else got.push_back(j);
    }
    return got;
}

} // namespace

TEST(Access, AReaderLooksButCannotAct) {
    if (!can_switch_uid()) GTEST_SKIP() << "needs root, setpriv, python3 and the nobody/nogroup ids to run a client "
                                           "as a second uid";
    DaemonProcess d(config("[access]\nreader_groups = [\"nogroup\"]\noperator_groups = [\"fovea-operator\"]\n"));
    ASSERT_TRUE(eventually([&] { return d.status()["devices"][0]["state"] == "streaming"; }));
    open_to_nogroup(d.runtime());
    SegmentView v(d.runtime());
    const uint32_t st = *v.find("actuator.state@arm");
    ASSERT_TRUE(eventually([&] { return v.write_seq(st) > 0; }));
    auto before = *v.latest<fovea_actuator_state>(st);

    auto got = as_nobody(d.runtime(), {R"({"cmd":"ping"})", R"({"cmd":"status"})", R"({"cmd":"streams"})",
                                       R"({"cmd":"actuator","device":"arm","op":"set_target","target":[9]})",
                                       R"({"cmd":"reload"})", R"({"cmd":"device","name":"arm","receive":true})"});
    ASSERT_EQ(got.size(), 7u);
    EXPECT_EQ(got[0]["ok"], true);
    EXPECT_EQ(got[0]["role"], "reader");
    EXPECT_EQ(got[1]["ok"], true) << got[1].dump().substr(0, 200);
    EXPECT_EQ(got[2]["ok"], true);
    EXPECT_EQ(got[3]["ok"], false);
    EXPECT_EQ(got[3]["error"], "actuator needs the operator role; uid 65534 (nobody) is not in fovea-operator");
    EXPECT_EQ(got[4]["error"], "reload needs the operator role; uid 65534 (nobody) is not in fovea-operator");
    EXPECT_EQ(got[5]["error"], "device needs the operator role; uid 65534 (nobody) is not in fovea-operator");
    EXPECT_EQ(got[6]["status"], FOVEA_CMD_REFUSED);
    EXPECT_EQ(got[6]["error"], FOVEA_CMD_EPERMISSION);
    EXPECT_EQ(got[6]["reason"], "set_target needs the operator role; uid 65534 (nobody) is not in fovea-operator");

    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    auto after = *v.latest<fovea_actuator_state>(st);
    EXPECT_EQ(after.command_seq, before.command_seq);
    EXPECT_FLOAT_EQ(after.position[0], before.position[0]) << "nothing moved";
    // root is always an operator.
    auto rep = d.request({{"cmd", "actuator"}, {"device", "arm"}, {"op", "set_target"}, {"target", {9}}});
    EXPECT_EQ(rep["status"], "accepted") << rep.dump();
}

TEST(Access, APeerInNoReaderGroupIsRefusedEverything) {
    if (!can_switch_uid()) GTEST_SKIP() << "needs root, setpriv, python3 and the nobody/nogroup ids to run a client "
                                           "as a second uid";
    DaemonProcess d(config("[access]\nreader_groups = [\"fovea\"]\n"));
    open_to_nogroup(d.runtime());
    auto got = as_nobody(d.runtime(), {R"({"cmd":"status"})", R"({"cmd":"subscribe","streams":["gaze"]})"});
    ASSERT_EQ(got.size(), 3u);
    EXPECT_EQ(got[0]["error"], "status needs the reader role; uid 65534 (nobody) is not in fovea");
    EXPECT_EQ(got[1]["error"], "subscribe needs the reader role; uid 65534 (nobody) is not in fovea");
    EXPECT_EQ(d.status()["streams"][0]["demand"], 0) << "the refused subscription declared nothing";
    EXPECT_EQ(got[2]["error"], FOVEA_CMD_EPERMISSION);
}

// A configured group that does not exist (a typo, a group not created yet)
// grants nobody a role: the daemon says so, naming it, at start and at every
// reload (before: nothing was said).
TEST(Access, AGroupThatDoesNotResolveIsLoggedAtStartAndReload) {
    DaemonProcess d(config("[access]\noperator_groups = [\"fovea-no-such-group\"]\n"));
    const std::string warning = "[access] operator_groups: group \"fovea-no-such-group\" does not resolve";
    auto count = [&] {
        const std::string log = d.log();
        size_t n = 0;
        for (size_t at = log.find(warning); at != std::string::npos; at = log.find(warning, at + 1)) ++n;
        return n;
    };
    EXPECT_EQ(count(), 1u) << d.log();
    ASSERT_EQ(d.request({{"cmd", "reload"}})["ok"], true);
    EXPECT_TRUE(eventually([&] { return count() == 2; })) << d.log();
}

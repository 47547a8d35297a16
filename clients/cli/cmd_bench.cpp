// fovea bench NAME [args]: runs the bench program fovea-bench-NAME that sits
// beside this executable (latency, devices, filter, vergence, events, ...).
#include <limits.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "commands.h"

namespace fovea::cli {

int cmd_bench(const Args& a) {
    if (a.empty() || a[0].rfind("-", 0) == 0) {
        std::fprintf(stderr, "usage: fovea bench NAME [--json] [options]\nbenches here:");
        for (auto& e : std::filesystem::directory_iterator(self_dir())) {
            std::string n = e.path().filename().string();
            if (n.rfind("fovea-bench-", 0) == 0) std::fprintf(stderr, " %s", n.c_str() + 12);
        }
        std::fprintf(stderr, "\n");
        return 2;
    }
    std::string prog = self_dir() + "/fovea-bench-" + a[0];
    std::vector<char*> argv{prog.data()};
    for (size_t i = 1; i < a.size(); ++i) argv.push_back(const_cast<char*>(a[i].c_str()));
    argv.push_back(nullptr);
    execv(prog.c_str(), argv.data());
    std::fprintf(stderr, "fovea bench: no benchmark '%s' (%s: %s)\n", a[0].c_str(), prog.c_str(), std::strerror(errno));
    return 2;
}

std::string self_dir() {
    char buf[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) return ".";
    buf[n] = 0;
    std::string s(buf);
    return s.substr(0, s.rfind('/'));
}

} // namespace fovea::cli

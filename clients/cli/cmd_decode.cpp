// fovea decode DEVICE [options] < capture: runs fovea-decode beside this
// executable (the codecs live in adaptors/; the CLI links only the client
// library). Keys and formats: docs/decode.md.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "commands.h"

namespace fovea::cli {

namespace {
int exec_beside(const char* prog_name, const Args& a) {
    std::string prog = self_dir() + "/" + prog_name;
    std::vector<char*> argv{prog.data()};
    for (const auto& s : a) argv.push_back(const_cast<char*>(s.c_str()));
    argv.push_back(nullptr);
    execv(prog.c_str(), argv.data());
    std::fprintf(stderr, "fovea: cannot run %s: %s\n", prog.c_str(), std::strerror(errno));
    return 2;
}
} // namespace

int cmd_decode(const Args& a) { return exec_beside("fovea-decode", a); }
int cmd_probe(const Args& a) { return exec_beside("fovea-probe", a); }

} // namespace fovea::cli

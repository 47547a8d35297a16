// fovea plot KIND SESSION.xdf ... and fovea compare A.xdf B.xdf: the figures
// and the scanpath comparison are Python (numpy, matplotlib, pyxdf: the
// `fovea` package's fovea-plot and fovea-compare), run git-style: beside
// this executable first, then on PATH. docs/sessions.md.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "commands.h"

namespace fovea::cli {

namespace {

int exec_python_tool(const char* tool, const Args& a) {
    const std::string beside = self_dir() + "/" + tool;
    std::vector<char*> argv{const_cast<char*>(tool)};
    for (const auto& s : a) argv.push_back(const_cast<char*>(s.c_str()));
    argv.push_back(nullptr);
    if (access(beside.c_str(), X_OK) == 0) execv(beside.c_str(), argv.data());
    execvp(tool, argv.data()); // returns only when it cannot run
    const int e = errno;
    std::fprintf(stderr,
                 "fovea: cannot run %s (%s): it is the Python package fovea's command, looked for in %s and on PATH.\n"
                 "  Install it with its extras: pip install 'fovea[sessions]' (from clients/python), or the\n"
                 "  python3-fovea package; it needs Python 3 with numpy, matplotlib and pyxdf.\n",
                 tool, std::strerror(e), self_dir().c_str());
    return 2;
}

} // namespace

int cmd_plot(const Args& a) { return exec_python_tool("fovea-plot", a); }
int cmd_compare(const Args& a) { return exec_python_tool("fovea-compare", a); }

} // namespace fovea::cli

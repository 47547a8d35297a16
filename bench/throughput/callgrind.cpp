// Instructions per sample under callgrind: two runs of this very binary that
// differ only in the sample count; the difference divided by the difference in
// samples removes start-up and set-up, and valgrind's count is exact.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "throughput.h"

namespace fovea::bench {

namespace {

// Total Ir of one run, or -1.
double run_once(const std::string& self, const std::string& phase, uint64_t samples, std::string& err) {
    TempRuntime rt;
    const std::string out = rt.path() + "/callgrind.out";
    const std::string cmd = fmt::format(
        "valgrind --tool=callgrind --callgrind-out-file={} {} --phase {} --samples {} --rounds 1 --no-pin "
        ">/dev/null 2>{}/valgrind.log",
        out, self, phase, samples, rt.path());
    if (std::system(cmd.c_str()) != 0) {
        err = "valgrind run failed: " + cmd;
        return -1;
    }
    std::ifstream f(out);
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("summary:", 0) == 0) return std::stod(line.substr(8));
    err = "no summary line in " + out;
    return -1;
}

} // namespace

nlohmann::json callgrind_figures(const std::string& self) {
    if (std::system("valgrind --version >/dev/null 2>&1") != 0)
        return {{"skipped", "valgrind is not installed (scripts/bootstrap.sh installs it)"}};
    nlohmann::json out;
    constexpr uint64_t kSmall = 4'000, kLarge = 24'000;
    for (const char* phase : {"publish", "graph"}) {
        std::string err;
        const double a = run_once(self, phase, kSmall, err);
        const double b = a < 0 ? -1 : run_once(self, phase, kLarge, err);
        if (b < 0) return {{"skipped", err}};
        out[fmt::format("instructions_per_sample_{}", phase)] = std::round((b - a) / double(kLarge - kSmall));
    }
    out["samples"] = {kSmall, kLarge};
    return out;
}

} // namespace fovea::bench

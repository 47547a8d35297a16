// The control socket's JSON requests (daemon/control_server.cpp and the
// daemon's handler), over the real socket of a running fovead: the input is
// what one connection sends before it closes. Every complete line gets one
// answer line, each a JSON object whose first key is "ok", and the daemon
// keeps serving (the harness's next status request must work).
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>

#include "daemon_harness.h"

using namespace fovea;

namespace {
// Lines the server must answer: complete ones that are not blank.
size_t expected_answers(std::string_view in) {
    size_t n = 0, i = 0;
    while (i < in.size()) {
        size_t j = in.find('\n', i);
        if (j == std::string_view::npos) break; // unterminated at EOF: dropped with the connection
        std::string_view line = in.substr(i, j - i);
        i = j + 1;
        if (line.size() > ControlServer::kMaxLine) ++n;
        else {
            if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
            if (line.find_first_not_of(" \t") != std::string_view::npos) ++n;
        }
    }
    return n;
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    auto& d = fuzz::DaemonHarness::get();
    std::string_view in(reinterpret_cast<const char*>(data), size);
    const std::string out = d.control_exchange(data, size);
    std::istringstream lines(out);
    size_t answers = 0;
    for (std::string line; std::getline(lines, line);) {
        auto j = nlohmann::json::parse(line, nullptr, false);
        FUZZ_CHECK(!j.is_discarded() && j.is_object());
        FUZZ_CHECK(line.rfind("{\"ok\":", 0) == 0);
        ++answers;
    }
    // calibrate/validate answer progress lines of their own.
    if (in.find("calibrate") == std::string_view::npos && in.find("validate") == std::string_view::npos)
        FUZZ_CHECK(answers == expected_answers(in));
    return 0;
}

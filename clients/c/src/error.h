// Thread-local last-error message of libfovea.
#pragma once

#include <iterator>
#include <string>

#include <fmt/format.h>

namespace fovea::client {

std::string& last_error();

// Formats into the thread's message in place: once its capacity has grown to
// the longest message, a failure allocates nothing (a TIMEOUT or NO_DATA
// return is a normal result inside a game's frame loop).
template <typename... A>
int fail(int code, fmt::format_string<A...> f, A&&... a) {
    std::string& e = last_error();
    e.clear();
    fmt::format_to(std::back_inserter(e), f, std::forward<A>(a)...);
    return code;
}

} // namespace fovea::client

// Thread-local last-error message of libfovea.
#pragma once

#include <string>

#include <fmt/format.h>

namespace fovea::client {

std::string& last_error();

template <typename... A>
int fail(int code, fmt::format_string<A...> f, A&&... a) {
    last_error() = fmt::format(f, std::forward<A>(a)...);
    return code;
}

} // namespace fovea::client

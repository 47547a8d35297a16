// Minimal leveled logging to stderr (journald adds its own timestamps).
#pragma once

#include <cstdio>

#include <fmt/format.h>

namespace fovea {

enum class LogLevel { Error = 0, Warn = 1, Info = 2, Debug = 3 };
inline LogLevel& log_level() {
    static LogLevel level = LogLevel::Info;
    return level;
}

template <typename... A>
void log_at(LogLevel l, const char* tag, fmt::format_string<A...> f, A&&... a) {
    if (l > log_level()) return;
    std::string s = fmt::format(f, std::forward<A>(a)...);
    std::fprintf(stderr, "fovead: %s%s\n", tag, s.c_str());
}
template <typename... A> void log_error(fmt::format_string<A...> f, A&&... a) { log_at(LogLevel::Error, "error: ", f, std::forward<A>(a)...); }
template <typename... A> void log_warn(fmt::format_string<A...> f, A&&... a) { log_at(LogLevel::Warn, "warning: ", f, std::forward<A>(a)...); }
template <typename... A> void log_info(fmt::format_string<A...> f, A&&... a) { log_at(LogLevel::Info, "", f, std::forward<A>(a)...); }
template <typename... A> void log_debug(fmt::format_string<A...> f, A&&... a) { log_at(LogLevel::Debug, "debug: ", f, std::forward<A>(a)...); }

} // namespace fovea

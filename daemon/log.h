// Minimal leveled logging to stderr. Under systemd, when stderr is the journal
// ($JOURNAL_STREAM names its device:inode), every line starts with its syslog
// priority ("<3>" error ... "<7>" debug, sd-daemon(3)), so `journalctl -p
// warning` filters them; journald adds timestamps and the identifier itself.
#pragma once

#include <stdlib.h>
#include <sys/stat.h>

#include <cstdio>

#include <fmt/format.h>

#include "foundation/escape.h"

namespace fovea {

enum class LogLevel { Error = 0, Warn = 1, Info = 2, Debug = 3 };
inline LogLevel& log_level() {
    static LogLevel level = LogLevel::Info;
    return level;
}

// True when stderr is connected to journald (checked once).
inline bool log_to_journal() {
    static const bool journal = [] {
        const char* js = getenv("JOURNAL_STREAM");
        struct stat st;
        if (!js || fstat(2, &st) != 0) return false;
        unsigned long long dev = 0, ino = 0;
        return std::sscanf(js, "%llu:%llu", &dev, &ino) == 2 && dev == st.st_dev && ino == st.st_ino;
    }();
    return journal;
}

// The syslog priority of a level: LOG_ERR, LOG_WARNING, LOG_INFO, LOG_DEBUG.
inline int log_priority(LogLevel l) {
    static constexpr int kPriority[] = {3, 4, 6, 7};
    return kPriority[int(l)];
}

// One line, always: control characters in s (which often quotes device bytes,
// configured names or a client's request) are escaped here, in the one place
// every message passes.
inline void log_line(LogLevel l, const char* tag, const std::string& s) {
    const std::string safe = escape_control(s);
    if (log_to_journal()) std::fprintf(stderr, "<%d>%s%s\n", log_priority(l), tag, safe.c_str());
    else std::fprintf(stderr, "fovead: %s%s\n", tag, safe.c_str());
}

template <typename... A>
void log_at(LogLevel l, const char* tag, fmt::format_string<A...> f, A&&... a) {
    if (l > log_level()) return;
    log_line(l, tag, fmt::format(f, std::forward<A>(a)...));
}
template <typename... A> void log_error(fmt::format_string<A...> f, A&&... a) { log_at(LogLevel::Error, "error: ", f, std::forward<A>(a)...); }
template <typename... A> void log_warn(fmt::format_string<A...> f, A&&... a) { log_at(LogLevel::Warn, "warning: ", f, std::forward<A>(a)...); }
template <typename... A> void log_info(fmt::format_string<A...> f, A&&... a) { log_at(LogLevel::Info, "", f, std::forward<A>(a)...); }
template <typename... A> void log_debug(fmt::format_string<A...> f, A&&... a) { log_at(LogLevel::Debug, "debug: ", f, std::forward<A>(a)...); }

} // namespace fovea

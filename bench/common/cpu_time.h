// This process's CPU time (user + system), for benches that report what a
// reader or a writer cost besides how fast it was.
#pragma once

#include <sys/resource.h>

namespace fovea::bench {

inline double process_cpu_seconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + double(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

} // namespace fovea::bench

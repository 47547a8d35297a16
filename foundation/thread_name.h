// Names the calling thread as `top -H`, `ps -L`, perf and gdb show it (and
// as an admin pins it: taskset by the name in /proc/PID/task/*/comm). The
// kernel keeps 15 bytes; a longer name is cut.
#pragma once

#include <pthread.h>

#include <string>
#include <string_view>

namespace fovea {

inline void set_thread_name(std::string_view name) {
    const std::string cut(name.substr(0, 15));
    pthread_setname_np(pthread_self(), cut.c_str());
}

} // namespace fovea

// Child processes for the benchmarks: spawn, capture stdout, wait.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace fovea::cli {

pid_t spawn(const std::vector<std::string>& argv);                   // inherits stdout
pid_t spawn_capture(const std::vector<std::string>& argv, int* out_fd); // stdout to a pipe
std::string read_all_and_wait(pid_t pid, int fd);
std::string run_capture(const std::vector<std::string>& argv);
int run_status(const std::vector<std::string>& argv); // exit status, output discarded
[[noreturn]] void exec_replace(const std::vector<std::string>& argv);

} // namespace fovea::cli

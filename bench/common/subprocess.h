// Child processes for the benchmarks: spawn, capture stdout, wait; and CPU affinity.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace fovea::bench {

// cpus: CPU numbers the child may run on (empty = inherit).
using Cpus = std::vector<int>;
pid_t spawn(const std::vector<std::string>& argv, const Cpus& cpus = {});  // inherits stdout
pid_t spawn_capture(const std::vector<std::string>& argv, int* out_fd, const Cpus& cpus = {});
std::string read_all_and_wait(pid_t pid, int fd);
std::string run_capture(const std::vector<std::string>& argv, const Cpus& cpus = {});
int run_status(const std::vector<std::string>& argv); // exit status, output discarded
// Moves every thread of a running process onto cpus.
void set_process_affinity(pid_t pid, const Cpus& cpus);
// Moves the calling thread onto cpus.
void set_thread_affinity(const Cpus& cpus);
[[noreturn]] void exec_replace(const std::vector<std::string>& argv);
// Directory of the running executable (where fovead and the benches live).
std::string self_dir();

} // namespace fovea::bench

#include "subprocess.h"

#include <fcntl.h>
#include <sched.h>
#include <limits.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>


namespace fovea::bench {

namespace {
std::vector<char*> c_argv(const std::vector<std::string>& argv) {
    std::vector<char*> v;
    for (const auto& s : argv) v.push_back(const_cast<char*>(s.c_str()));
    v.push_back(nullptr);
    return v;
}

cpu_set_t cpu_set_of(const Cpus& cpus) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int c : cpus) CPU_SET(c, &set);
    return set;
}

pid_t fork_exec(const std::vector<std::string>& argv, int out_fd, bool quiet, const Cpus& cpus = {}) {
    auto v = c_argv(argv);
    pid_t pid = fork();
    if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    if (pid == 0) {
        if (!cpus.empty()) set_thread_affinity(cpus);
        if (out_fd >= 0) dup2(out_fd, STDOUT_FILENO);
        if (quiet) {
            int null = open("/dev/null", O_WRONLY);
            dup2(null, STDOUT_FILENO);
            dup2(null, STDERR_FILENO);
        }
        execv(v[0], v.data());
        execvp(v[0], v.data());
        _exit(127);
    }
    return pid;
}
} // namespace

std::string self_dir() {
    char buf[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) return ".";
    buf[n] = 0;
    std::string s(buf);
    return s.substr(0, s.rfind('/'));
}

pid_t spawn(const std::vector<std::string>& argv, const Cpus& cpus) { return fork_exec(argv, -1, false, cpus); }

pid_t spawn_capture(const std::vector<std::string>& argv, int* out_fd, const Cpus& cpus) {
    int p[2];
    if (pipe2(p, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    pid_t pid = fork_exec(argv, p[1], false, cpus);
    close(p[1]);
    *out_fd = p[0];
    return pid;
}

std::string read_all_and_wait(pid_t pid, int fd) {
    std::string s;
    char buf[4096];
    ssize_t n;
    while ((n = read(fd, buf, sizeof buf)) > 0 || (n < 0 && errno == EINTR))
        if (n > 0) s.append(buf, size_t(n));
    close(fd);
    waitpid(pid, nullptr, 0);
    return s;
}

std::string run_capture(const std::vector<std::string>& argv, const Cpus& cpus) {
    int fd;
    pid_t pid = spawn_capture(argv, &fd, cpus);
    return read_all_and_wait(pid, fd);
}

int run_status(const std::vector<std::string>& argv) {
    pid_t pid = fork_exec(argv, -1, true);
    int st = 0;
    waitpid(pid, &st, 0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}

void set_process_affinity(pid_t pid, const Cpus& cpus) {
    const cpu_set_t set = cpu_set_of(cpus);
    std::error_code ec;
    for (auto& t : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec))
        sched_setaffinity(pid_t(std::stol(t.path().filename().string())), sizeof set, &set);
}

void set_thread_affinity(const Cpus& cpus) {
    const cpu_set_t set = cpu_set_of(cpus);
    sched_setaffinity(0, sizeof set, &set); // 0: the calling thread
}

void exec_replace(const std::vector<std::string>& argv) {
    auto v = c_argv(argv);
    execv(v[0], v.data());
    throw std::runtime_error(std::string("exec ") + argv[0] + ": " + std::strerror(errno));
}

} // namespace fovea::bench

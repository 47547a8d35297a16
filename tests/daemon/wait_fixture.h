// What the wait tests share (wait_counting_test, paced_wait_test): a private
// runtime folder, a gaze publish at a given record time, the wait file's gaze
// count read as a monitor would, "until that thread sleeps", and a join at
// scope exit.
#pragma once

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "fovea_ring.h"
#include "segment.h"

namespace fovea::test {

struct Dir {
    std::string path;
    explicit Dir(const std::string& what)
        : path((std::filesystem::temp_directory_path() / ("fovea-" + what + "-" + std::to_string(getpid()))).string()) {
        std::filesystem::create_directories(path);
    }
    ~Dir() { std::filesystem::remove_all(path); }
};

// Joins a thread that ends by itself when the scope ends, also when an
// ASSERT returns early: a joinable std::thread's destructor would terminate
// the binary instead of the test reporting its failure.
struct JoinOnExit {
    std::thread& t;
    ~JoinOnExit() {
        if (t.joinable()) t.join();
    }
};

inline void publish_at(Segment& seg, int64_t t_ns) {
    fovea_gaze_sample g{};
    g.h.t_host_ns = t_ns;
    seg.publish(FOVEA_STREAM_GAZE, &g);
}

// The test's own read-only view of the wait file, as a monitor.
struct WaitView {
    const fovea_wait_counts* w = nullptr;
    explicit WaitView(const std::string& dir) {
        int fd = open((dir + "/" FOVEA_WAIT_FILE).c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0) return;
        void* p = mmap(nullptr, sizeof(fovea_wait_counts), PROT_READ, MAP_SHARED, fd, 0);
        close(fd);
        if (p != MAP_FAILED) w = static_cast<const fovea_wait_counts*>(p);
    }
    ~WaitView() {
        if (w) munmap(const_cast<fovea_wait_counts*>(w), sizeof *w);
    }
    WaitView(const WaitView&) = delete;
    WaitView& operator=(const WaitView&) = delete;
    uint32_t gaze() const { return __atomic_load_n(&w->waiters[FOVEA_STREAM_GAZE], __ATOMIC_SEQ_CST); }
};

// Until thread tid sleeps (state S in /proc), at most 5 s.
inline bool wait_until_sleeping(pid_t tid) {
    for (int i = 0; i < 5000; ++i) {
        std::ifstream st("/proc/self/task/" + std::to_string(tid) + "/stat");
        std::string line;
        std::getline(st, line);
        const size_t paren = line.rfind(')');
        if (paren != std::string::npos && paren + 2 < line.size() && line[paren + 2] == 'S') return true;
        usleep(1000);
    }
    return false;
}

} // namespace fovea::test

// A small epoll loop for the daemon's main thread: control socket, signals,
// timers. Device threads and the UDP publisher never run on it.
#pragma once

#include <cstdint>
#include <functional>
#include <unordered_map>

namespace fovea {

class EventLoop {
public:
    using Handler = std::function<void(uint32_t events)>;
    EventLoop();
    ~EventLoop();
    EventLoop(const EventLoop&) = delete;
    EventLoop& operator=(const EventLoop&) = delete;

    void add(int fd, uint32_t events, Handler h);
    void remove(int fd);
    // Changes the events fd is watched for (its handler stays).
    void modify(int fd, uint32_t events);
    // Runs handlers for ready fds, waiting at most timeout_ms.
    void run_once(int timeout_ms);

private:
    int ep_;
    std::unordered_map<int, Handler> handlers_;
};

} // namespace fovea

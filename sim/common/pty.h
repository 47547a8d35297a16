// A pseudo-terminal pair for emulators and replay: the emulator owns the
// master; the adaptor opens the slave like a serial device. The slave is
// set raw at creation (no echo before the host configures it) and a stable
// symlink can point at it, so a "reconnect" (new pair) keeps the path.
#pragma once

#include <string>

namespace fovea::sim {

class Pty {
public:
    // link: optional symlink path to (re)point at the slave.
    explicit Pty(std::string link = "");
    ~Pty();
    Pty(const Pty&) = delete;
    Pty& operator=(const Pty&) = delete;

    void open();   // new pair; throws std::runtime_error
    void hangup(); // closes both ends (the host sees EOF/EIO) and removes the link
    bool is_open() const { return master_ >= 0; }
    int master() const { return master_; }
    const std::string& slave_path() const { return slave_path_; }
    // The path a host should open: the link if set, else the slave.
    const std::string& path() const { return link_.empty() ? slave_path_ : link_; }

    // Writes all bytes (blocking with poll); false if the pty is closed.
    bool write_all(const void* p, size_t n);
    // Reads what the host sent within timeout_ms; returns bytes, 0 on timeout.
    size_t read_some(void* p, size_t n, int timeout_ms);

private:
    std::string link_;
    std::string slave_path_;
    int master_ = -1, slave_keep_ = -1;
};

} // namespace fovea::sim

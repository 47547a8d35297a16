// termios serial line: raw 8N1 (or as configured) on a real tty or a pty
// slave. Modem-line ioctls a pty refuses (TIOCMBIS/TIOCMBIC/TIOCMGET) are
// tolerated: set_rts() reports false and the caller carries on.
#pragma once

#include <cstdint>
#include <string>

#include "byte_stream.h"

namespace fovea {

struct SerialSettings {
    int baud = 115200;
    int data_bits = 8;
    char parity = 'N'; // 'N', 'E', 'O'
    int stop_bits = 1;
    bool rtscts = false;  // hardware flow control
};

// Parses "8N1"-style framing into s; false if malformed.
bool parse_framing(const std::string& text, SerialSettings& s);
// True if baud is one termios knows (50 .. 4000000).
bool baud_supported(int baud);

class SerialPort final : public ByteStream {
public:
    // Opens and configures the line; throws DeviceError naming the path and errno.
    SerialPort(const std::string& path, const SerialSettings& s);
    ~SerialPort() override;
    SerialPort(const SerialPort&) = delete;
    SerialPort& operator=(const SerialPort&) = delete;

    size_t read(std::span<uint8_t> buf, int timeout_ms, int64_t* t_ns) override;
    void write(std::span<const uint8_t> bytes) override;
    bool set_rts(bool on) override;
    void flush_input() override;
    std::string describe() const override;
    int fd() const { return fd_; }

private:
    std::string path_;
    SerialSettings s_;
    int fd_ = -1;
};

} // namespace fovea

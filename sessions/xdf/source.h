// The bytes an XDF reader parses: a buffer already in memory, or a file read
// through a window of bounded size (pread), so a reader's memory does not
// grow with the file. One interface for both, so there is one chunk parser.
#pragma once

#include "sessions/xdf/format.h"

#include <span>
#include <string>
#include <vector>

namespace fovea::xdf {

// A read that failed (EIO, a file that shrank): not damage in the file, so
// a reader stops instead of skipping to the next boundary.
struct IoError : Error {
    using Error::Error;
};

// The size of fd, a file just opened for name (fd < 0: the open failed, and
// errno says why). On failure fd is closed and an Error names the file.
uint64_t opened_file_size(int fd, const std::string &name);

class Source {
  public:
    static constexpr size_t kWindow = size_t(1) << 20;
    // A file holds chunks up to this size for a streaming reader (ours: a few
    // KiB per 50 ms); a longer length is taken as damage, not allocated.
    static constexpr size_t kMaxView = size_t(64) << 20;

    explicit Source(std::span<const uint8_t> bytes) : mem_(bytes), size_(bytes.size()) {}
    // Opens path; throws Error naming it. window: the read size (tests and
    // the fuzzer pass a few bytes to cross every window edge).
    explicit Source(const std::string &path, size_t window = kWindow);
    // Takes ownership of an open file descriptor; name is for messages.
    Source(int fd, std::string name, size_t window = kWindow);
    ~Source();
    Source(const Source &) = delete;
    Source &operator=(const Source &) = delete;

    uint64_t size() const { return size_; }
    // n bytes at offset (offset + n <= size()); valid until the next view()
    // or find(). A file source refuses n above kMaxView with an Error.
    std::span<const uint8_t> view(uint64_t offset, size_t n);
    // Where the first pattern at or after from begins; size() if nowhere.
    uint64_t find(uint64_t from, std::span<const uint8_t> pattern);

  private:
    void fill(uint64_t offset, size_t n);

    std::span<const uint8_t> mem_; // the whole input, when in memory
    uint64_t size_ = 0;
    int fd_ = -1;
    std::string name_;
    size_t window_ = kWindow;
    std::vector<uint8_t> buf_; // a file's bytes [buf_at_, buf_at_ + buf_.size())
    uint64_t buf_at_ = 0;
};

} // namespace fovea::xdf

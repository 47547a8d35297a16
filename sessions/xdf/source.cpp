#include "sessions/xdf/source.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace fovea::xdf {

Source::Source(const std::string &path, size_t window)
    : Source(::open(path.c_str(), O_RDONLY | O_CLOEXEC), path, window)
{
}

uint64_t opened_file_size(int fd, const std::string &name)
{
    if (fd < 0) throw Error(name + ": cannot open: " + std::strerror(errno));
    struct stat st{};
    if (::fstat(fd, &st) != 0) {
        const int err = errno;
        ::close(fd);
        throw Error(name + ": cannot stat: " + std::strerror(err));
    }
    return static_cast<uint64_t>(st.st_size);
}

Source::Source(int fd, std::string name, size_t window)
    : size_(opened_file_size(fd, name)), fd_(fd), name_(std::move(name)), window_(std::max<size_t>(window, 16))
{
}

Source::~Source()
{
    if (fd_ >= 0) ::close(fd_);
}

std::span<const uint8_t> Source::view(uint64_t offset, size_t n)
{
    if (fd_ < 0) return mem_.subspan(offset, n);
    if (n > kMaxView)
        throw Error("byte " + std::to_string(offset) + ": " + std::to_string(n) + " bytes in one chunk, more than the " +
                    std::to_string(kMaxView >> 20) + " MiB a streaming reader takes");
    if (offset < buf_at_ || offset + n > buf_at_ + buf_.size()) fill(offset, n);
    return std::span<const uint8_t>(buf_).subspan(offset - buf_at_, n);
}

void Source::fill(uint64_t offset, size_t n)
{
    const size_t len = static_cast<size_t>(std::min<uint64_t>(std::max(n, window_), size_ - offset));
    if (buf_.capacity() > 2 * std::max(len, window_)) buf_ = {}; // after one big chunk, back to the window
    buf_.resize(len);
    buf_at_ = offset;
    for (size_t got = 0; got < len;) {
        const ssize_t r = ::pread(fd_, buf_.data() + got, len - got, static_cast<off_t>(offset + got));
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) {
            buf_.clear();
            throw IoError(name_ + ": read failed at byte " + std::to_string(offset + got) + ": " +
                          (r < 0 ? std::strerror(errno) : "the file got shorter while being read"));
        }
        got += static_cast<size_t>(r);
    }
}

uint64_t Source::find(uint64_t from, std::span<const uint8_t> pattern)
{
    const size_t step = std::max(window_, pattern.size() * 2);
    for (uint64_t at = from; at + pattern.size() <= size_;) {
        const size_t n = static_cast<size_t>(std::min<uint64_t>(step, size_ - at));
        auto b = view(at, n);
        auto it = std::search(b.begin(), b.end(), pattern.begin(), pattern.end());
        if (it != b.end()) return at + static_cast<uint64_t>(it - b.begin());
        if (at + n == size_) break;
        at += n - pattern.size() + 1; // a pattern across the window edge is found in the next one
    }
    return size_;
}

} // namespace fovea::xdf

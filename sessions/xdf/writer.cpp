#include "sessions/xdf/writer.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>

namespace fovea::xdf {

namespace {
Error io_error(const std::string &path, const char *what, int err)
{
    return Error(path + ": " + what + ": " + std::strerror(err));
}
} // namespace

Writer::Writer(std::string path, std::string_view file_header_xml) : path_(std::move(path))
{
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) throw io_error(path_, "cannot create", errno);
    append_file_start(buffer_, file_header_xml);
}

Writer::~Writer()
{
    if (fd_ >= 0) ::close(fd_);
}

Writer::Stream &Writer::stream(uint32_t id)
{
    if (id == 0 || id > streams_.size()) throw Error(path_ + ": no stream with id " + std::to_string(id));
    return streams_[id - 1];
}

const Writer::Stream &Writer::stream(uint32_t id) const { return const_cast<Writer *>(this)->stream(id); }

uint32_t Writer::add_stream(const StreamInfo &info)
{
    const std::string xml = stream_header_xml(info);
    streams_.push_back(Stream{info, 0, 0, 0, {}});
    const auto id = static_cast<uint32_t>(streams_.size());
    append_stream_header(buffer_, id, xml);
    return id;
}

void Writer::note(Stream &s, std::span<const double> timestamps)
{
    if (timestamps.empty()) return;
    if (s.count == 0) s.first = timestamps.front();
    s.last = timestamps.back();
    s.count += timestamps.size();
}

void Writer::samples(uint32_t id, std::span<const double> timestamps, std::span<const double> values)
{
    Stream &s = stream(id);
    if (timestamps.empty()) return;
    append_samples(buffer_, id, s.info.format, s.info.channel_count, timestamps, values);
    note(s, timestamps);
}

void Writer::string_samples(uint32_t id, std::span<const double> timestamps, std::span<const std::string> strings)
{
    Stream &s = stream(id);
    if (timestamps.empty()) return;
    append_string_samples(buffer_, id, s.info.channel_count, timestamps, strings);
    note(s, timestamps);
}

void Writer::clock_offset(uint32_t id, double collection_time, double offset)
{
    stream(id).offsets.emplace_back(collection_time, offset);
    append_clock_offset(buffer_, id, collection_time, offset);
}

void Writer::boundary() { append_boundary(buffer_); }

void Writer::flush()
{
    if (fd_ < 0) throw Error(path_ + ": already closed");
    size_t done = 0;
    while (done < buffer_.size()) {
        const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            const int err = n < 0 ? errno : ENOSPC;
            // Cut a partial write back so the file ends on a whole chunk;
            // the buffer keeps every chunk for a later retry.
            if (done > 0 && ::ftruncate(fd_, static_cast<off_t>(on_file_)) == 0)
                ::lseek(fd_, static_cast<off_t>(on_file_), SEEK_SET);
            throw io_error(path_, "write failed", err);
        }
        done += static_cast<size_t>(n);
    }
    on_file_ += buffer_.size();
    buffer_.clear();
}

void Writer::sync()
{
    if (fd_ >= 0 && ::fdatasync(fd_) != 0) throw io_error(path_, "fdatasync failed", errno);
}

void Writer::close()
{
    if (fd_ < 0) return;
    for (uint32_t id = 1; id <= streams_.size(); ++id) {
        const Stream &s = streams_[id - 1];
        append_stream_footer(buffer_, id, footer_xml(s.first, s.last, s.count, s.offsets));
    }
    flush();
    sync();
    if (::close(fd_) != 0) {
        fd_ = -1;
        throw io_error(path_, "close failed", errno);
    }
    fd_ = -1;
}

} // namespace fovea::xdf

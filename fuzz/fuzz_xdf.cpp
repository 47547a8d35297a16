// XDF recordings (sessions/xdf: what `fovea replay` and `fovea plot` read;
// a file from anyone): any bytes are refused with an xdf::Error, or read as
// streams whose sizes agree with their headers. The reader never keeps more
// than the file holds, and a stream's labels are one per channel. The same
// bytes read as a file through a small window (the streaming path: every
// chunk and boundary search crosses window edges) give exactly what the
// whole-file parse gives; the outline counts what it holds; the replay codec
// plays every gaze and head sample once, in time order but for those it
// counts as late.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_check.h"
#include "sessions/xdf/chunk_reader.h"
#include "sessions/xdf/outline.h"
#include "xdf_replay/codec.h"

using namespace fovea;

namespace {

template <class T> bool same(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void check_streamed(const xdf::Recording* whole, const std::string& whole_error, int fd, size_t size) {
    std::string error;
    xdf::Recording r;
    try {
        xdf::Source src(dup(fd), "memfd", 16 + size % 48);
        xdf::ChunkReader reader(src);
        r = xdf::collect(reader);
    } catch (const xdf::Error& e) {
        error = e.what();
    }
    FUZZ_CHECK(error == whole_error);
    if (!whole) return;
    FUZZ_CHECK(r.problems == whole->problems && r.bytes_read == whole->bytes_read);
    FUZZ_CHECK(r.streams.size() == whole->streams.size());
    for (size_t i = 0; i < r.streams.size(); ++i) {
        const xdf::Stream &a = r.streams[i], &b = whole->streams[i];
        FUZZ_CHECK(a.name == b.name && same(a.timestamps, b.timestamps) && same(a.values, b.values) &&
                   same(a.raw, b.raw) && a.strings == b.strings && a.footer_xml == b.footer_xml);
    }
}

void check_outline(const xdf::Recording* whole, const std::string& path) {
    xdf::Outline o;
    try {
        o = xdf::read_outline(path);
    } catch (const xdf::Error& e) {
        FUZZ_CHECK(!whole && e.what()[0] != 0);
        return;
    }
    FUZZ_CHECK(whole && o.streams.size() == whole->streams.size() && o.problems == whole->problems);
    for (size_t i = 0; i < o.streams.size(); ++i)
        FUZZ_CHECK(o.streams[i].samples == whole->streams[i].sample_count() && o.streams[i].header.timestamps.empty());
}

void check_replay(const std::string& path) {
    try {
        replay::ReplayReader r(path);
        uint64_t played = 0, inversions = 0;
        int64_t newest = INT64_MIN;
        for (replay::ReplayRecord rec; r.next(rec); ++played) {
            inversions += rec.t_host_ns() < newest;
            newest = std::max(newest, rec.t_host_ns());
        }
        FUZZ_CHECK(played == r.gaze_count() + r.head_count());
        FUZZ_CHECK(inversions <= r.late());
    } catch (const std::runtime_error& e) {
        FUZZ_CHECK(e.what()[0] != 0);
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string whole_error;
    xdf::Recording r;
    try {
        r = xdf::parse({data, size});
        FUZZ_CHECK(r.bytes == size && r.bytes_read <= size);
        for (const xdf::Stream& s : r.streams) {
            FUZZ_CHECK(s.channel_count >= 1 && s.channel_count <= xdf::kMaxChannels);
            const size_t cells = s.sample_count() * s.channel_count;
            if (s.format == xdf::Format::string) FUZZ_CHECK(s.strings.size() == cells && s.values.empty());
            else FUZZ_CHECK(s.values.size() == cells && s.strings.empty());
            FUZZ_CHECK(cells <= size); // a cell takes at least a byte of the file
            FUZZ_CHECK(s.channel_labels().size() == s.channel_count);
        }
    } catch (const xdf::Error& e) {
        FUZZ_CHECK(e.what()[0] != 0);
        whole_error = e.what();
    }
    const int fd = memfd_create("xdf", MFD_CLOEXEC);
    FUZZ_CHECK(fd >= 0 && (size == 0 || write(fd, data, size) == ssize_t(size)));
    const xdf::Recording* whole = whole_error.empty() ? &r : nullptr;
    check_streamed(whole, whole_error, fd, size);
    const std::string path = "/proc/self/fd/" + std::to_string(fd);
    check_outline(whole, path);
    check_replay(path);
    close(fd);
    return 0;
}

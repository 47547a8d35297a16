#include "sessions/xdf/reader.h"

#include "sessions/xdf/chunk_reader.h"

#include <cerrno>
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

namespace fovea::xdf {

std::vector<std::string> Stream::channel_labels() const
{
    std::vector<std::string> labels(channel_count);
    if (const XmlNode *ch = info.find("desc/channels")) {
        size_t i = 0;
        for (const XmlNode &c : ch->children)
            if (c.name == "channel" && i < labels.size()) labels[i++] = c.text_at("label");
    }
    return labels;
}

const Stream *Recording::find(std::string_view name) const
{
    for (const Stream &s : streams)
        if (s.name == name) return &s;
    return nullptr;
}

Recording parse(std::span<const uint8_t> bytes)
{
    Source src(bytes);
    ChunkReader r(src);
    return collect(r);
}

Recording collect(ChunkReader &r)
{
    Recording rec;
    rec.bytes = r.bytes();
    Chunk c;
    while (r.next(c)) {
        switch (c.tag) {
        case Tag::file_header: rec.file_header_xml = std::string(c.xml); break;
        case Tag::stream_header: rec.streams.push_back(r.streams()[c.stream]); break;
        case Tag::samples: {
            Stream &s = rec.streams[c.stream];
            const SampleBatch &b = c.samples;
            s.timestamps.insert(s.timestamps.end(), b.timestamps.begin(), b.timestamps.end());
            s.values.insert(s.values.end(), b.values.begin(), b.values.end());
            s.raw.insert(s.raw.end(), b.raw.begin(), b.raw.end());
            s.strings.insert(s.strings.end(), b.strings.begin(), b.strings.end());
            break;
        }
        case Tag::clock_offset: rec.streams[c.stream].clock_offsets.emplace_back(c.collection_time, c.offset_value); break;
        case Tag::stream_footer: rec.streams[c.stream].footer_xml = std::string(c.xml); break;
        default: break;
        }
    }
    rec.problems = r.problems();
    rec.bytes_read = r.bytes_read();
    return rec;
}

Recording read_file(const std::string &path)
{
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    const auto size = static_cast<size_t>(opened_file_size(fd, path));
    if (size == 0) {
        ::close(fd);
        throw Error(path + ": not an XDF file: it is empty");
    }
    void *map = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
    const int err = errno;
    ::close(fd);
    if (map == MAP_FAILED) throw Error(path + ": cannot map: " + std::strerror(err));
    // Unmapped on every way out, std::bad_alloc from a big file's vectors too.
    struct Unmap {
        void *p;
        size_t n;
        ~Unmap() { ::munmap(p, n); }
    } unmap{map, size};
    try {
        return parse({static_cast<const uint8_t *>(map), size});
    } catch (const Error &e) {
        throw Error(path + ": " + e.what());
    }
}

} // namespace fovea::xdf

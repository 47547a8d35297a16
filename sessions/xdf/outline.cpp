#include "sessions/xdf/outline.h"

#include "sessions/xdf/chunk_reader.h"

#include <algorithm>

namespace fovea::xdf {

const StreamOutline *Outline::find(std::string_view name) const
{
    for (const StreamOutline &s : streams)
        if (s.header.name == name) return &s;
    return nullptr;
}

std::string Outline::stream_names() const
{
    std::string have;
    for (const StreamOutline &s : streams) have += (have.empty() ? "" : ", ") + s.header.name;
    return have.empty() ? "no streams" : have;
}

Outline read_outline(const std::string &path)
{
    try {
        Source src(path);
        ChunkReader r(src, false);
        Outline out;
        out.bytes = r.bytes();
        Chunk c;
        while (r.next(c)) {
            switch (c.tag) {
            case Tag::file_header: out.file_header_xml = std::string(c.xml); break;
            case Tag::stream_header: out.streams.push_back({r.streams()[c.stream]}); break;
            case Tag::samples: {
                StreamOutline &s = out.streams[c.stream];
                for (double t : c.samples.timestamps) {
                    s.t_min = s.samples ? std::min(s.t_min, t) : t;
                    s.t_max = s.samples ? std::max(s.t_max, t) : t;
                    ++s.samples;
                }
                break;
            }
            case Tag::stream_footer: out.streams[c.stream].header.footer_xml = std::string(c.xml); break;
            default: break;
            }
        }
        out.problems = r.problems();
        out.bytes_read = r.bytes_read();
        return out;
    } catch (const Error &e) {
        const std::string what = e.what();
        throw Error(what.rfind(path + ":", 0) == 0 ? what : path + ": " + what);
    }
}

} // namespace fovea::xdf

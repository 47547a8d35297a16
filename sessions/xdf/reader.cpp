#include "sessions/xdf/reader.h"

#include "sessions/xdf/chunk.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <fcntl.h>
#include <map>
#include <sys/mman.h>
#include <sys/stat.h>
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

namespace {

std::string at(uint64_t offset) { return "chunk at byte " + std::to_string(offset) + ": "; }

double to_double(const std::string &s, double fallback)
{
    double v = fallback;
    std::from_chars(s.data(), s.data() + s.size(), v);
    return v;
}

class Parser {
  public:
    explicit Parser(std::span<const uint8_t> b) : bytes_(b) {}
    Recording run();

  private:
    void chunk(Tag tag, Cursor c, uint64_t start);
    Stream &stream(uint32_t id, uint64_t start);
    void header(Cursor c, uint64_t start);
    void samples(Cursor c, uint64_t start);
    bool resync(uint64_t from);

    std::span<const uint8_t> bytes_;
    Recording rec_;
    std::map<uint32_t, size_t> index_; // stream id -> rec_.streams position
    uint64_t pos_ = 0;
};

Recording Parser::run()
{
    rec_.bytes = bytes_.size();
    if (bytes_.size() < kMagic.size() || std::memcmp(bytes_.data(), kMagic.data(), kMagic.size()) != 0)
        throw Error("not an XDF file: it does not begin with \"XDF:\"");
    pos_ = kMagic.size();
    bool first = true;
    while (pos_ < bytes_.size()) {
        const uint64_t start = pos_;
        try {
            const uint8_t nb = bytes_[pos_];
            if ((nb == 1 || nb == 4 || nb == 8) && pos_ + 1 + nb > bytes_.size()) {
                rec_.problems.push_back(at(start) + "length beyond end of file (its length field is cut): the file "
                                                    "is truncated");
                break;
            }
            Cursor head(bytes_.subspan(pos_), pos_);
            const uint64_t len = head.varlen("chunk length");
            if (len < 2) throw Error(at(start) + "length " + std::to_string(len) + " is shorter than its tag");
            if (len > head.left()) {
                rec_.problems.push_back(at(start) + "length " + std::to_string(len) + " beyond end of file (" +
                                        std::to_string(head.left()) + " bytes left): the file is truncated");
                break;
            }
            const uint64_t body = head.offset();
            Cursor c(bytes_.subspan(body, len), body);
            const auto tag = static_cast<Tag>(c.u16("tag"));
            if (first && tag != Tag::file_header)
                throw Error(at(start) + "the first chunk has tag " + std::to_string(static_cast<int>(tag)) +
                            ", not a FileHeader (1)");
            pos_ = body + len;
            chunk(tag, c, start);
            rec_.bytes_read = pos_;
        } catch (const Error &e) {
            if (first) throw Error(std::string("not a readable XDF file: ") + e.what());
            const std::string what = e.what();
            rec_.problems.push_back(what.rfind("chunk at", 0) == 0 ? what : at(start) + what);
            if (!resync(start + 1)) break;
        }
        first = false;
    }
    if (first)
        throw Error("not a readable XDF file: " +
                    (rec_.problems.empty() ? std::string("it ends after the magic, without a FileHeader chunk")
                                           : rec_.problems.back()));
    return std::move(rec_);
}

// Damage: continue after the next Boundary signature, as pyxdf does.
bool Parser::resync(uint64_t from)
{
    auto it = std::search(bytes_.begin() + static_cast<ptrdiff_t>(from), bytes_.end(), kBoundaryUuid.begin(),
                          kBoundaryUuid.end());
    if (it == bytes_.end()) return false;
    pos_ = static_cast<uint64_t>(it - bytes_.begin()) + kBoundaryUuid.size();
    rec_.problems.push_back("skipped to the boundary chunk ending at byte " + std::to_string(pos_));
    return true;
}

Stream &Parser::stream(uint32_t id, uint64_t start)
{
    auto it = index_.find(id);
    if (it == index_.end())
        throw Error(at(start) + "stream " + std::to_string(id) + " has no stream header before it");
    return rec_.streams[it->second];
}

void Parser::chunk(Tag tag, Cursor c, uint64_t start)
{
    auto text = [&c] {
        auto s = c.take(c.left(), "xml");
        return std::string(reinterpret_cast<const char *>(s.data()), s.size());
    };
    switch (tag) {
    case Tag::file_header:
        rec_.file_header_xml = text();
        parse_xml(rec_.file_header_xml);
        break;
    case Tag::stream_header: header(c, start); break;
    case Tag::samples: samples(c, start); break;
    case Tag::clock_offset: {
        Stream &s = stream(c.u32("stream id"), start);
        const double t = c.f64("collection time");
        s.clock_offsets.emplace_back(t, c.f64("offset value"));
        break;
    }
    case Tag::boundary: break;
    case Tag::stream_footer: {
        Stream &s = stream(c.u32("stream id"), start);
        s.footer_xml = text();
        break;
    }
    default: break; // unknown tags are skipped, as the spec asks
    }
}

void Parser::header(Cursor c, uint64_t start)
{
    const uint32_t id = c.u32("stream id");
    if (index_.count(id)) throw Error(at(start) + "a second stream header for stream " + std::to_string(id));
    Stream s;
    s.id = id;
    auto x = c.take(c.left(), "stream header xml");
    s.header_xml.assign(reinterpret_cast<const char *>(x.data()), x.size());
    try {
        s.info = parse_xml(s.header_xml);
    } catch (const Error &e) {
        throw Error(at(start) + "stream " + std::to_string(id) + " header: " + e.what());
    }
    s.name = s.info.text_at("name");
    s.type = s.info.text_at("type");
    s.source_id = s.info.text_at("source_id");
    const std::string count = s.info.text_at("channel_count");
    const auto [p, ec] = std::from_chars(count.data(), count.data() + count.size(), s.channel_count);
    if (ec != std::errc() || s.channel_count == 0)
        throw Error(at(start) + "stream " + std::to_string(id) + " header: channel_count '" + count + "' is not valid");
    if (s.channel_count > kMaxChannels)
        throw Error(at(start) + "stream " + std::to_string(id) + " header: channel_count " + count +
                    " is more than " + std::to_string(kMaxChannels) + ", the most this reader takes");
    const std::string fmt = s.info.text_at("channel_format");
    const auto f = parse_format(fmt);
    if (!f) throw Error(at(start) + "stream " + std::to_string(id) + " header: unknown channel_format '" + fmt + "'");
    s.format = *f;
    s.nominal_srate = to_double(s.info.text_at("nominal_srate"), 0);
    index_[id] = rec_.streams.size();
    rec_.streams.push_back(std::move(s));
}

void Parser::samples(Cursor c, uint64_t start)
{
    Stream &s = stream(c.u32("stream id"), start);
    const uint64_t n = c.varlen("sample count");
    const size_t vsize = format_size(s.format);
    // Decode into scratch first, so a bad chunk adds nothing half-done.
    std::vector<double> ts, vals;
    std::vector<uint8_t> raw;
    std::vector<std::string> strs;
    double last = s.timestamps.empty() ? 0 : s.timestamps.back();
    const double step = s.nominal_srate > 0 ? 1.0 / s.nominal_srate : 0;
    for (uint64_t i = 0; i < n; ++i) {
        const uint8_t tsb = c.u8("time stamp size");
        if (tsb == 8)
            last = c.f64("time stamp");
        else if (tsb == 0)
            last += step;
        else
            throw Error(at(start) + "time stamp size " + std::to_string(tsb) + " (XDF allows 0 or 8)");
        ts.push_back(last);
        if (s.format == Format::string) {
            for (uint32_t ch = 0; ch < s.channel_count; ++ch) {
                const uint64_t len = c.varlen("string length");
                auto b = c.take(len, "string value");
                strs.emplace_back(reinterpret_cast<const char *>(b.data()), b.size());
            }
            continue;
        }
        auto b = c.take(vsize * s.channel_count, "sample values");
        if (s.format == Format::int64) raw.insert(raw.end(), b.begin(), b.end());
        for (uint32_t ch = 0; ch < s.channel_count; ++ch) {
            const uint8_t *v = b.data() + ch * vsize;
            double d = 0;
            switch (s.format) {
            case Format::float32: { float f; std::memcpy(&f, v, 4); d = f; break; }
            case Format::double64: std::memcpy(&d, v, 8); break;
            case Format::int8: d = static_cast<int8_t>(*v); break;
            case Format::int16: { int16_t x; std::memcpy(&x, v, 2); d = x; break; }
            case Format::int32: { int32_t x; std::memcpy(&x, v, 4); d = x; break; }
            case Format::int64: { int64_t x; std::memcpy(&x, v, 8); d = static_cast<double>(x); break; }
            case Format::string: break;
            }
            vals.push_back(d);
        }
    }
    s.timestamps.insert(s.timestamps.end(), ts.begin(), ts.end());
    s.values.insert(s.values.end(), vals.begin(), vals.end());
    s.raw.insert(s.raw.end(), raw.begin(), raw.end());
    s.strings.insert(s.strings.end(), std::make_move_iterator(strs.begin()), std::make_move_iterator(strs.end()));
}

} // namespace

Recording parse(std::span<const uint8_t> bytes) { return Parser(bytes).run(); }

Recording read_file(const std::string &path)
{
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw Error(path + ": cannot open: " + std::strerror(errno));
    struct stat st{};
    if (::fstat(fd, &st) != 0) {
        const int err = errno;
        ::close(fd);
        throw Error(path + ": cannot stat: " + std::strerror(err));
    }
    const auto size = static_cast<size_t>(st.st_size);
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

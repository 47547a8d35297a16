#include "sessions/xdf/chunk_reader.h"



#include <algorithm>
#include <charconv>

namespace fovea::xdf {

namespace {

std::string at(uint64_t offset) { return "chunk at byte " + std::to_string(offset) + ": "; }

double to_double(const std::string &s, double fallback)
{
    double v = fallback;
    std::from_chars(s.data(), s.data() + s.size(), v);
    return v;
}

std::string_view text(Cursor &c)
{
    auto s = c.take(c.left(), "xml");
    return {reinterpret_cast<const char *>(s.data()), s.size()};
}

} // namespace

void SampleBatch::clear()
{
    timestamps.clear();
    values.clear();
    raw.clear();
    strings.clear();
}

ChunkReader::ChunkReader(Source &src, bool values) : src_(src), values_(values)
{
    const uint64_t n = std::min<uint64_t>(src_.size(), kMagic.size());
    const auto head = src_.view(0, static_cast<size_t>(n));
    if (n < kMagic.size() || std::memcmp(head.data(), kMagic.data(), kMagic.size()) != 0)
        throw Error("not an XDF file: it does not begin with \"XDF:\"");
    pos_ = kMagic.size();
}

bool ChunkReader::next(Chunk &c)
{
    while (!done_ && pos_ < src_.size()) {
        const uint64_t start = pos_;
        try {
            if (!read_one(c, start)) break;
            bytes_read_ = pos_;
            high_ = std::max(high_, pos_);
            first_ = false;
            return true;
        } catch (const IoError &) {
            throw;
        } catch (const Error &e) {
            if (first_) throw Error(std::string("not a readable XDF file: ") + e.what());
            const std::string what = e.what();
            if (start >= high_) problems_.push_back(what.rfind("chunk at", 0) == 0 ? what : at(start) + what);
            if (!resync(start + 1)) break;
        }
    }
    done_ = true;
    if (first_)
        throw Error("not a readable XDF file: " +
                    (problems_.empty() ? std::string("it ends after the magic, without a FileHeader chunk")
                                       : problems_.back()));
    return false;
}

bool ChunkReader::rewind_to_first_samples()
{
    if (samples_at_ == 0) return false;
    pos_ = samples_at_;
    std::copy(samples_time_.begin(), samples_time_.end(), last_time_.begin());
    std::fill(last_time_.begin() + static_cast<ptrdiff_t>(samples_time_.size()), last_time_.end(), 0.0);
    done_ = false;
    return true;
}

// false: the file ends inside this chunk (listed in problems_).
bool ChunkReader::read_one(Chunk &c, uint64_t start)
{
    const uint64_t size = src_.size();
    const uint8_t nb = src_.view(start, 1)[0];
    if ((nb == 1 || nb == 4 || nb == 8) && start + 1 + nb > size) {
        if (start < high_) return false; // listed on an earlier pass
        problems_.push_back(at(start) + "length beyond end of file (its length field is cut): the file is truncated");
        return false;
    }
    Cursor head(src_.view(start, static_cast<size_t>(std::min<uint64_t>(9, size - start))), start);
    const uint64_t len = head.varlen("chunk length");
    if (len < 2) throw Error(at(start) + "length " + std::to_string(len) + " is shorter than its tag");
    const uint64_t body = head.offset(), left = size - body;
    if (len > left) {
        if (start < high_) return false; // listed on an earlier pass
        problems_.push_back(at(start) + "length " + std::to_string(len) + " beyond end of file (" +
                            std::to_string(left) + " bytes left): the file is truncated");
        return false;
    }
    decode(c, start, src_.view(body, static_cast<size_t>(len)), body);
    pos_ = body + len;
    return true;
}

void ChunkReader::decode(Chunk &out, uint64_t start, std::span<const uint8_t> body, uint64_t body_at)
{
    Cursor c(body, body_at);
    const auto tag = static_cast<Tag>(c.u16("tag"));
    if (first_ && tag != Tag::file_header)
        throw Error(at(start) + "the first chunk has tag " + std::to_string(static_cast<int>(tag)) +
                    ", not a FileHeader (1)");
    out.tag = tag;
    out.offset = start;
    out.xml = {};
    switch (tag) {
    case Tag::file_header:
        out.xml = text(c);
        parse_xml(out.xml);
        break;
    case Tag::stream_header:
        if (start < high_) { // parsed on an earlier pass, before a rewind
            out.stream = stream(c.u32("stream id"), start);
            break;
        }
        header(c, start);
        out.stream = streams_.size() - 1;
        break;
    case Tag::samples:
        if (samples_at_ == 0) samples_at_ = start, samples_time_ = last_time_;
        samples(out, c, start);
        break;
    case Tag::clock_offset:
        out.stream = stream(c.u32("stream id"), start);
        out.collection_time = c.f64("collection time");
        out.offset_value = c.f64("offset value");
        break;
    case Tag::boundary: break;
    case Tag::stream_footer:
        out.stream = stream(c.u32("stream id"), start);
        out.xml = text(c);
        break;
    default: out.tag = Tag::boundary; break; // unknown tags are skipped, as the spec asks
    }
}

// Damage: continue after the next Boundary signature, as pyxdf does.
bool ChunkReader::resync(uint64_t from)
{
    const uint64_t found = src_.find(from, kBoundaryUuid);
    if (found >= src_.size()) return false;
    pos_ = found + kBoundaryUuid.size();
    if (pos_ <= high_) return true; // listed on an earlier pass
    problems_.push_back("skipped to the boundary chunk ending at byte " + std::to_string(pos_));
    return true;
}

size_t ChunkReader::stream(uint32_t id, uint64_t start) const
{
    auto it = index_.find(id);
    if (it == index_.end())
        throw Error(at(start) + "stream " + std::to_string(id) + " has no stream header before it");
    return it->second;
}

void ChunkReader::header(Cursor c, uint64_t start)
{
    const uint32_t id = c.u32("stream id");
    if (index_.count(id)) throw Error(at(start) + "a second stream header for stream " + std::to_string(id));
    Stream s;
    s.id = id;
    s.header_xml = std::string(text(c));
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
    index_[id] = streams_.size();
    streams_.push_back(std::move(s));
    last_time_.push_back(0);
}

// Decodes into out.samples; the consumer sees it only when the whole chunk
// decoded, so a bad chunk adds nothing half-done.
void ChunkReader::samples(Chunk &out, Cursor c, uint64_t start)
{
    out.stream = stream(c.u32("stream id"), start);
    const Stream &s = streams_[out.stream];
    const uint64_t n = c.varlen("sample count");
    const size_t vsize = format_size(s.format);
    SampleBatch &b = out.samples;
    b.clear();
    double last = last_time_[out.stream];
    const double step = s.nominal_srate > 0 ? 1.0 / s.nominal_srate : 0;
    for (uint64_t i = 0; i < n; ++i) {
        const uint8_t tsb = c.u8("time stamp size");
        if (tsb == 8)
            last = c.f64("time stamp");
        else if (tsb == 0)
            last += step;
        else
            throw Error(at(start) + "time stamp size " + std::to_string(tsb) + " (XDF allows 0 or 8)");
        b.timestamps.push_back(last);
        if (s.format == Format::string) {
            for (uint32_t ch = 0; ch < s.channel_count; ++ch) {
                const uint64_t len = c.varlen("string length");
                auto v = c.take(len, "string value");
                if (values_) b.strings.emplace_back(reinterpret_cast<const char *>(v.data()), v.size());
            }
            continue;
        }
        auto v = c.take(vsize * s.channel_count, "sample values");
        if (!values_) continue;
        if (s.format == Format::int64) b.raw.insert(b.raw.end(), v.begin(), v.end());
        for (uint32_t ch = 0; ch < s.channel_count; ++ch) {
            const uint8_t *p = v.data() + ch * vsize;
            double d = 0;
            switch (s.format) {
            case Format::float32: { float f; std::memcpy(&f, p, 4); d = f; break; }
            case Format::double64: std::memcpy(&d, p, 8); break;
            case Format::int8: d = static_cast<int8_t>(*p); break;
            case Format::int16: { int16_t x; std::memcpy(&x, p, 2); d = x; break; }
            case Format::int32: { int32_t x; std::memcpy(&x, p, 4); d = x; break; }
            case Format::int64: { int64_t x; std::memcpy(&x, p, 8); d = static_cast<double>(x); break; }
            case Format::string: break;
            }
            b.values.push_back(d);
        }
    }
    last_time_[out.stream] = last;
}

} // namespace fovea::xdf

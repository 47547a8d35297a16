#include "sessions/xdf/chunk.h"

#include <bit>
#include <cstring>

static_assert(std::endian::native == std::endian::little, "the XDF codec assumes a little-endian host");

namespace fovea::xdf {

namespace {
template <class T> void put_raw(std::string &out, T v)
{
    char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    out.append(b, sizeof v);
}
} // namespace

void put_u8(std::string &out, uint8_t v) { out.push_back(static_cast<char>(v)); }
void put_u16(std::string &out, uint16_t v) { put_raw(out, v); }
void put_u32(std::string &out, uint32_t v) { put_raw(out, v); }
void put_u64(std::string &out, uint64_t v) { put_raw(out, v); }
void put_f64(std::string &out, double v) { put_raw(out, v); }

void put_varlen(std::string &out, uint64_t v)
{
    if (v < 256) {
        put_u8(out, 1);
        put_u8(out, static_cast<uint8_t>(v));
    } else if (v <= 0xFFFFFFFFull) {
        put_u8(out, 4);
        put_u32(out, static_cast<uint32_t>(v));
    } else {
        put_u8(out, 8);
        put_u64(out, v);
    }
}

void put_fixlen32(std::string &out, uint32_t v)
{
    put_u8(out, 4);
    put_u32(out, v);
}

void put_chunk_header(std::string &out, Tag tag, size_t content_len, const uint32_t *stream_id)
{
    put_varlen(out, content_len + sizeof(uint16_t) + (stream_id ? sizeof(uint32_t) : 0));
    put_u16(out, static_cast<uint16_t>(tag));
    if (stream_id) put_u32(out, *stream_id);
}

std::string_view format_name(Format f)
{
    switch (f) {
    case Format::float32: return "float32";
    case Format::double64: return "double64";
    case Format::string: return "string";
    case Format::int8: return "int8";
    case Format::int16: return "int16";
    case Format::int32: return "int32";
    case Format::int64: return "int64";
    }
    return "?";
}

std::optional<Format> parse_format(std::string_view name)
{
    for (Format f : {Format::float32, Format::double64, Format::string, Format::int8, Format::int16, Format::int32,
                     Format::int64})
        if (format_name(f) == name) return f;
    return std::nullopt;
}

size_t format_size(Format f)
{
    switch (f) {
    case Format::float32: return 4;
    case Format::double64: return 8;
    case Format::string: return 0;
    case Format::int8: return 1;
    case Format::int16: return 2;
    case Format::int32: return 4;
    case Format::int64: return 8;
    }
    return 0;
}

void Cursor::need(size_t n, const char *what) const
{
    if (n > left())
        throw Error("byte " + std::to_string(offset()) + ": " + what + " needs " + std::to_string(n) +
                    " bytes, the chunk has " + std::to_string(left()) + " left");
}

std::span<const uint8_t> Cursor::take(size_t n, const char *what)
{
    need(n, what);
    auto s = bytes_.subspan(pos_, n);
    pos_ += n;
    return s;
}

namespace {
template <class T> T get_raw(Cursor &c, const char *what)
{
    T v;
    std::memcpy(&v, c.take(sizeof v, what).data(), sizeof v);
    return v;
}
} // namespace

uint8_t Cursor::u8(const char *what) { return get_raw<uint8_t>(*this, what); }
uint16_t Cursor::u16(const char *what) { return get_raw<uint16_t>(*this, what); }
uint32_t Cursor::u32(const char *what) { return get_raw<uint32_t>(*this, what); }
uint64_t Cursor::u64(const char *what) { return get_raw<uint64_t>(*this, what); }
double Cursor::f64(const char *what) { return get_raw<double>(*this, what); }

uint64_t Cursor::varlen(const char *what)
{
    const uint64_t at = offset();
    switch (u8(what)) {
    case 1: return u8(what);
    case 4: return u32(what);
    case 8: return u64(what);
    default:
        throw Error("byte " + std::to_string(at) + ": " + what + " has an invalid length-field size " +
                    std::to_string(bytes_[at - base_]) + " (XDF allows 1, 4 or 8)");
    }
}

} // namespace fovea::xdf

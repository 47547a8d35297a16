// The streaming side of the XDF codec: a file read through a window of a few
// bytes (every chunk and every boundary search crosses window edges) must
// give what the whole-file parse of the same bytes gives, for every
// truncation of a file with damage in it; read_outline() counts what
// read_file() holds.
#include "sessions/xdf/chunk_reader.h"
#include "sessions/xdf/encode.h"
#include "sessions/xdf/outline.h"
#include "sessions/xdf/stream_info.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sys/mman.h>
#include <unistd.h>

namespace xdf = fovea::xdf;

namespace {

xdf::StreamInfo info(std::string name, xdf::Format f, uint32_t channels)
{
    xdf::StreamInfo i;
    i.name = std::move(name);
    i.type = "Test";
    i.channel_count = channels;
    i.format = f;
    i.nominal_srate = 100;
    for (uint32_t c = 0; c < channels; ++c) i.channels.push_back({"c" + std::to_string(c), "u", "T"});
    return i;
}

// Two numeric streams and a string stream, interleaved; a damaged chunk in
// the middle that only a boundary after it recovers from; footers.
std::string damaged_file(size_t *damaged_at)
{
    std::string f;
    xdf::append_file_start(f);
    xdf::append_stream_header(f, 1, xdf::stream_header_xml(info("a", xdf::Format::double64, 2)));
    xdf::append_stream_header(f, 2, xdf::stream_header_xml(info("b", xdf::Format::int16, 1)));
    xdf::append_stream_header(f, 3, xdf::stream_header_xml(info("m", xdf::Format::string, 1)));
    for (int c = 0; c < 6; ++c) {
        const double ts[] = {1.0 + c, 1.5 + c}, v[] = {double(c), 2, 3, -double(c)}, w[] = {double(7 * c), 9};
        if (c == 3) *damaged_at = f.size();
        xdf::append_samples(f, 1, xdf::Format::double64, 2, ts, v);
        xdf::append_samples(f, 2, xdf::Format::int16, 1, ts, w);
        const std::string s[] = {"m" + std::to_string(c)};
        xdf::append_string_samples(f, 3, 1, std::span<const double>(ts, 1), s);
        xdf::append_clock_offset(f, 1, 1.0 + c, 0.25);
        if (c == 4) xdf::append_boundary(f);
    }
    f[*damaged_at] = 0x05; // an invalid NumLengthBytes
    for (uint32_t id : {1u, 2u, 3u}) xdf::append_stream_footer(f, id, "<?xml version=\"1.0\"?><info></info>");
    return f;
}

// The bytes as a file (memfd: no disk), read through a 7-byte window.
xdf::Recording stream_read(std::span<const uint8_t> b)
{
    const int fd = memfd_create("xdf", MFD_CLOEXEC);
    if (fd < 0 || write(fd, b.data(), b.size()) != ssize_t(b.size())) throw std::runtime_error("memfd");
    xdf::Source src(fd, "memfd", 7);
    xdf::ChunkReader r(src);
    return xdf::collect(r);
}

void expect_same(const xdf::Recording &a, const xdf::Recording &b, size_t len)
{
    EXPECT_EQ(a.problems, b.problems) << len;
    EXPECT_EQ(a.bytes_read, b.bytes_read) << len;
    EXPECT_EQ(a.file_header_xml, b.file_header_xml) << len;
    ASSERT_EQ(a.streams.size(), b.streams.size()) << len;
    for (size_t i = 0; i < a.streams.size(); ++i) {
        EXPECT_EQ(a.streams[i].name, b.streams[i].name) << len;
        EXPECT_EQ(a.streams[i].timestamps, b.streams[i].timestamps) << len;
        EXPECT_EQ(a.streams[i].values, b.streams[i].values) << len;
        EXPECT_EQ(a.streams[i].strings, b.streams[i].strings) << len;
        EXPECT_EQ(a.streams[i].clock_offsets, b.streams[i].clock_offsets) << len;
        EXPECT_EQ(a.streams[i].footer_xml, b.streams[i].footer_xml) << len;
    }
}

TEST(XdfStreaming, EveryTruncationOfADamagedFileReadsAsTheWholeFileParse)
{
    size_t damaged = 0;
    const std::string f = damaged_file(&damaged);
    const std::span<const uint8_t> all(reinterpret_cast<const uint8_t *>(f.data()), f.size());
    {
        const xdf::Recording r = xdf::parse(all); // the file is what this test thinks it is
        ASSERT_EQ(r.streams.size(), 3u);
        EXPECT_EQ(r.streams[0].sample_count(), 8u); // 6 chunks of 2; the damaged one and the one before the boundary lost
        ASSERT_EQ(r.problems.size(), 2u);
        EXPECT_NE(r.problems[0].find("chunk at byte " + std::to_string(damaged)), std::string::npos) << r.problems[0];
    }
    size_t compared = 0;
    for (size_t len = 0; len <= f.size(); ++len) {
        const auto b = all.first(len);
        std::string whole_error, stream_error;
        xdf::Recording whole, streamed;
        try {
            whole = xdf::parse(b);
        } catch (const xdf::Error &e) {
            whole_error = e.what();
        }
        try {
            streamed = stream_read(b);
        } catch (const xdf::Error &e) {
            stream_error = e.what();
        }
        EXPECT_EQ(whole_error, stream_error) << len;
        if (whole_error.empty()) expect_same(whole, streamed, len), ++compared;
    }
    EXPECT_GT(compared, f.size() / 2);
}

TEST(XdfStreaming, AnOversizedChunkLengthIsDamageNotAnAllocation)
{
    size_t damaged = 0;
    std::string f = damaged_file(&damaged);
    // A length field of 8 bytes claiming 128 MiB, in a file of a few KiB padded to hold it "in bounds".
    std::string big;
    xdf::put_u8(big, 8);
    xdf::put_u64(big, uint64_t(1) << 27);
    f.insert(damaged, big);
    const std::string path = (std::filesystem::temp_directory_path() / ("xdf-big-" + std::to_string(getpid()))).string();
    {
        std::ofstream(path, std::ios::binary) << f;
        std::filesystem::resize_file(path, (uint64_t(1) << 27) + f.size()); // sparse: no disk used
    }
    xdf::Source src(path);
    xdf::ChunkReader r(src);
    const xdf::Recording rec = xdf::collect(r);
    std::filesystem::remove(path);
    ASSERT_FALSE(rec.problems.empty());
    EXPECT_NE(rec.problems[0].find("more than the 64 MiB a streaming reader takes"), std::string::npos)
        << rec.problems[0];
    EXPECT_EQ(rec.streams.size(), 3u);
}

TEST(XdfStreaming, TheOutlineCountsWhatTheWholeFileHolds)
{
    size_t damaged = 0;
    const std::string f = damaged_file(&damaged);
    const std::string path = (std::filesystem::temp_directory_path() / ("xdf-outline-" + std::to_string(getpid()))).string();
    std::ofstream(path, std::ios::binary) << f;
    const xdf::Recording whole = xdf::read_file(path);
    const xdf::Outline o = xdf::read_outline(path);
    std::filesystem::remove(path);
    EXPECT_EQ(o.problems, whole.problems);
    EXPECT_EQ(o.bytes_read, whole.bytes_read);
    ASSERT_EQ(o.streams.size(), whole.streams.size());
    for (size_t i = 0; i < o.streams.size(); ++i) {
        const xdf::Stream &s = whole.streams[i];
        EXPECT_EQ(o.streams[i].header.name, s.name);
        EXPECT_EQ(o.streams[i].samples, s.sample_count());
        EXPECT_EQ(o.streams[i].t_min, *std::min_element(s.timestamps.begin(), s.timestamps.end()));
        EXPECT_EQ(o.streams[i].t_max, *std::max_element(s.timestamps.begin(), s.timestamps.end()));
        EXPECT_TRUE(o.streams[i].header.timestamps.empty()); // no samples kept
        EXPECT_EQ(o.streams[i].header.footer_xml, s.footer_xml);
    }
    try {
        xdf::read_outline("/nonexistent/x.xdf");
        FAIL();
    } catch (const xdf::Error &e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/x.xdf: cannot open"), std::string::npos) << e.what();
    }
}

} // namespace

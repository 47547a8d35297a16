// The XDF codec against the specification's byte layout
// (https://github.com/sccn/xdf/wiki/Specifications, and LabRecorder's
// xdfwriter for the choices the spec leaves open: 4-byte sample counts,
// 8-byte time stamps), then round trips, truncation at every byte and garbage.
#include "sessions/xdf/chunk.h"
#include "sessions/xdf/encode.h"
#include "sessions/xdf/reader.h"
#include "sessions/xdf/stream_info.h"
#include "sessions/xdf/writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace xdf = fovea::xdf;
using Bytes = std::vector<uint8_t>;

namespace {

Bytes bytes_of(const std::string &s) { return Bytes(s.begin(), s.end()); }
Bytes cat(std::initializer_list<Bytes> parts)
{
    Bytes out;
    for (const Bytes &p : parts) out.insert(out.end(), p.begin(), p.end());
    return out;
}
const Bytes k5_1 = {0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x14, 0x40}; // 5.1, IEEE 754 little-endian
const Bytes k5_2 = {0xcd, 0xcc, 0xcc, 0xcc, 0xcc, 0xcc, 0x14, 0x40}; // 5.2

std::string file_header_xml() { return "<?xml version=\"1.0\"?><info><version>1.0</version></info>"; }

TEST(XdfBytes, FileStartIsMagicThenFileHeaderChunk)
{
    std::string out;
    xdf::append_file_start(out);
    const std::string xml = file_header_xml();
    ASSERT_EQ(xml.size(), 56u);
    // "XDF:" [NumLengthBytes=1][Length=56+2][Tag=1 LE][XML]
    EXPECT_EQ(bytes_of(out), cat({{'X', 'D', 'F', ':'}, {0x01, 58, 0x01, 0x00}, bytes_of(xml)}));
}

TEST(XdfBytes, Int16SamplesChunk)
{
    std::string out;
    const double ts[] = {5.1, 5.2}, v[] = {12, 22, 13, 23};
    xdf::append_samples(out, 7, xdf::Format::int16, 2, ts, v);
    // Length = tag 2 + stream id 4 + count 5 + 2 × (ts size 1 + ts 8 + 2 × 2) = 37
    const Bytes want = cat({{0x01, 37, 0x03, 0x00},
                            {0x07, 0x00, 0x00, 0x00},
                            {0x04, 0x02, 0x00, 0x00, 0x00},
                            {0x08}, k5_1, {0x0c, 0x00, 0x16, 0x00},
                            {0x08}, k5_2, {0x0d, 0x00, 0x17, 0x00}});
    EXPECT_EQ(bytes_of(out), want);
}

TEST(XdfBytes, StringSamplesChunk)
{
    std::string out;
    const double ts[] = {5.1};
    const std::string s[] = {"Hello"};
    xdf::append_string_samples(out, 2, 1, ts, s);
    // Length = 2 + 4 + 5 + (1 + 8 + [1][5] + 5) = 27
    EXPECT_EQ(bytes_of(out), cat({{0x01, 27, 0x03, 0x00, 0x02, 0, 0, 0, 0x04, 0x01, 0, 0, 0, 0x08},
                                  k5_1,
                                  {0x01, 0x05, 'H', 'e', 'l', 'l', 'o'}}));
}

TEST(XdfBytes, ClockOffsetBoundaryAndFooter)
{
    std::string out;
    xdf::append_clock_offset(out, 7, 5.1, 5.2);
    xdf::append_boundary(out);
    xdf::append_stream_footer(out, 7, "<info/>");
    EXPECT_EQ(bytes_of(out),
              cat({{0x01, 22, 0x04, 0x00, 0x07, 0, 0, 0}, k5_1, k5_2,
                   {0x01, 18, 0x05, 0x00, 0x43, 0xA5, 0x46, 0xDC, 0xCB, 0xF5, 0x41, 0x0F, 0xB3, 0x0E, 0xD5, 0x46, 0x73,
                    0x83, 0xCB, 0xE4},
                   {0x01, 13, 0x06, 0x00, 0x07, 0, 0, 0, '<', 'i', 'n', 'f', 'o', '/', '>'}}));
}

TEST(XdfBytes, LengthsOf256AndMoreTakeFourBytes)
{
    std::string out;
    xdf::append_stream_header(out, 1, std::string(250, 'a')); // 250 + 2 + 4 = 256
    EXPECT_EQ(bytes_of(out.substr(0, 7)), (Bytes{0x04, 0x00, 0x01, 0x00, 0x00, 0x02, 0x00}));
    std::string small;
    xdf::append_stream_header(small, 1, std::string(249, 'a')); // 255
    EXPECT_EQ(bytes_of(small.substr(0, 3)), (Bytes{0x01, 0xff, 0x02}));
}

// The spec's own example file (xdf-modules/example-files minimal.xdf, as its
// minimal.md describes it), assembled here by hand from the layout above, with
// one deduced time stamp ([TimeStampBytes]=0) as older LabRecorders wrote.
TEST(XdfReader, ReadsAHandAssembledFileWithDeducedTimestamps)
{
    const std::string header = "<?xml version=\"1.0\"?><info><name>SendDataC</name><type>EEG</type>"
                               "<channel_count>3</channel_count><nominal_srate>10</nominal_srate>"
                               "<channel_format>int16</channel_format><desc/></info>";
    std::string f = "XDF:";
    xdf::put_chunk_header(f, xdf::Tag::file_header, file_header_xml().size());
    f += file_header_xml();
    const uint32_t id = 0;
    xdf::put_chunk_header(f, xdf::Tag::stream_header, header.size(), &id);
    f += header;
    // two samples: [192 255 238] at 5.1, [12 22 32] deduced (5.2); 1-byte sample count
    std::string body;
    body += std::string{0x01, 0x02, 0x08};
    body.append(reinterpret_cast<const char *>(k5_1.data()), 8);
    body += std::string{char(192), 0, char(255), 0, char(238), 0, 0x00, 12, 0, 22, 0, 32, 0};
    xdf::put_chunk_header(f, xdf::Tag::samples, body.size(), &id);
    f += body;
    const xdf::Recording r = xdf::parse({reinterpret_cast<const uint8_t *>(f.data()), f.size()});
    ASSERT_TRUE(r.complete()) << r.problems.front();
    ASSERT_EQ(r.streams.size(), 1u);
    const xdf::Stream &s = r.streams[0];
    EXPECT_EQ(s.name, "SendDataC");
    EXPECT_EQ(s.format, xdf::Format::int16);
    ASSERT_EQ(s.sample_count(), 2u);
    EXPECT_DOUBLE_EQ(s.timestamps[0], 5.1);
    EXPECT_DOUBLE_EQ(s.timestamps[1], 5.1 + 0.1);
    EXPECT_EQ(s.value(0, 0), 192);
    EXPECT_EQ(s.value(1, 2), 32);
}

std::string temp_path(const char *name)
{
    return (std::filesystem::temp_directory_path() / (std::string(name) + "-" + std::to_string(getpid()) + ".xdf"))
        .string();
}

xdf::StreamInfo gaze_info()
{
    xdf::StreamInfo i;
    i.name = "gaze";
    i.type = "Gaze";
    i.channel_count = 2;
    i.nominal_srate = 1000;
    i.source_id = "fovea:test:gaze";
    i.channels = {{"x", "normalized", "ScreenX"}, {"y", "normalized", "ScreenY"}};
    i.desc_xml = "\t\t<fovea><config>" + xdf::xml_escape("a = \"<b>\"") + "</config></fovea>\n";
    return i;
}

TEST(XdfWriter, RoundTripsStreamsOffsetsAndFooters)
{
    const std::string path = temp_path("xdf-roundtrip");
    {
        xdf::Writer w(path);
        const uint32_t g = w.add_stream(gaze_info());
        for (int c = 0; c < 3; ++c) {
            std::vector<double> ts, v;
            for (int k = 0; k < 4; ++k) {
                ts.push_back(10 + (c * 4 + k) * 0.001);
                v.insert(v.end(), {double(c), double(k)});
            }
            w.samples(g, ts, v);
        }
        w.clock_offset(g, 11.0, -0.5);
        w.close();
    }
    const xdf::Recording r = xdf::read_file(path);
    std::filesystem::remove(path);
    ASSERT_TRUE(r.complete());
    const xdf::Stream *s = r.find("gaze");
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->sample_count(), 12u);
    EXPECT_EQ(s->value(5, 0), 1);
    EXPECT_EQ(s->value(5, 1), 1);
    EXPECT_DOUBLE_EQ(s->timestamps[11], 10 + 11 * 0.001);
    EXPECT_EQ(s->channel_labels(), (std::vector<std::string>{"x", "y"}));
    EXPECT_EQ(s->info.text_at("desc/fovea/config"), "a = \"<b>\"");
    EXPECT_EQ(s->info.text_at("desc/channels/channel/unit"), "normalized");
    ASSERT_EQ(s->clock_offsets.size(), 1u);
    EXPECT_EQ(s->clock_offsets[0], (std::pair<double, double>{11.0, -0.5}));
    const xdf::XmlNode footer = xdf::parse_xml(s->footer_xml);
    EXPECT_EQ(footer.text_at("sample_count"), "12");
    EXPECT_EQ(footer.text_at("first_timestamp"), "10");
    EXPECT_EQ(footer.text_at("clock_offsets/offset/value"), "-0.5");
}

// Every prefix of a file is readable up to its last complete chunk, and says
// exactly what was cut.
TEST(XdfReader, EveryTruncationKeepsTheCompleteChunks)
{
    std::string f;
    xdf::append_file_start(f);
    const size_t after_header = f.size();
    xdf::append_stream_header(f, 1, xdf::stream_header_xml(gaze_info()));
    const size_t header_end = f.size();
    std::vector<size_t> chunk_ends;
    for (int c = 0; c < 5; ++c) {
        const double ts[] = {1.0 + c, 1.5 + c}, v[] = {1, 2, 3, 4};
        xdf::append_samples(f, 1, xdf::Format::double64, 2, ts, v);
        chunk_ends.push_back(f.size());
    }
    for (size_t len = 4; len <= f.size(); ++len) {
        const std::span<const uint8_t> b(reinterpret_cast<const uint8_t *>(f.data()), len);
        if (len < after_header) {
            EXPECT_THROW(xdf::parse(b), xdf::Error) << len;
            continue;
        }
        const xdf::Recording r = xdf::parse(b);
        const size_t complete = std::count_if(chunk_ends.begin(), chunk_ends.end(), [&](size_t e) { return e <= len; });
        const bool on_boundary = len == after_header || len == header_end ||
                                 std::find(chunk_ends.begin(), chunk_ends.end(), len) != chunk_ends.end();
        EXPECT_EQ(r.streams.size(), len >= header_end ? 1u : 0u) << len;
        if (!r.streams.empty()) {
            EXPECT_EQ(r.streams[0].sample_count(), complete * 2) << len;
        }
        if (on_boundary) {
            EXPECT_TRUE(r.complete()) << len;
        } else {
            ASSERT_EQ(r.problems.size(), 1u) << len;
            EXPECT_NE(r.problems[0].find("beyond end of file"), std::string::npos) << r.problems[0];
            EXPECT_NE(r.problems[0].find("chunk at byte "), std::string::npos) << r.problems[0];
        }
    }
}

TEST(XdfReader, RefusesGarbage)
{
    const std::string junk = "PK\x03\x04 this is a zip file, not XDF";
    try {
        xdf::parse({reinterpret_cast<const uint8_t *>(junk.data()), junk.size()});
        FAIL();
    } catch (const xdf::Error &e) {
        EXPECT_NE(std::string(e.what()).find("not an XDF file"), std::string::npos) << e.what();
    }
    const std::string bad = std::string("XDF:") + "\x07garbage-after-magic";
    try {
        xdf::parse({reinterpret_cast<const uint8_t *>(bad.data()), bad.size()});
        FAIL();
    } catch (const xdf::Error &e) {
        EXPECT_NE(std::string(e.what()).find("invalid length-field size 7"), std::string::npos) << e.what();
    }
    EXPECT_THROW(xdf::read_file("/nonexistent/x.xdf"), xdf::Error);
}

TEST(XdfReader, SkipsDamageToTheNextBoundary)
{
    std::string f;
    xdf::append_file_start(f);
    xdf::append_stream_header(f, 1, xdf::stream_header_xml(gaze_info()));
    const double ts[] = {1.0}, v[] = {1, 2};
    xdf::append_samples(f, 1, xdf::Format::double64, 2, ts, v);
    const size_t damaged = f.size();
    xdf::append_samples(f, 1, xdf::Format::double64, 2, ts, v);
    f[damaged] = 0x05; // an invalid NumLengthBytes
    xdf::append_boundary(f);
    xdf::append_samples(f, 1, xdf::Format::double64, 2, ts, v);
    const xdf::Recording r = xdf::parse({reinterpret_cast<const uint8_t *>(f.data()), f.size()});
    EXPECT_EQ(r.streams.at(0).sample_count(), 2u);
    ASSERT_EQ(r.problems.size(), 2u);
    EXPECT_NE(r.problems[0].find("chunk at byte " + std::to_string(damaged)), std::string::npos) << r.problems[0];
}

TEST(XdfReader, ASamplesChunkForAnUnknownStreamIsReported)
{
    std::string f;
    xdf::append_file_start(f);
    const double ts[] = {1.0}, v[] = {1};
    xdf::append_samples(f, 9, xdf::Format::double64, 1, ts, v);
    const xdf::Recording r = xdf::parse({reinterpret_cast<const uint8_t *>(f.data()), f.size()});
    ASSERT_EQ(r.problems.size(), 1u);
    EXPECT_NE(r.problems[0].find("stream 9 has no stream header"), std::string::npos) << r.problems[0];
}

TEST(XdfWriter, ReportsAFullDiskAndKeepsTheFileWhole)
{
    if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this machine";
    xdf::Writer w("/dev/full");
    EXPECT_THROW(
        {
            try {
                w.flush();
            } catch (const xdf::Error &e) {
                EXPECT_NE(std::string(e.what()).find("/dev/full: write failed"), std::string::npos) << e.what();
                throw;
            }
        },
        xdf::Error);
    EXPECT_GT(w.bytes_buffered(), 0u); // nothing is dropped
}

} // namespace

namespace {
std::string file_with_stream_header(const std::string &header)
{
    std::string f = "XDF:";
    xdf::put_chunk_header(f, xdf::Tag::file_header, file_header_xml().size());
    f += file_header_xml();
    const uint32_t id = 0;
    xdf::put_chunk_header(f, xdf::Tag::stream_header, header.size(), &id);
    return f + header;
}
} // namespace

// Issue 11's second pattern (a length taken from the input unchecked): a
// header's channel_count of 4,000,000,000 was accepted, and channel_labels()
// (run by `fovea replay` and the scanpath plot) then asked for 4e9 strings,
// 128 GB: std::bad_alloc out of a file's bytes.
TEST(XdfReader, AChannelCountBeyondTheLimitIsRefusedWithTheStream)
{
    const std::string f = file_with_stream_header(
        "<?xml version=\"1.0\"?><info><name>huge</name><channel_count>4000000000</channel_count>"
        "<channel_format>float32</channel_format></info>");
    const xdf::Recording r = xdf::parse({reinterpret_cast<const uint8_t *>(f.data()), f.size()});
    for (const xdf::Stream &s : r.streams) EXPECT_LE(s.channel_labels().size(), xdf::kMaxChannels);
    EXPECT_TRUE(r.streams.empty());
    ASSERT_EQ(r.problems.size(), 1u);
    EXPECT_NE(r.problems[0].find("channel_count 4000000000 is more than"), std::string::npos) << r.problems[0];
}

// The tree of a header is destroyed recursively: a million nested elements
// (7 MB of header) overflowed the stack (SIGSEGV) before; now refused by depth.
TEST(XdfReader, XmlNestedTooDeepIsRefusedNotACrash)
{
    std::string deep = "<?xml version=\"1.0\"?><info><name>deep</name><desc>";
    for (int i = 0; i < 1000000; ++i) deep += "<a>";
    for (int i = 0; i < 1000000; ++i) deep += "</a>";
    deep += "</desc><channel_count>1</channel_count><channel_format>float32</channel_format></info>";
    const std::string f = file_with_stream_header(deep);
    const xdf::Recording r = xdf::parse({reinterpret_cast<const uint8_t *>(f.data()), f.size()});
    EXPECT_TRUE(r.streams.empty());
    ASSERT_EQ(r.problems.size(), 1u);
    EXPECT_NE(r.problems[0].find("nested deeper than"), std::string::npos) << r.problems[0];
}

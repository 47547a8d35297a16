// Every protocol vector decodes to its JSON through the C structs and the C
// decoders of libfovea, its JSON alone gives its bytes back, and regenerating
// the vectors reproduces the bytes.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <utility>

#include "fovea/fovea.h"
#include "vector_json.h"
#include "vector_sections.h"

namespace fs = std::filesystem;
using namespace fovea::vectors;
using nlohmann::json;

namespace {

const std::string kDir = std::string(FOVEA_SOURCE_DIR) + "/protocol/vectors";

std::vector<uint8_t> read_bin(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

json read_json(const fs::path& p) {
    std::ifstream in(p);
    return json::parse(in);
}

// Compares every field of the JSON object with the bytes at base. A field
// the JSON leaves out must be one a later minor added, and zero in these
// bytes: that is how a 1.0 vector reads under the 1.1 layout.
void expect_fields(const uint8_t* base, const std::vector<Field>& table, const json& want, const std::string& ctx) {
    size_t listed = 0;
    for (const Field& f : table) {
        json got = field_json(base, f);
        if (!want.contains(f.name)) {
            EXPECT_GT(f.since, 0) << ctx << ": missing " << f.name;
            EXPECT_TRUE(got == 0 || got == "") << ctx << ": " << f.name << " = " << got << " but the json omits it";
            continue;
        }
        ++listed;
        if (f.kind == Kind::F32 && got.is_number())
            EXPECT_EQ(float(got.get<double>()), float(want[f.name].get<double>())) << ctx << "." << f.name;
        else
            EXPECT_EQ(got, want[f.name]) << ctx << "." << f.name;
    }
    EXPECT_EQ(listed, want.size()) << ctx << ": the json names fields the layout lacks";
}

std::vector<fs::path> vectors() {
    std::vector<fs::path> v;
    for (auto& e : fs::directory_iterator(kDir))
        if (e.path().extension() == ".bin") v.push_back(e.path());
    std::sort(v.begin(), v.end());
    return v;
}

} // namespace

TEST(ProtocolVectors, EveryLayoutIsCovered) {
    std::set<std::string> layouts;
    std::set<uint32_t> types;
    for (auto& p : vectors()) {
        json j = read_json(fs::path(p).replace_extension(".json"));
        layouts.insert(j["layout"]);
        if (j["layout"] == "record") types.insert(j["record_type"].get<uint32_t>());
    }
    EXPECT_EQ(layouts, (std::set<std::string>{"record", "shm_header", "datagram"}));
    for (uint32_t t = FOVEA_REC_GAZE; t <= FOVEA_REC_GAZE_PREDICTION; ++t) EXPECT_TRUE(types.count(t)) << "type " << t;
}

// 1.0's data, subscribe and ack, and each kind 1.1 writes (docs/protocol.md §5).
TEST(ProtocolVectors, EveryDatagramKindIsCovered) {
    std::set<std::pair<uint32_t, uint32_t>> seen; // (minor, kind)
    for (auto& p : vectors()) {
        json j = read_json(fs::path(p).replace_extension(".json"));
        if (j["layout"] == "datagram") seen.insert({j["header"].value("minor", 0u), j["header"]["kind"]});
    }
    const std::set<std::pair<uint32_t, uint32_t>> want = {
        {0, FOVEA_DGRAM_DATA},          {0, FOVEA_DGRAM_SUBSCRIBE},        {0, FOVEA_DGRAM_ACK},
        {1, FOVEA_DGRAM_DATA},          {1, FOVEA_DGRAM_SUBSCRIBE},        {1, FOVEA_DGRAM_CHALLENGE},
        {1, FOVEA_DGRAM_SUBSCRIBE_COOKIE}, {1, FOVEA_DGRAM_TIME_REQUEST},  {1, FOVEA_DGRAM_TIME_REPLY},
        {1, FOVEA_DGRAM_STREAMS_REQUEST},  {1, FOVEA_DGRAM_STREAMS_REPLY}, {1, FOVEA_DGRAM_UNSUBSCRIBE},
        {1, FOVEA_DGRAM_ERROR}};
    for (auto [minor, kind] : want) EXPECT_TRUE(seen.count({minor, kind})) << "1." << minor << " kind " << kind;
}

TEST(ProtocolVectors, DecodeToTheirJson) {
    for (auto& p : vectors()) {
        SCOPED_TRACE(p.filename().string());
        auto bin = read_bin(p);
        json j = read_json(fs::path(p).replace_extension(".json"));
        ASSERT_EQ(bin.size(), j["size"].get<size_t>());
        if (j["layout"] == "record") {
            uint32_t type = j["record_type"];
            ASSERT_EQ(bin.size(), fovea_record_size(type));
            expect_fields(bin.data(), fields_of(type), j["fields"], "record");
        } else if (j["layout"] == "shm_header") {
            fovea_shm_header h;
            ASSERT_EQ(bin.size(), sizeof h);
            std::memcpy(&h, bin.data(), sizeof h);
            expect_fields(bin.data(), shm_header_fields(h.stream_count), j["fields"], "shm");
            EXPECT_EQ(fovea_check_header(&h, h.segment_size), FOVEA_OK) << fovea_last_error();
            EXPECT_EQ(fovea_check_header(&h, h.segment_size - 1), FOVEA_ERR_PROTOCOL);
            fovea_shm_header bad = h; // an unknown record type with size 0 (a reader would divide by it)
            bad.streams[1].record_type = 99;
            bad.streams[1].record_size = 0;
            EXPECT_EQ(fovea_check_header(&bad, bad.segment_size), FOVEA_ERR_PROTOCOL);
            bad = h; // descriptor i must describe stream i
            bad.streams[1].stream_id = 5;
            EXPECT_EQ(fovea_check_header(&bad, bad.segment_size), FOVEA_ERR_PROTOCOL);
            bad = h; // a ring reaching past the mapping
            bad.streams[1].slot_count = 1u << 20;
            EXPECT_EQ(fovea_check_header(&bad, bad.segment_size), FOVEA_ERR_PROTOCOL);
        } else {
            fovea_dgram_header h;
            const void* body;
            size_t body_len;
            ASSERT_EQ(fovea_decode_datagram(bin.data(), bin.size(), &h, &body, &body_len), FOVEA_OK)
                << fovea_last_error();
            // libfovea finds the body where the header says, as long as the kind's layout makes it.
            const Sections s = datagram_sections(j);
            EXPECT_EQ(h.kind, j["header"]["kind"].get<uint32_t>());
            EXPECT_EQ(static_cast<const uint8_t*>(body) - bin.data(), std::ptrdiff_t(s.header_size));
            EXPECT_EQ(body_len, s.end - s.header_size);
            ASSERT_LE(s.end, bin.size());
            for (const Section& part : s.parts) expect_fields(bin.data() + part.offset, part.fields, part.want, part.what);
        }
    }
}

// Every byte of a vector is what its JSON says: the fields written into zeros
// where the JSON's layout puts them (reserved words and padding stay zero).
TEST(ProtocolVectors, TheJsonAloneGivesTheBytes) {
    for (auto& p : vectors()) {
        SCOPED_TRACE(p.filename().string());
        json j = read_json(fs::path(p).replace_extension(".json"));
        const Sections s = vector_sections(j);
        ASSERT_EQ(s.end, j["size"].get<size_t>());
        std::vector<uint8_t> built(s.end, 0);
        for (const Section& part : s.parts)
            for (const Field& f : part.fields)
                if (part.want.contains(f.name)) field_put(built.data() + part.offset, f, part.want[f.name]);
        EXPECT_EQ(built, read_bin(p));
    }
}

TEST(ProtocolVectors, RegeneratingReproducesTheBytes) {
    std::string tmp = (fs::temp_directory_path() / ("fovea-vectors-" + std::to_string(getpid()))).string();
    fs::create_directories(tmp);
    ASSERT_EQ(std::system((std::string(FOVEA_BIN_DIR) + "/fovea-make-vectors " + tmp).c_str()), 0);
    for (auto& p : vectors()) {
        EXPECT_EQ(read_bin(p), read_bin(fs::path(tmp) / p.filename())) << p.filename();
        EXPECT_EQ(read_json(fs::path(p).replace_extension(".json")),
                  read_json((fs::path(tmp) / p.filename()).replace_extension(".json")))
            << p.filename();
    }
    fs::remove_all(tmp);
}

TEST(ProtocolVectors, TheGeneratorFailsOnADirectoryItCannotWrite) {
    const std::string cmd = std::string(FOVEA_BIN_DIR) + "/fovea-make-vectors /nonexistent/fovea-vectors 2>/dev/null";
    const int rc = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(rc));
    EXPECT_EQ(WEXITSTATUS(rc), 1);
}

// A 1.1 body shorter than its layout by one byte is refused (a streams
// request's padding is the one part a sender may shorten).
TEST(ProtocolVectors, Truncated1_1DatagramsAreRefused) {
    for (const char* name : {"dgram_gaze_1_1", "dgram_subscribe_1_1", "dgram_challenge", "dgram_subscribe_cookie",
                             "dgram_time_request", "dgram_time_reply", "dgram_streams_reply"}) {
        auto bin = read_bin(fs::path(kDir) / (std::string(name) + ".bin"));
        ASSERT_FALSE(bin.empty()) << name;
        fovea_dgram_header h;
        const void* body;
        size_t n;
        EXPECT_EQ(fovea_decode_datagram(bin.data(), bin.size() - 1, &h, &body, &n), FOVEA_ERR_PROTOCOL) << name;
    }
    auto req = read_bin(fs::path(kDir) / "dgram_streams_request.bin");
    fovea_dgram_header h;
    const void* body;
    size_t n;
    const size_t bare = FOVEA_STREAMS_REQUEST_LEN(0);
    EXPECT_EQ(fovea_decode_datagram(req.data(), bare, &h, &body, &n), FOVEA_OK) << fovea_last_error();
    EXPECT_EQ(fovea_decode_datagram(req.data(), bare - 1, &h, &body, &n), FOVEA_ERR_PROTOCOL);
}

TEST(ProtocolVectors, DatagramDecoderRejectsMalformedInput) {
    auto bin = read_bin(fs::path(kDir) / "dgram_head_multi.bin");
    fovea_dgram_header h;
    const void* body;
    size_t n;
    // Truncated by one byte, by a whole record, down to the header, below it.
    for (size_t cut : {size_t(1), sizeof(fovea_head_pose), bin.size() - sizeof h, bin.size() - 3}) {
        EXPECT_EQ(fovea_decode_datagram(bin.data(), bin.size() - cut, &h, &body, &n), FOVEA_ERR_PROTOCOL) << cut;
        EXPECT_NE(std::string(fovea_last_error()), "");
    }
    auto bad = bin;
    bad[0] ^= 0xff; // magic
    EXPECT_EQ(fovea_decode_datagram(bad.data(), bad.size(), &h, &body, &n), FOVEA_ERR_PROTOCOL);
    bad = bin;
    bad[offsetof(fovea_dgram_header, record_size)] += 8; // record size not the stream's
    EXPECT_EQ(fovea_decode_datagram(bad.data(), bad.size(), &h, &body, &n), FOVEA_ERR_PROTOCOL);
    bad = bin;
    bad[offsetof(fovea_dgram_header, stream_id)] = 99; // no such stream
    EXPECT_EQ(fovea_decode_datagram(bad.data(), bad.size(), &h, &body, &n), FOVEA_ERR_PROTOCOL);
    // Random bytes never crash the decoder and are never accepted as data.
    srand(1);
    for (int i = 0; i < 20000; ++i) {
        uint8_t r[FOVEA_DGRAM_MAX];
        size_t len = size_t(rand()) % sizeof r;
        for (size_t k = 0; k < len; ++k) r[k] = uint8_t(rand());
        int res = fovea_decode_datagram(r, len, &h, &body, &n);
        EXPECT_EQ(res, FOVEA_ERR_PROTOCOL);
    }
}

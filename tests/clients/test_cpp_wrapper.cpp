// The C++ wrapper against the "1.7" segment (tests/protocol/future_producer.h):
// built twice, as C++17 (game engines) and C++20, from this one file.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "fovea/fovea.hpp"
#include "future_producer.h"

namespace fu = fovea::future;

namespace {
struct FutureSegment {
    std::string dir = (std::filesystem::temp_directory_path() /
                       ("fovea-cpp" + std::to_string(__cplusplus) + "-" + std::to_string(getpid()))).string();
    FutureSegment() {
        std::filesystem::create_directories(dir);
        fu::write_segment(dir);
    }
    ~FutureSegment() {
        fu::unlink_segment(dir);
        std::filesystem::remove_all(dir);
    }
};
} // namespace

TEST(CppWrapper, ListsAndOpensStreamsByName) {
    FutureSegment seg;
    fovea::Client c(seg.dir);
    std::vector<fovea_stream_info> list = c.streams();
    ASSERT_EQ(list.size(), fu::kStreams);
    for (uint32_t id = 0; id < fu::kStreams; ++id) {
        EXPECT_EQ(std::string(list[id].name), fu::name_of(id));
        EXPECT_EQ(list[id].record_type, fu::type_of(id));
        EXPECT_EQ(c.stream(fu::name_of(id)), id);
    }
    EXPECT_THROW(c.stream("gaze@nowhere"), fovea::Error);
    auto hmd = c.reader<fovea_gaze_sample>("gaze@hmd"); // 160-byte records: the known 136 arrive
    auto last = hmd.latest();
    ASSERT_TRUE(last.has_value());
    EXPECT_EQ(last->h.seq, fu::kPublished - 1);
    EXPECT_EQ(last->eye[0].x_norm, fu::gaze_x(fu::kHmd, fu::kPublished - 1));
    fu::publish(seg.dir, fu::kHmd, fu::kPublished);
    fovea_gaze_sample buf[8];
    uint64_t lost = 0;
    fovea::span<fovea_gaze_sample> got = hmd.read_new(buf, &lost);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(got[0].h.seq, fu::kPublished);
    EXPECT_EQ(lost, 0u);
    auto classic = c.reader<fovea_gaze_sample>(FOVEA_STREAM_GAZE); // the 1.0 ids keep working
    EXPECT_TRUE(classic.latest().has_value());
    EXPECT_THROW(c.reader<fovea_head_pose>("gaze@hmd"), fovea::Error); // wrong record type
}

TEST(CppWrapper, BuiltInTheStandardItClaims) {
#ifdef FOVEA_EXPECT_CXX
    EXPECT_EQ(__cplusplus / 100, FOVEA_EXPECT_CXX / 100);
#endif
}

// HID 0x12 codec: the GazeHid-layout descriptor parses to the byte offsets
// of devices.md §4.3, reports round-trip, fields are found by usage (a
// reordered descriptor still decodes), malformed descriptors are refused.
#include <gtest/gtest.h>

#include <random>

#include "hid/codec.h"

using namespace fovea::hid;

TEST(HidCodec, GazeHidLayoutHasTheReferenceOffsets) {
    Descriptor d;
    std::string err;
    auto desc = gazehid_descriptor();
    ASSERT_TRUE(d.parse(desc, &err)) << err;
    EXPECT_EQ(d.application(), U(usage::EyeTracker));
    EXPECT_EQ(d.report_bytes(Kind::Input, 0x10), 65u);
    EXPECT_EQ(d.report_bytes(Kind::Feature, 0x11), 22u);
    EXPECT_EQ(d.report_bytes(Kind::Feature, 0x12), 19u);
    EXPECT_EQ(d.report_bytes(Kind::Feature, 0x13), 4u);
    EXPECT_EQ(d.report_bytes(Kind::Feature, 0x14), 2u);
    const Field* gx = d.find(Kind::Input, U(usage::PosX), U(usage::GazePoint));
    ASSERT_NE(gx, nullptr);
    EXPECT_EQ(1 + gx->bit_offset / 8, 9u); // offset 9 in the report
    const Field* lz = d.find(Kind::Input, U(usage::PosZ), U(usage::LeftEye));
    ASSERT_NE(lz, nullptr);
    EXPECT_EQ(1 + lz->bit_offset / 8, 25u);
    const Field* rx = d.find(Kind::Input, U(usage::PosX), U(usage::RightEye));
    EXPECT_EQ(1 + rx->bit_offset / 8, 29u);
}

TEST(HidCodec, ReportsRoundTrip) {
    Descriptor d;
    ASSERT_TRUE(d.parse(gazehid_descriptor(true), nullptr));
    TrackingData t;
    t.t_us = 0x0123456789ABCDEFull;
    t.gaze_um[0] = 265000;
    t.gaze_um[1] = -5;
    t.left_um[0] = -31500, t.left_um[1] = 1000, t.left_um[2] = 650000;
    t.right_um[0] = 31500, t.right_um[1] = 1000, t.right_um[2] = 650000;
    t.head_um[2] = 640000;
    auto r = encode_tracking(d, t);
    ASSERT_EQ(r.size(), 65u);
    EXPECT_EQ(r[0], 0x10);
    EXPECT_EQ(r[1], 0xEF); // timestamp LE at offset 1
    TrackingData o;
    ASSERT_TRUE(decode_tracking(d, r, o));
    EXPECT_EQ(o.t_us, t.t_us);
    EXPECT_EQ(o.gaze_um[0], 265000);
    EXPECT_EQ(o.gaze_um[1], -5);
    EXPECT_EQ(o.left_um[0], -31500);
    EXPECT_EQ(o.right_um[2], 650000);
    EXPECT_TRUE(o.has_head);
    EXPECT_EQ(o.head_um[2], 640000);

    CapabilitiesReport c{1, 50000, 65000, 90000, 0, 0};
    auto cr = encode_capabilities(d, c);
    // devices.md §4.3 example: 11 01 50C30000 E8FD0000 905F0100 ...
    std::vector<uint8_t> want{0x11, 0x01, 0x50, 0xC3, 0, 0, 0xE8, 0xFD, 0, 0, 0x90, 0x5F, 0x01, 0};
    ASSERT_GE(cr.size(), want.size());
    EXPECT_TRUE(std::equal(want.begin(), want.end(), cr.begin()));
    CapabilitiesReport co;
    ASSERT_TRUE(decode_capabilities(d, cr, co));
    EXPECT_EQ(co.opt_um, 65000);

    StatusReport s{1, 90};
    StatusReport so;
    ASSERT_TRUE(decode_status(d, encode_status(d, s), so));
    EXPECT_EQ(so.sampling_hz, 90);
    EXPECT_EQ(decode_control(d, encode_control(d, mode::GazePoint | mode::EyePosition)), 3);
    ConfigurationReport cf{0x10AC, 0x4321, 2020, 777, 527000, 296000};
    ConfigurationReport cfo;
    ASSERT_TRUE(decode_configuration(d, encode_configuration(d, cf), cfo));
    EXPECT_EQ(cfo.cal_w_um, 527000);
    EXPECT_EQ(cfo.serial, 777u);
}

TEST(HidCodec, ShortOrWrongReportsAreRefused) {
    Descriptor d;
    ASSERT_TRUE(d.parse(gazehid_descriptor(), nullptr));
    TrackingData o;
    std::vector<uint8_t> shortr(20, 0);
    shortr[0] = 0x10;
    EXPECT_FALSE(decode_tracking(d, shortr, o));
    std::vector<uint8_t> other(65, 0);
    other[0] = 0x13;
    EXPECT_FALSE(decode_tracking(d, other, o));
}

TEST(HidCodec, MalformedDescriptorsAreRefusedAndRandomBytesBounded) {
    Descriptor d;
    std::string err;
    EXPECT_FALSE(d.parse(std::vector<uint8_t>{0xA1, 0x01}, &err)); // unterminated
    EXPECT_FALSE(d.parse(std::vector<uint8_t>{0x75}, &err));       // truncated
    EXPECT_FALSE(d.parse(std::vector<uint8_t>{0x75, 0x08, 0x97, 0xFF, 0xFF, 0xFF, 0x7F, 0x09, 0x01, 0x81, 0x02}, &err));
    std::mt19937 rng(5);
    for (int i = 0; i < 2000; ++i) {
        std::vector<uint8_t> junk(rng() % 300);
        for (auto& b : junk) b = uint8_t(rng());
        if (d.parse(junk, nullptr)) {
            EXPECT_LE(d.fields().size(), Descriptor::kMaxFields);
            TrackingData o;
            decode_tracking(d, junk, o);
        }
    }
}

// Issue 11: a Usage Maximum of 0xFFFFFFFF wrapped the range loop (x <= u is
// always true), which grew the usage list until bad_alloc (1 GB in 2 s); a
// 23-byte descriptor did it. Now the range is counted and bounded.
TEST(HidCodec, UsageRangeEndingAtTheTopIsBoundedNotEndless) {
    const std::vector<uint8_t> top{0x05, 0x12, 0x09, 0x01, 0xA1, 0x01,       // page 0x12, application
                                   0x1B, 0x00, 0x00, 0x00, 0x00,             // usage minimum 0x00000000
                                   0x2B, 0xFF, 0xFF, 0xFF, 0xFF,             // usage maximum 0xFFFFFFFF
                                   0x75, 0x08, 0x95, 0x01, 0x81, 0x02, 0xC0}; // 1 x 8 bit input, end
    ASSERT_EQ(top.size(), 23u);
    Descriptor d;
    std::string err;
    EXPECT_FALSE(d.parse(top, &err));
    EXPECT_NE(err.find("usage range 0x0..0xFFFFFFFF declares 4294967296 usages"), std::string::npos) << err;
    EXPECT_NE(err.find("at descriptor byte 11"), std::string::npos) << err;

    // A small range that ends at the very top is fine: 16 usages, the last 0xFFFFFFFF.
    std::vector<uint8_t> small = top;
    small[7] = 0xF0, small[8] = small[9] = small[10] = 0xFF; // minimum 0xFFFFFFF0
    small[19] = 0x10;                                        // report count 16
    ASSERT_TRUE(d.parse(small, &err)) << err;
    ASSERT_EQ(d.fields().size(), 16u);
    EXPECT_EQ(d.fields().front().usage, 0xFFFFFFF0u);
    EXPECT_EQ(d.fields().back().usage, 0xFFFFFFFFu);

    // A maximum below the minimum is refused with both ends named.
    std::vector<uint8_t> reversed = top;
    reversed[7] = 0x10;                                                            // minimum 0x10
    reversed[12] = reversed[13] = reversed[14] = reversed[15] = 0x00;             // maximum 0x0
    EXPECT_FALSE(d.parse(reversed, &err));
    EXPECT_NE(err.find("usage range 0x10..0x0 ends below its start"), std::string::npos) << err;
}

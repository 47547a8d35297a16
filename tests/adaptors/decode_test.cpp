// `fovea decode`: the key sets of docs/decode.md, garbage counted on stderr,
// exit status 0 on garbage and 2 on bad options; device logs as input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "decode.h"
#include "fob/codec.h"
#include "iscan/codec.h"

using namespace fovea;
using nlohmann::json;

namespace {
std::string last_out;
std::vector<json> run(std::vector<std::string> args, const std::string& in, std::string* err = nullptr, int* rc = nullptr) {
    std::istringstream is(in);
    std::ostringstream os, es;
    int r = decode_main(args, is, os, es);
    last_out = os.str();
    if (rc) *rc = r;
    if (err) *err = es.str();
    std::vector<json> v;
    std::istringstream lines(os.str());
    for (std::string l; std::getline(lines, l);) v.push_back(json::parse(l));
    return v;
}
} // namespace

TEST(Decode, IscanWordsAndTrackLoss) {
    std::string s = "xx";
    uint8_t b[8];
    int16_t w1[3] = {100, -5, 35}, w0[3] = {0, 0, 0};
    iscan::encode(w1, b), s.append(reinterpret_cast<char*>(b), 8);
    iscan::encode(w0, b), s.append(reinterpret_cast<char*>(b), 8);
    s += "DD";
    std::string err;
    auto v = run({"iscan", "--words", "por_h,por_v,pupil_d"}, s, &err);
    ASSERT_EQ(v.size(), 2u);
    EXPECT_EQ(v[0], json::parse(R"({"valid":true,"por_h":100,"por_v":-5,"pupil_d":35})"));
    EXPECT_EQ(v[1]["valid"], false);
    EXPECT_NE(err.find("2 garbage bytes"), std::string::npos) << err;
}

TEST(Decode, FlockPositionQuaternionGroupAndAngles) {
    fob::Layout l{fob::Format::PosQuat, true, false};
    fob::Record r;
    r.n = 7;
    r.addr = 2;
    r.w[0] = fob::from_inches(12.0, 36);
    r.w[3] = 32767;
    uint8_t b[15];
    fob::encode_record(r, l, b);
    auto v = run({"fob", "--group"}, std::string(reinterpret_cast<char*>(b), 15));
    ASSERT_EQ(v.size(), 1u);
    // Keys in the documented order, and no others.
    EXPECT_EQ(v[0].size(), 8u);
    size_t pos = 0;
    for (const char* k : {"\"addr\"", "\"x_in\"", "\"y_in\"", "\"z_in\"", "\"q0\"", "\"q1\"", "\"q2\"", "\"q3\""}) {
        size_t p = last_out.find(k);
        ASSERT_NE(p, std::string::npos) << k;
        EXPECT_GE(p, pos) << k;
        pos = p;
    }
    EXPECT_EQ(v[0]["addr"], 2);
    EXPECT_NEAR(v[0]["x_in"].get<double>(), 11.997, 1e-3);
    EXPECT_NEAR(v[0]["q0"].get<double>(), 0.99988, 1e-4);
    fob::Layout la{fob::Format::PosAngles, false, false};
    fob::Record ra;
    ra.n = 6;
    ra.w[3] = fob::from_degrees(90);
    uint8_t c[12];
    fob::encode_record(ra, la, c);
    auto va = run({"fob", "--format", "position/angles"}, std::string(reinterpret_cast<char*>(c), 12));
    ASSERT_EQ(va.size(), 1u);
    EXPECT_FALSE(va[0].contains("addr"));
    EXPECT_DOUBLE_EQ(va[0]["azimuth_deg"].get<double>(), 90.0);
    EXPECT_TRUE(va[0].contains("elevation_deg"));
    EXPECT_TRUE(va[0].contains("roll_deg"));
}

TEST(Decode, SmiSamplesAndMessages) {
    std::string err;
    auto v = run({"smi", "--format", "%ET %TU %SX %SY %DX %DY"},
                 "ET_SPL b 1000 10 11  20 21 3.5 3.6 3.7 3.8\nnoise\nET_PNT 1 96 54\r\nET_SPL b 1\n", &err);
    ASSERT_EQ(v.size(), 2u);
    EXPECT_EQ(v[0], json::parse(R"({"t_us":1000,"eye":"b",
        "left":{"gaze_x_px":10,"gaze_y_px":20,"pupil_dx_px":3.5,"pupil_dy_px":3.7},
        "right":{"gaze_x_px":11,"gaze_y_px":21,"pupil_dx_px":3.6,"pupil_dy_px":3.8}})"));
    EXPECT_EQ(v[1]["message"], "ET_PNT");
    EXPECT_EQ(v[1]["args"].size(), 3u);
    EXPECT_NE(err.find("2 garbage lines"), std::string::npos) << err;
}

TEST(Decode, DeviceLogInputAndBadOptions) {
    std::string log = "# Fovea-Device-Log: 1\n# Device: iscan\n0.0 > 80\n0.1 < 44 44 01 00\n0.2 < 02 00 44 44 03 00 04 00\n";
    auto v = run({"iscan", "--words", "a,b"}, log);
    ASSERT_EQ(v.size(), 2u) << "host->device bytes are not decoded";
    EXPECT_EQ(v[0]["a"], 1);
    EXPECT_EQ(v[0]["b"], 2);
    EXPECT_EQ(v[1]["a"], 3);
    int rc = 0;
    run({"iscan"}, "", nullptr, &rc);
    EXPECT_EQ(rc, 2);
    run({"nosuch"}, "", nullptr, &rc);
    EXPECT_EQ(rc, 2);
    run({"fob", "--scale", "50"}, "", nullptr, &rc);
    EXPECT_EQ(rc, 2);
    run({"fob"}, std::string(1000, '\x7f'), nullptr, &rc);
    EXPECT_EQ(rc, 0) << "garbage is not an error";
}

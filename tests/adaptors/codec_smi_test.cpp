// SMI codec: binocular ET_SPL (left then right per field), whitespace runs,
// the RED default layout with TU before ET, message splitting, encode/parse
// round trip, bounded work on random lines.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "smi/codec.h"

using namespace fovea::smi;

TEST(SmiCodec, ParsesBinocularSampleLeftThenRight) {
    Format f;
    std::string err;
    ASSERT_TRUE(parse_format("\"%ET %TU %SX %SY %DX %DY\"", f, &err)) << err;
    Sample s;
    ASSERT_TRUE(parse_sample("ET_SPL b 100527771763 788 790  258 259 12.1 12.2 11.0 11.5\r\n", f, s, &err)) << err;
    EXPECT_EQ(s.eye, 'b');
    EXPECT_EQ(s.t_us, 100527771763);
    EXPECT_EQ(s.left[int(Tok::SX)], 788);
    EXPECT_EQ(s.right[int(Tok::SX)], 790);
    EXPECT_EQ(s.left[int(Tok::SY)], 258);
    EXPECT_EQ(s.right[int(Tok::SY)], 259);
    EXPECT_DOUBLE_EQ(s.left[int(Tok::DX)], 12.1);
    EXPECT_DOUBLE_EQ(s.right[int(Tok::DY)], 11.5);
}

TEST(SmiCodec, ParsesRedDefaultWithTimeFirst) {
    Format f;
    std::string err;
    ASSERT_TRUE(parse_format("%TU %ET %SX %SY %DX %DY %EX %EY %EZ %PX %PY %PD %SC", f, &err)) << err;
    Sample s;
    ASSERT_TRUE(parse_sample("ET_SPL 100527771763 b 788 788 258 258 12.105186 10.957320 12.105186 "
                             "10.957320 -59.875  3.226 14.819 17.609 586.966 580.848 379.807800 "
                             "654.019907 438.804785 425.142153 3.09 2.82 3",
                             f, s, &err))
        << err;
    EXPECT_EQ(s.t_us, 100527771763);
    EXPECT_DOUBLE_EQ(s.left[int(Tok::EX)], -59.875);
    EXPECT_DOUBLE_EQ(s.right[int(Tok::PD)], 2.82);
    EXPECT_DOUBLE_EQ(s.scene, 3);
}

TEST(SmiCodec, MonocularAndErrors) {
    Format f;
    std::string err;
    ASSERT_TRUE(parse_format("%ET %TS %SX %SY", f, &err));
    Sample s;
    ASSERT_TRUE(parse_sample("ET_SPL r 1000 5 6", f, s, &err)) << err;
    EXPECT_EQ(s.t_us, 1000000);
    EXPECT_EQ(s.right[int(Tok::SX)], 5);
    EXPECT_FALSE(parse_sample("ET_SPL r 1000 5", f, s, &err));
    EXPECT_FALSE(parse_sample("ET_SPL q 1000 5 6", f, s, &err));
    EXPECT_FALSE(parse_sample("ET_SPL r 1000 5 6 7", f, s, &err));
    EXPECT_FALSE(parse_sample("ET_SPL r 1000 5 nan", f, s, &err));
    EXPECT_FALSE(parse_format("%ET %QQ", f, &err));
}

TEST(SmiCodec, EncodeParseRoundTrip) {
    Format f;
    ASSERT_TRUE(parse_format("%ET %TU %SX %SY %DX %DY %PD", f, nullptr));
    Sample s;
    s.eye = 'b';
    s.t_us = 123456789;
    s.left[int(Tok::SX)] = 100, s.right[int(Tok::SX)] = 104;
    s.left[int(Tok::SY)] = 200, s.right[int(Tok::SY)] = 201;
    s.left[int(Tok::DX)] = 11.5, s.right[int(Tok::DX)] = 11.25;
    s.left[int(Tok::DY)] = 10.5, s.right[int(Tok::DY)] = 10.75;
    s.left[int(Tok::PD)] = 3.5, s.right[int(Tok::PD)] = 3.25;
    char buf[256];
    size_t n = encode_sample(s, f, buf);
    ASSERT_GT(n, 0u);
    Sample r;
    std::string err;
    ASSERT_TRUE(parse_sample(std::string_view(buf, n), f, r, &err)) << err;
    EXPECT_EQ(r.t_us, s.t_us);
    for (Tok t : {Tok::SX, Tok::SY, Tok::DX, Tok::DY, Tok::PD}) {
        EXPECT_DOUBLE_EQ(r.left[int(t)], s.left[int(t)]);
        EXPECT_DOUBLE_EQ(r.right[int(t)], s.right[int(t)]);
    }
}

TEST(SmiCodec, SplitsMessages) {
    Message m;
    ASSERT_TRUE(split_message("ET_PNT 3  960 540\n", m));
    EXPECT_EQ(m.cmd, "ET_PNT");
    ASSERT_EQ(m.nargs, 3);
    EXPECT_EQ(m.arg[1], "960");
    ASSERT_TRUE(split_message("ET_FRM \"%ET %TU\"", m));
    ASSERT_EQ(m.nargs, 1);
    EXPECT_EQ(m.arg[0], "%ET %TU");
    EXPECT_FALSE(split_message("   \r\n", m));
}

TEST(SmiCodec, RandomLinesAreBoundedWork) {
    std::mt19937 rng(3);
    Format f;
    ASSERT_TRUE(parse_format("%ET %TU %SX %SY %DX %DY", f, nullptr));
    int ok = 0;
    for (int i = 0; i < 20000; ++i) {
        std::string line = "ET_SPL ";
        int n = int(rng() % 120);
        for (int k = 0; k < n; ++k) line += " b0123456789.-e \t"[rng() % 17];
        Sample s;
        Message m;
        ok += parse_sample(line, f, s, nullptr);
        split_message(line, m);
        EXPECT_LE(m.nargs, Message::kMaxArgs);
    }
    EXPECT_LT(ok, 20000);
}

// The seat codecs: SimTools/FlyPT strings (known vectors from the reference's
// suggested mapping, every format, resynchronisation), the Modbus register
// map both ways, and the seat's axis limits.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "canopen/codec.h"
#include "common/seat_axes.h"
#include "config_error.h"
#include "fovea_seat.h"
#include "modbus/codec.h"
#include "serial/codec.h"

using namespace fovea;
using namespace fovea::seat_serial;

namespace {

std::vector<Token> tpl(const std::string& s, bool fb = false) {
    std::vector<Token> t;
    std::string err;
    EXPECT_TRUE(compile(s, t, &err, fb)) << err;
    return t;
}

std::vector<uint8_t> enc(const std::vector<Token>& t, const Encoding& e, double pitch, double roll, uint8_t st = 0,
                         uint8_t fault = 0) {
    std::vector<uint8_t> b(max_length(t, e));
    Frame f;
    f.axis[0] = pitch, f.axis[1] = roll, f.status = st, f.fault = fault;
    b.resize(encode(t, e, f, b));
    return b;
}

std::vector<Frame> dec(const std::vector<Token>& t, const Encoding& e, const std::vector<uint8_t>& bytes, size_t chunk,
                       uint64_t* bad = nullptr) {
    Decoder d(t, e);
    std::vector<Frame> out;
    for (size_t i = 0; i < bytes.size(); i += chunk)
        d.feed({bytes.data() + i, std::min(chunk, bytes.size() - i)}, [&](const Frame& f) { out.push_back(f); });
    if (bad) *bad = d.bad();
    return out;
}

} // namespace

TEST(SeatSerialCodec, SixteenBitBinaryMatchesTheReferenceMapping) {
    Encoding e; // 16-bit binary over [-60, 60]
    auto t = tpl("<Axis1a>");
    EXPECT_EQ(enc(t, e, -60, 0), (std::vector<uint8_t>{0x00, 0x00}));
    EXPECT_EQ(enc(t, e, 0, 0), (std::vector<uint8_t>{0x80, 0x00}));
    EXPECT_EQ(enc(t, e, 60, 0), (std::vector<uint8_t>{0xFF, 0xFF}));
    EXPECT_EQ(enc(t, e, 30, 0), (std::vector<uint8_t>{0xBF, 0xFF}));
    EXPECT_EQ(enc(t, e, 90, 0), (std::vector<uint8_t>{0xFF, 0xFF})); // clamped, never wrapped
}

TEST(SeatSerialCodec, TenBitSmc3Packets) {
    Encoding e;
    e.scale.bits = 10;
    auto t = tpl("[A<Axis1a>][B<Axis2a>]");
    EXPECT_EQ(enc(t, e, -60, 60), (std::vector<uint8_t>{'[', 'A', 0x00, 0x00, ']', '[', 'B', 0x03, 0xFF, ']'}));
    EXPECT_EQ(enc(t, e, 0, 0), (std::vector<uint8_t>{'[', 'A', 0x02, 0x00, ']', '[', 'B', 0x02, 0x00, ']'})); // 512
}

TEST(SeatSerialCodec, FlyPtStringWithLiteralBytes) {
    Encoding e;
    auto t = tpl("<255><255>F1<Axis1a>2<Axis2a>!");
    auto b = enc(t, e, 0, -60);
    EXPECT_EQ(b, (std::vector<uint8_t>{0xFF, 0xFF, 'F', '1', 0x80, 0x00, '2', 0x00, 0x00, '!'}));
}

TEST(SeatSerialCodec, DecimalAndHexText) {
    Encoding e;
    e.scale.bits = 8;
    e.format = Format::Decimal;
    auto t = tpl("A<Axis1a>B<Axis2a>X");
    auto b = enc(t, e, 0, 60);
    EXPECT_EQ(std::string(b.begin(), b.end()), "A128B255X");
    e.format = Format::Hex;
    e.scale.bits = 12;
    b = enc(t, e, -60, 60);
    EXPECT_EQ(std::string(b.begin(), b.end()), "A000BFFFX");
}

TEST(SeatSerialCodec, RoundTripInEveryFormatBitWidthAndChunking) {
    for (Format fm : {Format::Binary, Format::Decimal, Format::Hex})
        for (int bits : {8, 10, 12, 16}) {
            Encoding e;
            e.format = fm;
            e.scale.bits = bits;
            auto t = tpl("<255>R<Axis1a>,<Axis2a>,<Status>,<Fault>;", true);
            std::vector<uint8_t> stream;
            std::vector<std::pair<double, double>> want;
            for (int k = 0; k < 20; ++k) {
                const double p = -60 + 6.1 * k, r = 55 - 5.3 * k;
                auto b = enc(t, e, p, r, uint8_t(k), uint8_t(200 - k));
                stream.insert(stream.end(), b.begin(), b.end());
                want.emplace_back(p, r);
            }
            const double q = 120.0 / ((1 << bits) - 1); // one code
            for (size_t chunk : {size_t(1), size_t(3), size_t(7), stream.size()}) {
                auto got = dec(t, e, stream, chunk);
                ASSERT_EQ(got.size(), want.size()) << "format " << int(fm) << " bits " << bits << " chunk " << chunk;
                for (size_t k = 0; k < got.size(); ++k) {
                    EXPECT_NEAR(got[k].axis[0], want[k].first, q / 2 + 1e-9);
                    EXPECT_NEAR(got[k].axis[1], want[k].second, q / 2 + 1e-9);
                    EXPECT_EQ(got[k].status, k);
                    EXPECT_EQ(got[k].fault, 200 - k);
                }
            }
        }
}

TEST(SeatSerialCodec, GarbageBetweenFramesIsCountedAndFramesAroundItSurvive) {
    Encoding e;
    auto t = tpl("<255>R<Axis1a><Axis2a><Status>", true);
    std::vector<uint8_t> s = enc(t, e, 10, -10, 1);
    const std::vector<uint8_t> junk = {0x12, 'R', 0x00, 0xFF, 0x34, 'x', 0x00};
    s.insert(s.end(), junk.begin(), junk.end());
    auto b = enc(t, e, 20, -20, 3);
    s.insert(s.end(), b.begin(), b.end());
    uint64_t bad = 0;
    auto got = dec(t, e, s, 1, &bad);
    ASSERT_GE(got.size(), 2u);
    EXPECT_NEAR(got.front().axis[0], 10, 0.01);
    EXPECT_NEAR(got.back().axis[0], 20, 0.01);
    EXPECT_NEAR(got.back().axis[1], -20, 0.01);
    EXPECT_EQ(got.back().status, 3);
    EXPECT_GT(bad, 0u);
}

TEST(SeatSerialCodec, DecimalValueTooLongOrOutOfRangeIsRejected) {
    Encoding e;
    e.format = Format::Decimal;
    e.scale.bits = 8;
    auto t = tpl("A<Axis1a>X");
    const std::string s = "A999XA1234567890123XA7X";
    uint64_t bad = 0;
    auto got = dec(t, e, std::vector<uint8_t>(s.begin(), s.end()), 1, &bad);
    ASSERT_EQ(got.size(), 1u); // 999 > 255, the long one overflows: only A7X
    EXPECT_NEAR(got[0].axis[0], -60 + 120.0 * 7 / 255, 1e-9);
    EXPECT_GE(bad, 2u);
}

TEST(SeatSerialCodec, BadTemplatesSayWhy) {
    std::vector<Token> t;
    std::string err;
    EXPECT_FALSE(compile("<Axis7a>", t, &err, false));
    EXPECT_NE(err.find("Axis7a"), std::string::npos);
    EXPECT_FALSE(compile("<256>", t, &err, false));
    EXPECT_FALSE(compile("<Axis1a", t, &err, false));
    EXPECT_NE(err.find("unclosed"), std::string::npos);
    EXPECT_FALSE(compile("<Status>", t, &err, false)); // only in feedback
    EXPECT_TRUE(compile("<Status>", t, &err, true));
    EXPECT_FALSE(compile("", t, &err, false));
}

TEST(SeatModbusCodec, SignedAndWideValuesBothWays) {
    seat_modbus::RegisterMap m;
    uint16_t r[2];
    ASSERT_EQ(seat_modbus::encode_value(m, -12.34, r), 1);
    EXPECT_EQ(r[0], uint16_t(-1234));
    EXPECT_DOUBLE_EQ(seat_modbus::decode_value(m, r), -12.34);
    seat_modbus::encode_value(m, 400, r); // 40000 counts: clamped to int16
    EXPECT_EQ(int16_t(r[0]), 32767);
    m.type = seat_modbus::ValueType::Int32;
    m.counts_per_deg = 10000;
    ASSERT_EQ(seat_modbus::encode_value(m, -45.5, r), 2);
    EXPECT_EQ((uint32_t(r[0]) << 16) | r[1], uint32_t(-455000)); // high word first
    EXPECT_DOUBLE_EQ(seat_modbus::decode_value(m, r), -45.5);
    m.type = seat_modbus::ValueType::Uint16;
    m.counts_per_deg = 100, m.counts_offset = 6000; // 0 deg = 6000 counts
    seat_modbus::encode_value(m, -60, r);
    EXPECT_EQ(r[0], 0);
}

TEST(SeatModbusCodec, FeedbackBlockAndStatusWord) {
    seat_modbus::RegisterMap m; // default: input 0..3
    const seat_modbus::Block b = seat_modbus::feedback_block(m);
    EXPECT_EQ(b.start, 0);
    EXPECT_EQ(b.count, 4);
    uint16_t regs[4] = {uint16_t(-500), 250, 0, 0};
    regs[2] = seat_modbus::status_word(m, FOVEA_SEAT_ENABLED | FOVEA_SEAT_HOMED | FOVEA_SEAT_ESTOP);
    EXPECT_EQ(regs[2], 0x13);
    auto f = seat_modbus::decode_feedback(m, b, regs);
    EXPECT_DOUBLE_EQ(f.pitch, -5.0);
    EXPECT_DOUBLE_EQ(f.roll, 2.5);
    EXPECT_EQ(f.flags, FOVEA_SEAT_ENABLED | FOVEA_SEAT_HOMED | FOVEA_SEAT_ESTOP);
    regs[3] = 0x2310; // an alarm is a fault even without the fault bit
    f = seat_modbus::decode_feedback(m, b, regs);
    EXPECT_TRUE(f.flags & FOVEA_SEAT_FAULT);
    EXPECT_EQ(f.alarm, 0x2310);
    m.actual[0] = m.actual[1] = -1; // no position feedback: NaN, block = status + alarm
    const seat_modbus::Block b2 = seat_modbus::feedback_block(m);
    EXPECT_EQ(b2.start, 2);
    EXPECT_EQ(b2.count, 2);
    f = seat_modbus::decode_feedback(m, b2, regs + 2);
    EXPECT_TRUE(std::isnan(f.pitch));
    EXPECT_EQ(f.alarm, 0x2310);
}

TEST(SeatAxes, LimitsBeyondSixtyDegreesAreAConfigError) {
    toml::table ok = toml::parse("pitch = {min = -60, max = 45, max_rate = 30}");
    auto axes = seat::parse_axes(ok, "<test>");
    EXPECT_EQ(axes[0].name, "pitch");
    EXPECT_EQ(axes[0].unit, "deg");
    EXPECT_DOUBLE_EQ(axes[0].min, -60);
    EXPECT_DOUBLE_EQ(axes[0].max_rate, 30);
    EXPECT_EQ(axes[1].name, "roll");
    toml::table wide = toml::parse("roll = {min = -61, max = 30}");
    EXPECT_THROW(seat::parse_axes(wide, "<test>"), ConfigError);
    toml::table typo = toml::parse("roll = {mx = 30}");
    EXPECT_THROW(seat::parse_axes(typo, "<test>"), ConfigError);
}

TEST(SeatSetpoint, CommandsMoveHoldAndReturn) {
    std::array<AxisSpec, 2> axes{AxisSpec{"pitch", "deg", -30, 30, 40, 0}, AxisSpec{"roll", "deg", -20, 20, 40, 2}};
    seat::Setpoint sp(axes);
    EXPECT_DOUBLE_EQ(sp.roll(), 2); // starts at neutral
    DeviceCommand c;
    c.op = DeviceCommand::SetTarget, c.axis_count = 2, c.seq = 7, c.target[0] = 10, c.target[1] = -50;
    sp.apply(c, NAN, NAN);
    sp.tick(0.01);
    EXPECT_DOUBLE_EQ(sp.pitch(), 10);
    EXPECT_DOUBLE_EQ(sp.roll(), -20); // the last guard clamps
    EXPECT_NEAR(sp.rate(0), 1000, 1e-9);
    c.op = DeviceCommand::Stop, c.seq = 8;
    sp.apply(c, 4, NAN); // hold where it is measured; no measurement: hold the setpoint
    EXPECT_DOUBLE_EQ(sp.pitch(), 4);
    EXPECT_DOUBLE_EQ(sp.roll(), -20);
    fovea_seat_state s = seat::blank_state(1);
    sp.fill(s);
    EXPECT_EQ(s.command_seq, 8u);
    EXPECT_FALSE(s.flags & FOVEA_SEAT_CONTROLLED);
    c.op = DeviceCommand::Neutral, c.seq = 9;
    sp.apply(c, NAN, NAN);
    EXPECT_DOUBLE_EQ(sp.pitch(), 0);
    EXPECT_DOUBLE_EQ(sp.roll(), 2);
}

// ---- CANopen / CiA 402 ----

namespace co = fovea::seat_canopen;

TEST(SeatCanopenCodec, ExpeditedSdoBytesAreCia301s) {
    auto f = co::sdo_download(5, 0x6060, 0, 8, 1);
    EXPECT_EQ(f.id, 0x605u);
    EXPECT_EQ(f.len, 8);
    EXPECT_EQ(f.data[0], 0x2F);
    EXPECT_EQ(f.data[1], 0x60);
    EXPECT_EQ(f.data[2], 0x60);
    EXPECT_EQ(f.data[3], 0x00);
    EXPECT_EQ(f.data[4], 0x08);
    EXPECT_EQ(co::sdo_download(5, 0x1017, 0, 100, 2).data[0], 0x2B);
    auto w = co::sdo_download(5, 0x1016, 1, 0x007F012C, 4);
    EXPECT_EQ(w.data[0], 0x23);
    EXPECT_EQ(w.data[4], 0x2C);
    EXPECT_EQ(w.data[7], 0x00);
    EXPECT_EQ(w.data[6], 0x7F);
    EXPECT_EQ(co::sdo_upload(5, 0x6041, 0).data[0], 0x40);
    EXPECT_EQ(co::sdo_download_ack(5, 0x6060, 0).data[0], 0x60);
    EXPECT_EQ(co::sdo_upload_reply(5, 0x6041, 0, 0x0237, 2).data[0], 0x4B);
    auto r = co::parse_sdo(co::sdo_upload_reply(5, 0x6064, 0, uint32_t(-1234), 4));
    ASSERT_TRUE(r);
    EXPECT_EQ(r->kind, co::Sdo::UploadReply);
    EXPECT_EQ(r->node, 5);
    EXPECT_EQ(r->index, 0x6064);
    EXPECT_EQ(int32_t(r->value), -1234);
    auto a = co::parse_sdo(co::sdo_abort(5, 0x6060, 0, 0x06090030, true));
    ASSERT_TRUE(a);
    EXPECT_EQ(a->kind, co::Sdo::Abort);
    EXPECT_EQ(a->value, 0x06090030u);
    co::CanFrame seg = co::sdo_upload_reply(5, 0x1008, 0, 0, 4);
    seg.data[0] = 0x41; // segmented upload initiate: not the seat's
    EXPECT_FALSE(co::parse_sdo(seg));
    co::CanFrame shortf = co::sdo_upload(5, 0x6041, 0);
    shortf.len = 4;
    EXPECT_FALSE(co::parse_sdo(shortf));
}

// fuzz_seat_canopen: an upload request with size bits and a download
// acknowledge carried their reserved bytes out as a value (a drive's ack to
// a read would have given the host a position from reserved bytes).
TEST(SeatCanopenCodec, RequestsAndAcknowledgesWithoutDataParseToNoValue) {
    co::CanFrame up = co::sdo_upload(5, 0x6041, 0);
    up.data[0] = 0x4F; // ccs 2 with the size bits of a 1-byte upload reply
    for (int i = 4; i < 8; ++i) up.data[i] = 0xFF;
    auto u = co::parse_sdo(up);
    ASSERT_TRUE(u);
    EXPECT_EQ(u->kind, co::Sdo::Upload);
    EXPECT_EQ(u->size, 0);
    EXPECT_EQ(u->value, 0u);
    co::CanFrame ack = co::sdo_download_ack(5, 0x6064, 0);
    for (int i = 4; i < 8; ++i) ack.data[i] = uint8_t(0x12 * i);
    auto a = co::parse_sdo(ack);
    ASSERT_TRUE(a);
    EXPECT_EQ(a->kind, co::Sdo::DownloadAck);
    EXPECT_EQ(a->value, 0u);
    EXPECT_EQ(a->size, 0);
}

TEST(SeatCanopenCodec, NmtHeartbeatEmcyAndPdos) {
    auto n = co::nmt(co::kNmtStart, 3);
    EXPECT_EQ(n.id, 0u);
    EXPECT_EQ(n.len, 2);
    EXPECT_EQ(n.data[0], 0x01);
    EXPECT_EQ(n.data[1], 3);
    auto hb = co::parse_heartbeat(co::heartbeat(3, co::kOperational));
    ASSERT_TRUE(hb);
    EXPECT_EQ(hb->node, 3);
    EXPECT_EQ(hb->state, co::kOperational);
    co::CanFrame bad = co::heartbeat(3, co::kOperational);
    bad.data[0] = 0x33;
    EXPECT_FALSE(co::parse_heartbeat(bad));
    auto e = co::parse_emcy(co::emcy(2, 0x8130, 0x11));
    ASSERT_TRUE(e);
    EXPECT_EQ(e->node, 2);
    EXPECT_EQ(e->code, 0x8130);
    EXPECT_FALSE(co::parse_emcy(co::sync())); // 0x080 itself is SYNC, not node 0's EMCY
    auto p = co::rpdo1(2, {0x000F, -45000});
    EXPECT_EQ(p.id, 0x202u);
    EXPECT_EQ(p.len, 6);
    auto pp = co::parse_rpdo1(p, 2);
    ASSERT_TRUE(pp);
    EXPECT_EQ(pp->controlword, 0x000F);
    EXPECT_EQ(pp->target, -45000);
    EXPECT_FALSE(co::parse_rpdo1(p, 1));
    auto t = co::tpdo1(1, {0x0237, 123456});
    EXPECT_EQ(t.id, 0x181u);
    t.len = 3;
    EXPECT_FALSE(co::parse_tpdo1(t, 1)); // wrong length: rejected, not misread
}

TEST(SeatCanopenCodec, StatuswordDecodeFollowsTheCia402Table) {
    EXPECT_EQ(co::decode_statusword(0x0000), co::State402::NotReady);
    EXPECT_EQ(co::decode_statusword(0x0040), co::State402::SwitchOnDisabled);
    EXPECT_EQ(co::decode_statusword(0x0060), co::State402::SwitchOnDisabled); // q ignored
    EXPECT_EQ(co::decode_statusword(0x0021), co::State402::ReadyToSwitchOn);
    EXPECT_EQ(co::decode_statusword(0x0023), co::State402::SwitchedOn);
    EXPECT_EQ(co::decode_statusword(0x0027), co::State402::OperationEnabled);
    EXPECT_EQ(co::decode_statusword(0x8637), co::State402::OperationEnabled); // other bits do not matter
    EXPECT_EQ(co::decode_statusword(0x0007), co::State402::QuickStopActive);
    EXPECT_EQ(co::decode_statusword(0x000F), co::State402::FaultReactionActive);
    EXPECT_EQ(co::decode_statusword(0x0008), co::State402::Fault);
    EXPECT_EQ(co::decode_statusword(0x0028), co::State402::Fault);
    for (auto s : {co::State402::SwitchOnDisabled, co::State402::ReadyToSwitchOn, co::State402::SwitchedOn,
                   co::State402::OperationEnabled, co::State402::QuickStopActive, co::State402::Fault})
        EXPECT_EQ(co::decode_statusword(co::statusword_bits(s)), s);
}

TEST(SeatCanopenCodec, TheControlwordWalkReachesOperationEnabledFromAnyState) {
    for (auto start : {co::State402::SwitchOnDisabled, co::State402::ReadyToSwitchOn, co::State402::SwitchedOn,
                       co::State402::QuickStopActive, co::State402::Fault}) {
        co::State402 s = start;
        bool reset = false;
        std::vector<uint16_t> words;
        for (int i = 0; i < 8 && s != co::State402::OperationEnabled; ++i) {
            const uint16_t cw = co::controlword_toward_enabled(s, reset);
            reset = cw == co::kCwFaultReset;
            words.push_back(cw);
            s = co::next_state(s, cw);
        }
        EXPECT_EQ(s, co::State402::OperationEnabled) << co::state_name(start);
        if (start == co::State402::SwitchOnDisabled) {
            EXPECT_EQ(words, (std::vector<uint16_t>{0x0006, 0x0007, 0x000F}));
        }
        if (start == co::State402::Fault) {
            EXPECT_EQ(words.front(), 0x0080);
        }
    }
    EXPECT_EQ(co::next_state(co::State402::OperationEnabled, co::kCwQuickStop), co::State402::QuickStopActive);
    EXPECT_EQ(co::next_state(co::State402::OperationEnabled, co::kCwShutdown), co::State402::ReadyToSwitchOn);
    EXPECT_EQ(co::next_state(co::State402::Fault, co::kCwEnableOperation), co::State402::Fault); // only bit 7 leaves it
}

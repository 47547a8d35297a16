// Records → channels → records is the identity on every field a layout names
// (the recorder's and the replay's contract), and the layouts cover each record.
#include "sessions/channels/record_channels.h"

#include "fovea_protocol.h"
#include "fovea_seat.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace s = fovea::sessions;

namespace {

// Bytes a layout's channels cover, per byte of the record.
std::vector<bool> covered(const s::RecordLayout &l)
{
    std::vector<bool> c(l.record_size, false);
    for (const auto &ch : l.channels) {
        size_t n = 0;
        switch (ch.field) {
        case s::Field::u8: n = 1; break;
        case s::Field::u16: n = 2; break;
        case s::Field::u32: case s::Field::f32: n = 4; break;
        case s::Field::u64: case s::Field::i64: n = 8; break;
        case s::Field::text: n = ch.size; break;
        }
        for (size_t i = 0; i < n; ++i) {
            EXPECT_FALSE(c[ch.offset + i]) << ch.label << " overlaps another channel";
            c[ch.offset + i] = true;
        }
    }
    return c;
}

TEST(RecordChannels, EveryRecordTypeRoundTrips)
{
    std::mt19937_64 rng(7);
    for (uint32_t type : std::initializer_list<uint32_t>{FOVEA_REC_GAZE, FOVEA_REC_GAZE_FILTERED, FOVEA_REC_GAZE_3D, FOVEA_REC_HEAD_POSE,
                          FOVEA_REC_EVENT, FOVEA_REC_METRICS, FOVEA_REC_DEVICE_STATUS, FOVEA_REC_GAZE_PREDICTION,
                          FOVEA_REC_SEAT_STATE}) {
        const s::RecordLayout *l = s::layout_for(type);
        ASSERT_NE(l, nullptr) << type;
        const auto cov = covered(*l);
        std::vector<uint8_t> rec(l->record_size), back(l->record_size);
        for (auto &b : rec) b = uint8_t(rng());
        for (const auto &ch : l->channels) {
            uint8_t *p = rec.data() + ch.offset;
            if (ch.field == s::Field::f32) { // a finite float (random bits may be a NaN with any payload)
                const float f = float(int(rng() % 20000) - 10000) / 7.0f;
                std::memcpy(p, &f, 4);
            } else if (ch.field == s::Field::u64 || ch.field == s::Field::i64) { // below 2^53
                const uint64_t v = rng() >> 11;
                std::memcpy(p, &v, 8);
            } else if (ch.field == s::Field::text) {
                std::memset(p, 0, ch.size);
                std::memcpy(p, "eye-1 ok", 8);
            }
        }
        if (l->text) {
            std::vector<std::string> v(l->channels.size());
            s::to_strings(*l, rec.data(), v.data());
            s::from_strings(*l, v, back.data());
        } else {
            std::vector<double> v(l->channels.size());
            s::to_values(*l, rec.data(), v.data());
            s::from_values(*l, v, back.data());
        }
        for (size_t i = 0; i < rec.size(); ++i)
            if (cov[i]) {
                EXPECT_EQ(rec[i], back[i]) << "record type " << type << " byte " << i;
            }
        fovea_record_header h;
        std::memcpy(&h, back.data(), sizeof h);
        EXPECT_EQ(h.type, type);
        EXPECT_EQ(h.size, l->record_size);
    }
}

TEST(RecordChannels, TimeNoneAndNanSurvive)
{
    const s::RecordLayout *l = s::layout_for(FOVEA_REC_GAZE);
    fovea_gaze_sample g{};
    g.h.t_device_ns = FOVEA_TIME_NONE;
    g.eye[0].x_norm = NAN;
    std::vector<double> v(l->channels.size());
    s::to_values(*l, &g, v.data());
    fovea_gaze_sample back;
    s::from_values(*l, v, &back);
    EXPECT_EQ(back.h.t_device_ns, FOVEA_TIME_NONE);
    EXPECT_TRUE(std::isnan(back.eye[0].x_norm));
}

TEST(RecordChannels, OutOfRangeValuesFromADamagedFileBecomeZero)
{
    const s::RecordLayout *l = s::layout_for(FOVEA_REC_EVENT);
    std::vector<double> v(l->channels.size(), 1e300);
    fovea_event e;
    s::from_values(*l, v, &e);
    EXPECT_EQ(e.h.seq, 0u);
    EXPECT_EQ(e.event_type, 0u);
}

TEST(RecordChannels, UnknownTypeHasNoLayout) { EXPECT_EQ(s::layout_for(999), nullptr); }

} // namespace

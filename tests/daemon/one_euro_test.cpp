// Golden test of the 1€ filter against casiez/OneEuroFilter's groundTruth.csv
// (reference-implementation semantics, tolerance 1e-4 as the reference test.py),
// plus robustness to invalid samples.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "one_euro.h"

namespace {

struct Row { double t, signal, noisy, filtered; };

std::vector<Row> load_golden(const std::string& path) {
    std::vector<Row> rows;
    std::ifstream in(path);
    std::string line;
    std::getline(in, line); // header
    while (std::getline(in, line)) {
        Row r{};
        char c1, c2, c3;
        std::istringstream ss(line);
        if (ss >> r.t >> c1 >> r.signal >> c2 >> r.noisy >> c3 >> r.filtered) rows.push_back(r);
    }
    return rows;
}

const std::string kGolden = std::string(FOVEA_SHARED_DIR) + "/data/oneeuro/groundTruth.csv";

TEST(OneEuro, MatchesReferenceGoldenVector) {
    if (!std::filesystem::exists(kGolden)) GTEST_SKIP() << "golden vector absent: " << kGolden;
    const auto rows = load_golden(kGolden);
    ASSERT_EQ(rows.size(), 1200u) << "unexpected row count in " << kGolden;
    fovea::OneEuro f({1.0, 0.1, 1.0, 120.0});
    double worst = 0;
    for (const Row& r : rows) {
        const double y = f(r.noisy, r.t);
        worst = std::max(worst, std::fabs(y - r.filtered));
        ASSERT_NEAR(y, r.filtered, 1e-4) << "at t=" << r.t;
    }
    // The vector must exercise smoothing: sample-to-sample change of the
    // output is far below that of the noisy input.
    double raw_s2s = 0, filt_s2s = 0;
    fovea::OneEuro g({1.0, 0.1, 1.0, 120.0});
    double prev_raw = rows[0].noisy, prev_f = g(rows[0].noisy, rows[0].t);
    for (size_t i = 1; i < rows.size(); ++i) {
        const double y = g(rows[i].noisy, rows[i].t);
        raw_s2s += std::fabs(rows[i].noisy - prev_raw);
        filt_s2s += std::fabs(y - prev_f);
        prev_raw = rows[i].noisy;
        prev_f = y;
    }
    EXPECT_LT(filt_s2s, 0.3 * raw_s2s);
    RecordProperty("max_abs_diff", std::to_string(worst));
}

TEST(OneEuro, NanResetsAndRecoversInOneSample) {
    fovea::OneEuro f({1.0, 0.1, 1.0, 120.0});
    for (int i = 0; i < 100; ++i) f(1.0, i / 120.0);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(std::isnan(f(nan, 100 / 120.0)));
    EXPECT_FALSE(f.primed());
    // First good sample after the bad one passes through: no memory of NaN.
    EXPECT_EQ(f(5.0, 101 / 120.0), 5.0);
    const double y = f(5.0, 102 / 120.0);
    EXPECT_TRUE(std::isfinite(y));
    EXPECT_DOUBLE_EQ(y, 5.0);
}

TEST(OneEuro, InfTimestampAndDuplicateTimesStayFinite) {
    fovea::OneEuro f({1.0, 0.1, 1.0, 120.0});
    f(0.0, 0.0);
    EXPECT_TRUE(std::isfinite(f(1.0, 0.0)));       // duplicate time keeps the old rate
    EXPECT_TRUE(std::isfinite(f(1.0, -1.0)));      // backward time
    EXPECT_TRUE(std::isinf(f(1.0, INFINITY)) == false);
    EXPECT_TRUE(std::isfinite(f(2.0, 1.0)));
    EXPECT_TRUE(std::isfinite(f(1e300, 1.1)));     // huge value: restart, no overflow to inf
    EXPECT_TRUE(std::isfinite(f(-1e300, 1.2)));
    EXPECT_TRUE(std::isfinite(f(3.0, 1.2 + 1e-310))); // denormal step
}

} // namespace

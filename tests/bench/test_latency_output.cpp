// The latency bench runs end to end and prints the JSON shape the docs
// promise. Its numbers are not checked here: benchmarks are not tests.
#include <gtest/gtest.h>

#include <cstdio>

#include <nlohmann/json.hpp>

#include "daemon_process.h"

TEST(BenchLatency, PrintsEveryPhaseAsJson) {
    const auto [status, out] =
        fovea::test::run_stdout(fovea::test::bin("fovea") + " bench latency --json --seconds 0.5 --rate 1000 --readers 2");
    ASSERT_EQ(status, 0) << out;
    auto j = nlohmann::json::parse(out);
    for (const char* k : {"shm_wait", "shm_spin", "shm_paced", "udp"}) {
        ASSERT_TRUE(j.contains(k)) << k;
        // Each phase measured something. How many of the 500 records a reader
        // sees is the host's business: the spinning reader samples the newest
        // record, and on a loaded 2-core host it gets few time slices.
        EXPECT_GT(j[k]["n"].get<int>(), 0) << k << " saw no samples";
        for (const char* q : {"p50_us", "p90_us", "p99_us"}) EXPECT_TRUE(j[k][q].is_number()) << k << q;
    }
    // The paced reader says how its waits ended; the shares add up to one.
    ASSERT_TRUE(j["shm_paced"].contains("paced")) << j["shm_paced"].dump();
    const auto& pw = j["shm_paced"]["paced"];
    EXPECT_NEAR(pw["caught"].get<double>() + pw["overslept"].get<double>() + pw["ready"].get<double>() +
                    pw["futex"].get<double>(),
                1.0, 1e-9);
    for (const char* k : {"shm_wait", "shm_spin", "shm_paced"}) EXPECT_TRUE(j[k]["cpu"].is_number()) << k;
    // fovead's own split of the UDP phase: the publisher's wake, and its sendto.
    for (const char* k : {"publisher_wake_ns", "sendto_done_ns"})
        EXPECT_GT(j["udp"][k]["samples"].get<int>(), 0) << k << ": " << j["udp"].dump();
    // The machine's floor for those phases, measured in the same run.
    for (const char* k : {"futex_wake", "cache_line", "udp_loopback", "timer"}) {
        ASSERT_TRUE(j["floor"].contains(k)) << j["floor"].dump();
        EXPECT_GT(j["floor"][k]["n"].get<int>(), 0) << k;
        EXPECT_TRUE(j["floor"][k]["p99_us"].is_number()) << k;
    }
    EXPECT_EQ(j["meta"]["keep_awake"], "off");
    // Each target judged against this run's figure, with the floor beside it.
    for (const char* k : {"shm_spin", "shm_wait", "udp"}) {
        const auto& t = j["targets"][k];
        ASSERT_TRUE(t.contains("met")) << k << ": " << j["targets"].dump();
        EXPECT_EQ(t["value_us"], j[k][t["stat"].get<std::string>()]) << k;
        EXPECT_EQ(t["met"].get<bool>(), t["value_us"].get<double>() <= t["limit_us"].get<double>()) << k;
        EXPECT_TRUE(t["floor_us"].is_number()) << k;
    }
    ASSERT_TRUE(j.contains("lsl")); // a result, or the reason it was skipped
    EXPECT_TRUE(j["lsl"].contains("p50_us") || j["lsl"].contains("skipped")) << j["lsl"].dump();
    ASSERT_EQ(j["readers"].size(), 1u);
    EXPECT_EQ(j["readers"][0]["readers"], 2);
    EXPECT_GT(j["readers"][0]["writer_ns"]["samples"].get<int>(), 100);
}

// Radiosity solver against closed forms: a closed furnace (every wall emits
// E with reflectance rho) has B = E / (1 - rho) everywhere, so irradiance
// (B - E) / rho = E / (1 - rho); an occluder casts a shadow; the cache keys
// on the inputs and gives back exactly what was solved.
#include "radiosity.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

using namespace fovea::render;

namespace {

RadScene furnace(float rho, float e) {
    MeshBuilder b;
    b.inward_box({0, 0, 0}, {2, 2, 2}, 0, 0, 0);
    RadScene s;
    s.quads = b.quads();
    s.reflectance = {glm::vec3(rho)};
    s.emission = {glm::vec3(e)};
    return s;
}

} // namespace

TEST(Radiosity, ClosedFurnaceReachesTheAnalyticSolution) {
    const RadScene s = furnace(0.5f, 1.0f);
    RadSettings st;
    st.patch_m = 0.25f;
    const RadSolution sol = solve_radiosity(s, st);
    ASSERT_EQ(sol.patches, 6 * 64);
    double mean = 0, worst = 0;
    for (const auto& e : sol.irradiance) {
        mean += e.r;
        worst = std::max(worst, std::abs(e.r - 2.0));
    }
    mean /= sol.irradiance.size();
    EXPECT_NEAR(mean, 2.0, 0.1) << "energy balance: E / (1 - rho) = 2";
    EXPECT_LT(worst, 0.35) << "point-to-disk form factors err most in the corners";
    EXPECT_GT(sol.shots, 10);
}

TEST(Radiosity, OccluderCastsAShadow) {
    // A 1 m emitter 2 m above a black-ish floor, a box in between on one side.
    MeshBuilder b;
    b.quad({-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {2, 0, -2}, {0, 1, 0}, 0);       // floor
    b.quad({-0.5f, 2, -0.5f}, {0.5f, 2, -0.5f}, {0.5f, 2, 0.5f}, {-0.5f, 2, 0.5f}, {0, -1, 0}, 1); // emitter
    b.box({0.8f, 0.9f, -0.3f}, {1.6f, 1.0f, 0.3f}, 2);
    RadScene s;
    s.quads = b.quads();
    s.occluders = b.occluders();
    s.reflectance = {glm::vec3(0.2f), glm::vec3(0.0f), glm::vec3(0.2f)};
    s.emission = {glm::vec3(0), glm::vec3(10), glm::vec3(0)};
    RadSettings st;
    st.patch_m = 0.25f;
    const RadSolution sol = solve_radiosity(s, st);
    // Floor patches (quad 0, 16 x 16): under the emitter, and under the box.
    auto floor_at = [&](float x, float z) {
        const int i = static_cast<int>((z + 2) / 0.25f), j = static_cast<int>((x + 2) / 0.25f); // a->b runs along z
        return sol.irradiance[static_cast<size_t>(j) * 16 + i].r;
    };
    const float lit = floor_at(0.1f, 0.1f), shadow = floor_at(1.9f, 0.1f), open = floor_at(0.1f, 1.9f);
    // Directly below: F = A / (pi h^2 + A) for a coaxial disk of area A (exact), A = 1, h = 2.
    EXPECT_NEAR(lit, 10.0 / (3.14159265 * 4 + 1), 0.15);
    EXPECT_LT(shadow, 0.5f * open) << "the box must shadow the floor behind it";
}

TEST(Radiosity, CacheKeysOnInputsAndReturnsTheSolution) {
    const std::string dir = (std::filesystem::temp_directory_path() / ("fovea_rad_" + std::to_string(getpid()))).string();
    const RadScene s = furnace(0.5f, 1.0f);
    RadSettings st;
    st.patch_m = 0.5f;
    const RadSolution a = cached_radiosity(s, st, dir);
    EXPECT_FALSE(a.cache_hit);
    ASSERT_FALSE(a.cache_file.empty());
    const RadSolution b = cached_radiosity(s, st, dir);
    EXPECT_TRUE(b.cache_hit);
    ASSERT_EQ(a.irradiance.size(), b.irradiance.size());
    for (size_t i = 0; i < a.irradiance.size(); ++i) EXPECT_EQ(a.irradiance[i], b.irradiance[i]);
    // Any input change is a new key: reflectance, geometry, settings.
    RadScene s2 = s;
    s2.reflectance[0] = glm::vec3(0.6f);
    EXPECT_NE(radiosity_hash(s2, st), radiosity_hash(s, st));
    EXPECT_FALSE(cached_radiosity(s2, st, dir).cache_hit);
    RadScene s3 = s;
    s3.quads[0].a.x += 0.01f;
    EXPECT_NE(radiosity_hash(s3, st), radiosity_hash(s, st));
    RadSettings st2 = st;
    st2.patch_m = 0.4f;
    EXPECT_NE(radiosity_hash(s, st2), radiosity_hash(s, st));
    // A corrupt cache file is ignored and rewritten.
    { std::ofstream(a.cache_file, std::ios::binary | std::ios::trunc) << "garbage"; }
    const RadSolution c = cached_radiosity(s, st, dir);
    EXPECT_FALSE(c.cache_hit);
    EXPECT_EQ(c.irradiance, a.irradiance);
    std::filesystem::remove_all(dir);
}

// DEM format and the geodetic -> local ENU placement on the body's ellipsoid.
#include "dem.h"
#include "terrain_mesh.h"

#include <GeographicLib/Geodesic.hpp>
#include <gtest/gtest.h>

#include <cmath>

using namespace fovea::render;

namespace {

std::string small_dem_text() {
    std::string t = "fovea-dem 1\nbody mars\norigin 19.0 326.0\nspacing 0.001 0.001\nsize 17 17\n";
    for (int i = 0; i < 17 * 17; ++i) t += std::to_string(i % 7) + (i % 17 == 16 ? "\n" : " ");
    return t;
}

std::string error_of(const std::string& text) {
    try {
        parse_dem(text, "t.dem");
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "no error";
}

} // namespace

TEST(Dem, ParsesAndRoundTrips) {
    const Dem d = parse_dem(small_dem_text(), "t.dem");
    EXPECT_EQ(d.rows, 17);
    EXPECT_EQ(d.body.name, "mars");
    EXPECT_NEAR(d.body.a_m, 3396190.0, 1e-6);
    EXPECT_FLOAT_EQ(d.at(0, 3), 3.0f);
    const Dem r = parse_dem(format_dem(d), "round");
    EXPECT_EQ(r.height_m, d.height_m);
    EXPECT_DOUBLE_EQ(r.dlat_deg, d.dlat_deg);
}

TEST(Dem, RejectsBadFilesWithLine) {
    EXPECT_EQ(error_of("fovea-dem 2\n"), "t.dem:1: unsupported fovea-dem version (expected 1)");
    EXPECT_EQ(error_of("fovea-dem 1\nbody pluto\n"), "t.dem:2: unknown body 'pluto' (mars, earth, moon)");
    EXPECT_EQ(error_of("fovea-dem 1\nbody mars\norigin 0 0\nspacing 0 1\n"), "t.dem:4: spacing must be in (0, 10) degrees");
    EXPECT_EQ(error_of("fovea-dem 1\nbody mars\norigin 0 0\nspacing 1 1\nsize 99999 2\n"),
              "t.dem:5: size must be two integers in 2..4097");
    EXPECT_EQ(error_of("fovea-dem 1\nbody mars\norigin 0 0\nspacing 1 1\nsize 2 2\n1 2 3\n"),
              "t.dem:6: unexpected end of file, expected height");
    EXPECT_EQ(error_of("fovea-dem 1\nbody mars\norigin 0 0\nspacing 1 1\nsize 2 2\n1 2 3 4 5\n"),
              "t.dem:6: more heights than rows*cols");
    EXPECT_EQ(error_of("fovea-dem 1\nbody mars\norigin 0 0\nspacing 1 1\nsize 2 2\n1 2 1e9 4\n"),
              "t.dem:6: height beyond +-100 km");
}

TEST(Dem, TerrainIsLocalEnuOnTheMarsEllipsoid) {
    const Dem d = synthetic_mars_tile(65);
    const TerrainMesh m = build_terrain_mesh(d, 16);
    // Tile centre is the ENU origin (up = its height).
    const glm::vec3 c = m.p(0, 32, 32);
    EXPECT_NEAR(c.x, 0.0, 1e-3);
    EXPECT_NEAR(c.z, 0.0, 1e-3);
    EXPECT_NEAR(c.y, d.at(32, 32), 1e-2);
    // East-west neighbour distance equals the geodesic on the Mars ellipsoid.
    const GeographicLib::Geodesic mars(d.body.a_m, d.body.flattening);
    double s12 = 0;
    mars.Inverse(d.lat(32), d.lon(32), d.lat(32), d.lon(33), s12);
    const glm::vec3 e = m.p(0, 33, 32) - c;
    EXPECT_NEAR(std::hypot(e.x, e.z), s12, 0.01);
    EXPECT_NEAR(s12, 10.0, 0.05); // the synthetic tile's nominal spacing
    // North is -z.
    EXPECT_LT(m.p(0, 32, 33).z, c.z);
    EXPECT_THROW(build_terrain_mesh(synthetic_mars_tile(65), 48), std::runtime_error);
}

TEST(Dem, CoarseLevelsAverageAndErrorsGrow) {
    const TerrainMesh m = build_terrain_mesh(synthetic_mars_tile(129), 16);
    EXPECT_EQ(m.levels, 5); // 16, 8, 4, 2, 1 quads per block side
    EXPECT_EQ(m.level_error_m[0], 0.0f);
    for (int L = 1; L < m.levels; ++L) EXPECT_GT(m.level_error_m[L], 0.0f);
    // Level 1 height at an interior node = [1 2 1]/4 x [1 2 1]/4 average of level 0.
    float h = 0;
    const float w[3] = {1, 2, 1};
    for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) h += w[di + 1] * w[dj + 1] * m.p(0, 20 + di, 20 + dj).y;
    EXPECT_NEAR(m.p(1, 10, 10).y, h / 16, 1e-3);
    // Morph target of an odd vertex lies on the coarser edge (midpoint).
    const auto& v = m.vertices[0][static_cast<size_t>(20) * (m.n(0) + 1) + 21];
    EXPECT_NEAR(glm::length(v.morph - (m.p(1, 10, 10) + m.p(1, 11, 10)) * 0.5f), 0.0, 1e-3);
}

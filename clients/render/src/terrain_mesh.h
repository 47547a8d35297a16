// CPU side of the terrain (seed 001): a quad mesh in fixed-size sub-blocks
// with a pyramid of resolution levels. Level L+1 keeps every other vertex of
// level L in each direction; its heights are averages ([1 2 1]/4 in both
// directions) of level L. Every level-L vertex also stores its morph target:
// the level-L+1 surface at the same grid point, so a vertex blended fully
// towards it lies exactly on the coarser mesh (no popping, no cracks).
#pragma once

#include "dem.h"

#include <glm/glm.hpp>

#include <array>
#include <vector>

namespace fovea::render {

struct TerrainVertex {
    glm::vec3 pos, morph;       // level-L position and its level-(L+1) target
    glm::vec3 normal, morph_normal;
    glm::vec2 ij;               // grid indices in level-0 units
};

struct TerrainMesh {
    int n0 = 0;         // quads per side at level 0
    int block = 32;     // quads per block side at level 0
    int levels = 0;     // number of levels (block quads 32, 16, ..., 1)
    int blocks_per_side = 0;
    std::vector<std::vector<glm::vec3>> pos;            // per level, (n_L+1)^2, row-major in j
    std::vector<std::vector<TerrainVertex>> vertices;   // per level
    std::vector<float> level_error_m;                   // max deviation from level 0, per level
    std::vector<std::vector<float>> block_error_m;      // same per block: [block][level]
    std::vector<std::array<glm::vec3, 2>> block_bounds; // AABB over all levels, per block

    int n(int level) const { return n0 >> level; }
    const glm::vec3& p(int level, int i, int j) const {
        return pos[level][static_cast<size_t>(j) * (n(level) + 1) + i];
    }
    // Surface of `level` at fractional grid point (u, v) in that level's
    // units, triangulated with the (i,j)-(i+1,j+1) diagonal like the GPU mesh.
    glm::vec3 surface(int level, double u, double v) const;
    int block_index(int bx, int by) const { return by * blocks_per_side + bx; }
};

// DEM -> local east-north-up on the DEM's ellipsoid (GeographicLib
// LocalCartesian centred on the tile), then GL world (x east, y up, z south).
// (rows-1) and (cols-1) must be equal multiples of `block`; throws otherwise.
TerrainMesh build_terrain_mesh(const Dem& dem, int block = 16);

} // namespace fovea::render

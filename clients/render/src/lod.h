// Level-of-detail selection for the block terrain (seed 001), pure CPU so it
// can be tested and mirrored exactly by the vertex shader.
//
// Screen-space error of level L at distance d: rho = eps_L * K / d with
// K = H / (2 tan(fovy/2)). The level is acceptable where rho <= tau, i.e.
// d_eff >= R_L = eps_L * K / tau0 with d_eff = d * g(e): the gaze term g
// relaxes the tolerance with eccentricity e from the gaze ray.
// g(e) = 1 inside the fovea (Reddy's M(e) is flat to 5.79 deg), beyond it the
// minimum angle of resolution grows linearly, w(e) = m*e + w0 (m = 0.0275,
// w0 = 1/48 deg, Guenter et al. 2012), g = w(e)/w(e_fovea), capped at
// 2^max_gaze_levels: peripheral vision is motion sensitive, so gaze may only
// remove the finest levels (seed 001), never the coarse shape.
// eps_L is measured per block (max deviation of level L from level 0 over
// the block's level-0 nodes), so smooth plains coarsen early and crater rims
// stay fine. Continuous level lambda(d_eff) is piecewise linear between the
// R_L; a block renders at floor(min lambda over its bounds) and each vertex
// morphs towards the next level by clamp(lambda - L, 0, 1). A vertex shared
// by several blocks uses the elementwise max of their R (so all of them
// compute the same morph, and never a coarser one than their own bound).
// Neighbouring blocks differ by at most one level; shared edges are forced to
// the coarser block's surface (k = 1 on the finer side, 0 on the coarser).
#pragma once

#include "scene.h"
#include "terrain_mesh.h"

#include <array>
#include <vector>

namespace fovea::render {

enum class LodMode { Full, Distance, Gaze };

struct AcuityModel {
    double fovea_deg = 5.0;
    double mar_slope = 0.0275;   // deg of MAR per deg of eccentricity
    double mar0_deg = 1.0 / 48.0;
    int max_gaze_levels = 2;
    double gain(double ecc_deg) const;
};

struct LodParams {
    LodMode mode = LodMode::Gaze;
    double tolerance_px = 1.0;
    bool strict = false; // also bound the error of strips forced onto a coarser neighbour
    AcuityModel acuity;
};

constexpr int kMaxLevels = 8;
using Ranges = std::array<float, kMaxLevels>; // R[0] = 0, strictly increasing up to `levels`

Ranges make_ranges(const std::vector<float>& level_error_m, double k_px, double tolerance_px);
double lod_lambda(const Ranges& R, int levels, double d_eff);

struct BlockLod {
    int level = 0;
    bool visible = true;
    Ranges R{};                                      // this block's own ranges
    std::array<int, 4> edge_force{-1, -1, -1, -1};   // W, E, S, N: -1 none, 0 or 1 = forced k
    std::array<int, 4> corner_force{-1, -1, -1, -1}; // SW, SE, NW, NE
};

struct LodSelection {
    LodMode mode = LodMode::Gaze;
    int levels = 0;
    std::vector<BlockLod> blocks;
    glm::vec3 eye{0}, gaze_dir{0, 0, -1};
    AcuityModel acuity;
    long triangles = 0;   // of visible blocks, skirts included
    int visible_blocks = 0;
    double k_px = 0;
    double spacing_m = 0; // level-0 grid spacing
};

LodSelection select_lod(const TerrainMesh& mesh, const GazeView& view, const LodParams& p);

// Ranges a vertex at level-0 grid indices ij uses (max over the blocks sharing it).
Ranges vertex_ranges(const LodSelection& s, const TerrainMesh& m, glm::vec2 ij);

// Morph factor of a level-`level` vertex at world position `pos` with grid
// indices ij in block `b` (the shader computes the same).
float vertex_morph(const LodSelection& s, const TerrainMesh& m, int block_index, glm::vec3 pos, glm::vec2 ij);

// Position the GPU draws at level-0 grid node (i, j) (for error evaluation and tests).
glm::vec3 rendered_position(const LodSelection& s, const TerrainMesh& m, int i, int j);
// Same, as drawn by block `block_index` (which must contain the node): nodes
// on a shared edge must come out identical from both blocks.
glm::vec3 rendered_position_in_block(const LodSelection& s, const TerrainMesh& m, int block_index, int i, int j);

struct LodError {
    double max_fovea_px = 0, max_periphery_px = 0;
    long nodes_fovea = 0, nodes_periphery = 0;
};
// Max projected screen-space displacement between the drawn surface and
// level 0 at visible level-0 nodes; fovea = within `fovea_deg` of the gaze ray.
LodError evaluate_lod_error(const LodSelection& s, const TerrainMesh& m, const GazeView& view, double fovea_deg);

} // namespace fovea::render

// Progressive-refinement radiosity (Cohen, Chen, Wallace & Greenberg 1988)
// for scenes built from quads: each quad is cut into patches of at most
// `patch_m`; the patch with the most unshot power shoots to every other
// patch (point-to-disk form factors, cos_i cos_j A / (pi r^2 + A), with
// ray-box visibility), until the unshot power is below `stop_fraction` of
// the emitted power or `max_shots` is reached. The rest is distributed as
// Cohen et al.'s ambient term. The result is irradiance per patch, averaged
// onto the patch corners for Gouraud shading.
//
// Run once and cached: the cache file is named by an FNV-1a hash of every
// input (geometry, materials, emitters, settings, solver version).
#pragma once

#include "mesh.h"

#include <cstdint>
#include <string>
#include <vector>

namespace fovea::render {

struct RadScene {
    std::vector<MeshQuad> quads;
    std::vector<std::pair<glm::vec3, glm::vec3>> occluders; // axis-aligned boxes
    std::vector<glm::vec3> reflectance;                     // per material id
    std::vector<glm::vec3> emission;                        // per material id (radiosity, W/m^2 units)
};

struct RadSettings {
    float patch_m = 0.3f;
    int max_shots = 2000;
    double stop_fraction = 0.01;
};

struct RadSolution {
    uint64_t hash = 0;
    std::vector<int> nu, nv;            // patches per quad along a->b and a->d
    std::vector<glm::vec3> irradiance;  // per patch, quads in order, row-major (v, u)
    int patches = 0, shots = 0;
    double unshot_fraction = 0;          // left when the shooting stopped (given to the ambient term)
    double ms = 0;                       // solve time (0 on a cache hit)
    bool cache_hit = false;
    std::string cache_file;
};

uint64_t radiosity_hash(const RadScene& s, const RadSettings& st);
RadSolution solve_radiosity(const RadScene& s, const RadSettings& st);
// Loads the solution from cache_dir when one with the same hash exists,
// else solves and stores it (a cache that cannot be written is skipped).
RadSolution cached_radiosity(const RadScene& s, const RadSettings& st, const std::string& cache_dir);
// Default cache folder: $XDG_CACHE_HOME/fovea-view, else $HOME/.cache/fovea-view, else /tmp/fovea-view-cache.
std::string default_cache_dir();
// The quads as Gouraud triangles carrying the irradiance at their corners.
std::vector<MeshVertex> radiosity_mesh(const RadScene& s, const RadSolution& sol);

} // namespace fovea::render

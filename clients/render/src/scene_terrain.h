// `terrain`: a geodetic DEM tile (synthetic Mars by default) placed in local
// east-north-up through GeographicLib, drawn as sub-blocks with per-block
// level of detail and per-vertex geomorphing (see lod.h). Frustum-culled.
// Shared edges are geometrically watertight (forced morph), but a finer
// block's edge vertices lie on the coarser block's edge: T-junctions, which
// rasterise with occasional one-pixel dropouts. Each block therefore carries
// a short skirt (edge vertices dropped by half a grid spacing) that fills them.
#pragma once

#include "gl_util.h"
#include "lod.h"
#include "scene.h"
#include "terrain_mesh.h"

#include <vector>

namespace fovea::render {

class TerrainScene final : public Scene {
public:
    TerrainScene(const Dem& dem, const LodParams& lod);
    std::string name() const override { return "terrain"; }
    Camera camera_at(double t_s, float aspect) const override;
    void prepare(const GazeView& view) override;
    void draw(const glm::mat4& view, const glm::mat4& proj, const glm::vec3& eye) override;
    glm::vec3 clear_colour() const override { return {0.80f, 0.66f, 0.52f}; }

    void set_lod(const LodParams& p) { lod_ = p; }
    void set_wireframe(bool on) { wireframe_ = on; }
    const LodSelection& selection() const { return sel_; }
    const TerrainMesh& mesh() const { return mesh_; }
    // Ground height (level 0) below world x/z, for camera paths.
    float ground_height(float x, float z) const;
    // Triangles per drawn block at `level`, skirt included.
    long triangles_per_block(int level) const;

private:
    TerrainMesh mesh_;
    LodParams lod_;
    LodSelection sel_;
    bool wireframe_ = false;
    struct LevelGpu {
        VertexArray vao;
        Buffer vbo, ebo;
        std::vector<size_t> block_offset; // byte offset of each block's indices (surface, then skirt)
        int block_indices = 0;
    };
    std::vector<LevelGpu> gpu_;
    Program prog_;
    float h_lo_ = 0, h_hi_ = 1; // level-0 height range, world y
};

} // namespace fovea::render

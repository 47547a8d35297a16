// `room`: a procedural interior with objects at many depths: a pole and a box
// close to the camera in front of in-focus surfaces (the depth-discontinuity
// case of seed 000 Fig. 4), a table, a bookshelf along the left wall, pillars
// and a high-contrast painting on the back wall. Procedural textures, one
// point light plus ambient, or (default) a baked radiosity solution of a
// ceiling light panel, with environment-mapped glints on glossy materials.
#pragma once

#include "mesh.h"
#include "radiosity.h"
#include "scene.h"

#include <memory>

namespace fovea::render {

struct RoomOptions {
    bool radiosity = true;  // baked radiosity (else point light + ambient)
    bool glints = true;     // environment-mapped highlights on glossy materials
    std::string cache_dir;  // radiosity cache; empty: default_cache_dir()
};

class RoomScene final : public Scene {
public:
    explicit RoomScene(const RoomOptions& o = {});
    ~RoomScene() override;
    RoomScene(const RoomScene&) = delete;
    RoomScene& operator=(const RoomScene&) = delete;
    std::string name() const override { return "room"; }
    Camera camera_at(double t_s, float aspect) const override;
    void draw(const glm::mat4& view, const glm::mat4& proj, const glm::vec3& eye) override;
    glm::vec3 clear_colour() const override { return {0, 0, 0}; }
    int triangles() const { return mesh_->triangles(); }
    void set_self_view(const SelfView* v) override { self_view_ = v; }
    const RadSolution& radiosity() const { return rad_; }
    double environment_ms() const { return env_ms_; }

private:
    void bake_environment();
    RoomOptions opt_;
    std::unique_ptr<StaticMesh> mesh_;
    Program prog_, billboard_;
    VertexArray billboard_vao_;
    RadSolution rad_;
    GLuint env_ = 0;
    double env_ms_ = 0;
    const SelfView* self_view_ = nullptr;
    GLint u_view_ = -1, u_proj_ = -1, u_eye_ = -1;
};

} // namespace fovea::render

// `room`: a procedural interior with objects at many depths: a pole and a box
// close to the camera in front of in-focus surfaces (the depth-discontinuity
// case of seed 000 Fig. 4), a table, a bookshelf along the left wall, pillars
// and a high-contrast painting on the back wall. Procedural textures, one
// point light plus ambient.
#pragma once

#include "mesh.h"
#include "scene.h"

#include <memory>

namespace fovea::render {

class RoomScene final : public Scene {
public:
    RoomScene();
    std::string name() const override { return "room"; }
    Camera camera_at(double t_s, float aspect) const override;
    void draw(const glm::mat4& view, const glm::mat4& proj, const glm::vec3& eye) override;
    glm::vec3 clear_colour() const override { return {0, 0, 0}; }
    int triangles() const { return mesh_->triangles(); }

private:
    std::unique_ptr<StaticMesh> mesh_;
    Program prog_;
    GLint u_view_ = -1, u_proj_ = -1, u_eye_ = -1;
};

} // namespace fovea::render

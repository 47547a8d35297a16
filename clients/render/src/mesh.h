// Interleaved static triangle mesh: position, normal, material id.
#pragma once

#include "gl_util.h"

#include <glm/glm.hpp>

#include <vector>

namespace fovea::render {

struct MeshVertex {
    glm::vec3 pos;
    glm::vec3 normal;
    float material;
};

class MeshBuilder {
public:
    // Axis-aligned box from min to max corner, outward normals.
    void box(glm::vec3 lo, glm::vec3 hi, float material);
    // Box with inward normals (room shell): each face gets its own material.
    void inward_box(glm::vec3 lo, glm::vec3 hi, float floor_mat, float wall_mat, float ceiling_mat);
    void quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, glm::vec3 n, float material);
    const std::vector<MeshVertex>& vertices() const { return v_; }

private:
    std::vector<MeshVertex> v_;
};

class StaticMesh {
public:
    explicit StaticMesh(const std::vector<MeshVertex>& v);
    void draw() const;
    int triangles() const { return count_ / 3; }

private:
    VertexArray vao_;
    Buffer vbo_;
    int count_ = 0;
};

} // namespace fovea::render

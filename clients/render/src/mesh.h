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
    glm::vec3 irradiance{0.0f}; // baked (radiosity) irradiance; 0 when not baked
};

// A quad as built: corners a, b, c, d (a->b and a->d are its edges).
struct MeshQuad {
    glm::vec3 a, b, c, d, n;
    int material;
};

class MeshBuilder {
public:
    // Axis-aligned box from min to max corner, outward normals.
    // occluder: whether the radiosity solver tests rays against it (small
    // clutter such as books is left out to keep the bake fast).
    void box(glm::vec3 lo, glm::vec3 hi, float material, bool occluder = true);
    // Box with inward normals (room shell): each face gets its own material.
    void inward_box(glm::vec3 lo, glm::vec3 hi, float floor_mat, float wall_mat, float ceiling_mat);
    void quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, glm::vec3 n, float material);
    const std::vector<MeshVertex>& vertices() const { return v_; }
    const std::vector<MeshQuad>& quads() const { return q_; }
    const std::vector<std::pair<glm::vec3, glm::vec3>>& occluders() const { return occ_; }

private:
    std::vector<MeshVertex> v_;
    std::vector<MeshQuad> q_;
    std::vector<std::pair<glm::vec3, glm::vec3>> occ_;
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

#include "mesh.h"

#include <cstddef>

namespace fovea::render {

void MeshBuilder::quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, glm::vec3 n, float m) {
    for (const auto& p : {a, b, c, a, c, d}) v_.push_back({p, n, m});
    q_.push_back({a, b, c, d, n, static_cast<int>(m + 0.5f)});
}

void MeshBuilder::box(glm::vec3 lo, glm::vec3 hi, float m, bool occluder) {
    if (occluder) occ_.emplace_back(lo, hi);
    const glm::vec3 p[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                            {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    quad(p[4], p[5], p[6], p[7], {0, 0, 1}, m);  // +z
    quad(p[1], p[0], p[3], p[2], {0, 0, -1}, m); // -z
    quad(p[5], p[1], p[2], p[6], {1, 0, 0}, m);  // +x
    quad(p[0], p[4], p[7], p[3], {-1, 0, 0}, m); // -x
    quad(p[3], p[7], p[6], p[2], {0, 1, 0}, m);  // +y
    quad(p[0], p[1], p[5], p[4], {0, -1, 0}, m); // -y
}

void MeshBuilder::inward_box(glm::vec3 lo, glm::vec3 hi, float fm, float wm, float cm) {
    const glm::vec3 p[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                            {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    quad(p[0], p[1], p[2], p[3], {0, 0, 1}, wm);  // back wall (z = lo)
    quad(p[5], p[4], p[7], p[6], {0, 0, -1}, wm); // front wall
    quad(p[4], p[0], p[3], p[7], {1, 0, 0}, wm);  // left wall
    quad(p[1], p[5], p[6], p[2], {-1, 0, 0}, wm); // right wall
    quad(p[4], p[5], p[1], p[0], {0, 1, 0}, fm);  // floor
    quad(p[3], p[2], p[6], p[7], {0, -1, 0}, cm); // ceiling
}

StaticMesh::StaticMesh(const std::vector<MeshVertex>& v)
    : vao_(make_vertex_array()), vbo_(make_buffer()), count_(static_cast<int>(v.size())) {
    glBindVertexArray(vao_.id());
    glBindBuffer(GL_ARRAY_BUFFER, vbo_.id());
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(MeshVertex)), v.data(), GL_STATIC_DRAW);
    const auto stride = static_cast<GLsizei>(sizeof(MeshVertex));
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(MeshVertex, pos)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(MeshVertex, normal)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(MeshVertex, material)));
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(MeshVertex, irradiance)));
    glBindVertexArray(0);
    gl_check("StaticMesh upload");
}

void StaticMesh::draw() const {
    glBindVertexArray(vao_.id());
    glDrawArrays(GL_TRIANGLES, 0, count_);
}

} // namespace fovea::render

#include "camera.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>

namespace fovea::render {

glm::mat3 Camera::basis() const {
    const glm::vec3 f{-std::sin(yaw_rad) * std::cos(pitch_rad), std::sin(pitch_rad),
                      -std::cos(yaw_rad) * std::cos(pitch_rad)};
    const glm::vec3 r = glm::normalize(glm::cross(f, glm::vec3(0, 1, 0)));
    const glm::mat3 base(r, glm::cross(r, f), -f);
    return base * head;
}

glm::vec3 Camera::forward() const { return -basis()[2]; }

glm::vec3 Camera::right() const { return basis()[0]; }

glm::vec3 Camera::up() const { return basis()[1]; }

glm::mat4 Camera::view() const { return glm::lookAt(position, position + forward(), up()); }

glm::mat4 Camera::projection() const {
    if (frustum_shift_x == 0.0f) return glm::perspective(fovy_rad, aspect, near_m, far_m);
    const float t = near_m * std::tan(fovy_rad / 2), r = t * aspect;
    return glm::frustum(-r - frustum_shift_x, r - frustum_shift_x, -t, t, near_m, far_m);
}

glm::mat4 Camera::lens_view(float lx, float ly) const {
    const glm::vec3 eye = position + right() * lx + up() * ly;
    return glm::lookAt(eye, eye + forward(), up());
}

glm::mat4 Camera::lens_projection(float lx, float ly, float focus_m) const {
    const float t = near_m * std::tan(fovy_rad / 2), r = t * aspect;
    const float sx = lx * near_m / focus_m, sy = ly * near_m / focus_m;
    return glm::frustum(-r - sx, r - sx, -t - sy, t - sy, near_m, far_m);
}

glm::vec3 Camera::ray_through(float x_norm, float y_norm) const {
    const float t = std::tan(fovy_rad / 2);
    const float px = (2 * x_norm - 1) * t * aspect, py = (1 - 2 * y_norm) * t;
    return glm::normalize(forward() + right() * px + up() * py);
}

float Camera::linear_depth(float zbuf) const {
    const float z = zbuf * 2 - 1;
    return 2 * near_m * far_m / (far_m + near_m - z * (far_m - near_m));
}

} // namespace fovea::render

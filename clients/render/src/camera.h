// Pinhole camera with an optional thin-lens offset (accumulation-buffer DoF).
// World: x east/right, y up, -z forward (OpenGL).
#pragma once

#include <glm/glm.hpp>

namespace fovea::render {

struct Camera {
    glm::vec3 position{0.0f};
    float yaw_rad = 0.0f;   // rotation about +y; 0 looks along -z
    float pitch_rad = 0.0f; // positive looks up
    float fovy_rad = 0.4538f; // 26 deg: the default screen (0.30 m tall at 0.65 m)
    float near_m = 0.05f, far_m = 200.0f;
    float aspect = 16.0f / 9.0f;
    // Head (and seat) rotation on top of yaw/pitch, in camera-local GL axes
    // (x right, y up, z back): the head-coupled view (head_pose.h).
    glm::mat3 head{1.0f};
    // Stereo: horizontal frustum shift at the near plane (off-axis eye, zero
    // parallax at the convergence distance); 0 for a mono camera.
    float frustum_shift_x = 0.0f;

    // Columns: right, up, back in world coordinates.
    glm::mat3 basis() const;

    glm::vec3 forward() const;
    glm::vec3 right() const;
    glm::vec3 up() const;
    glm::mat4 view() const;
    glm::mat4 projection() const;
    // Eye moved by (lx, ly) in the lens plane, frustum sheared so the plane at
    // focus_m stays fixed on screen (Haeberli & Akeley 1990).
    glm::mat4 lens_view(float lx, float ly) const;
    glm::mat4 lens_projection(float lx, float ly, float focus_m) const;
    // World-space direction through a normalized screen point (x right, y down, [0,1]).
    glm::vec3 ray_through(float x_norm, float y_norm) const;
    // Linear (view-space) depth from a [0,1] depth-buffer value.
    float linear_depth(float zbuf) const;
};

} // namespace fovea::render

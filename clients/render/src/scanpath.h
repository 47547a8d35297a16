// The 3D scanpath of a recorded session drawn inside the scene (seed 001,
// Figure 4): fixations as spheres sized by duration at their world gaze
// points, saccades as segments between them, and the head path. Loading is
// scanpath_xdf.cpp's (a recording's events, gaze.3d and head streams).
#pragma once

#include "camera.h"
#include "gl_util.h"

#include <glm/glm.hpp>

#include <string>
#include <vector>

namespace fovea::render {

struct ScanpathFixation {
    glm::vec3 world; // metres, the scene's world frame
    float duration_s;
};

struct ScanpathData {
    std::vector<ScanpathFixation> fixations; // in time order
    std::vector<glm::vec3> head;             // head positions in time order (may be empty)
};

// Colours (linear RGB) and sizes, shared with the tests.
inline constexpr glm::vec3 kScanpathFixationRgb{0.95f, 0.12f, 0.08f};
inline constexpr glm::vec3 kScanpathSaccadeRgb{0.10f, 0.35f, 1.0f};
inline constexpr glm::vec3 kScanpathHeadRgb{0.10f, 0.85f, 0.20f};
// Sphere radius from duration: 3 cm, growing with the square root of the
// duration to 12 cm at the longest fixation (area ~ duration, as in the 2D plots).
float scanpath_radius_m(float duration_s, float longest_s);

// Reads a recording (XDF): fixations from `events` (final fixation records),
// each placed at the mean valid world point of `gaze.3d` over its span, and
// `head`'s positions. Throws std::runtime_error naming the file and any
// missing stream or channel.
ScanpathData load_scanpath(const std::string& xdf_path);

class ScanpathOverlay {
public:
    explicit ScanpathOverlay(const ScanpathData& data);
    // Into the bound framebuffer, depth-tested against the scene already in it.
    void draw(const Camera& cam) const;
    size_t fixations() const { return spheres_.size(); }

private:
    struct Sphere {
        glm::vec3 centre;
        float radius;
    };
    Program prog_;
    VertexArray sphere_vao_, lines_vao_;
    Buffer sphere_vbo_, lines_vbo_;
    int sphere_vertices_ = 0, saccade_vertices_ = 0, head_vertices_ = 0;
    std::vector<Sphere> spheres_;
};

} // namespace fovea::render

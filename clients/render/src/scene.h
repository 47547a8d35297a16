// A scene draws itself into whatever framebuffer is bound, for any view and
// projection (the accumulation reference draws it many times per frame).
#pragma once

#include "camera.h"

#include <glm/glm.hpp>

#include <string>

namespace fovea::render {

class SelfView;

// What gaze-contingent work needs to know about this frame's gaze.
struct GazeView {
    Camera camera;          // the centre (pinhole) camera of the frame
    glm::vec3 gaze_dir{0, 0, -1}; // world-space ray through the filtered gaze point
    int width = 0, height = 0;
};

class Scene {
public:
    virtual ~Scene() = default;
    virtual std::string name() const = 0;
    // The scripted camera at time t (seconds) of the scene's path.
    virtual Camera camera_at(double t_s, float aspect) const = 0;
    // Per-frame preparation (LOD selection); called once before draws.
    virtual void prepare(const GazeView&) {}
    virtual void draw(const glm::mat4& view, const glm::mat4& proj, const glm::vec3& eye) = 0;
    virtual glm::vec3 clear_colour() const = 0;
    // Chroma-keyed video of the user, composited where the user stands
    // (scenes that have no place for it ignore it).
    virtual void set_self_view(const SelfView*) {}
};

} // namespace fovea::render

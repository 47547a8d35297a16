// 2-D feedback drawn over a finished frame in pixel coordinates (x right,
// y down): thick line segments, crosses, circles and bars, batched into one
// triangle draw. Create one per GL context (it owns a VAO).
#pragma once

#include "gl_util.h"

#include <glm/glm.hpp>

#include <string>
#include <vector>

namespace fovea::render {

class Overlay {
public:
    Overlay();
    void segment(glm::vec2 a, glm::vec2 b, float thickness, glm::vec4 colour);
    void rect(glm::vec2 lo, glm::vec2 hi, glm::vec4 colour);
    void circle(glm::vec2 c, float radius, float thickness, glm::vec4 colour, int segments = 24);
    // Seed 000 Fig. 7: green crosshair (filtered gaze) with a gap at the centre.
    void crosshair(glm::vec2 c, float size, glm::vec4 colour);
    // Red diagonal cross (raw gaze).
    void cross(glm::vec2 c, float size, glm::vec4 colour);
    // Text in the 5x7 bitmap font (font5x7.h), top-left at `pos`, each font
    // pixel `scale` px square; '\n' starts a new line. Returns the width drawn.
    float text(glm::vec2 pos, float scale, glm::vec4 colour, const std::string& s);
    // Draws everything queued into the bound framebuffer of size w x h, then clears the queue.
    void flush(int width, int height);
    bool empty() const { return verts_.empty(); }

private:
    struct V {
        glm::vec2 p;
        glm::vec4 c;
    };
    std::vector<V> verts_;
    Program prog_;
    VertexArray vao_;
    Buffer vbo_;
};

} // namespace fovea::render

// OpenGL 3.3+ core contexts: EGL surfaceless for --headless (no X, no
// display; renders into FBOs only) and a GLFW window for interactive use.
// Both run the same renderer code, so headless images equal windowed ones.
#pragma once

#include <memory>
#include <string>

struct GLFWwindow;

namespace fovea::render {

class GlContext {
public:
    virtual ~GlContext() = default;
    virtual bool windowed() const = 0;
    // Windowed only: true once the user asked to close.
    virtual bool should_close() const { return false; }
    // Windowed only: present the default framebuffer and poll events.
    virtual void swap_and_poll() {}
    // Windowed only: framebuffer size in pixels (may differ from the request).
    virtual void framebuffer_size(int& w, int& h) const { w = h = 0; }
    virtual GLFWwindow* window() const { return nullptr; }
    // "GL_VERSION / GL_RENDERER" for logs and bench JSON.
    std::string describe() const;
};

// Throws std::runtime_error naming the failing EGL call and its error code.
std::unique_ptr<GlContext> make_headless_context();
// Throws std::runtime_error when GLFW cannot open a window (e.g. no DISPLAY).
std::unique_ptr<GlContext> make_window_context(int width, int height, const std::string& title);

} // namespace fovea::render

// A second window for the right eye (--stereo windows): one window per eye,
// as a two-projector or two-panel setup wants them. It shares the main
// window's context objects (textures), so the right eye's finished frame is
// shown by binding its texture to an FBO of this window's own context (FBOs
// and VAOs are not shared between contexts) and blitting.
#pragma once

#include "gl_util.h"
#include "image.h"

struct GLFWwindow;

namespace fovea::render {

class GlContext;

class EyeWindow {
public:
    // Throws when the window cannot be opened.
    EyeWindow(const GlContext& main, int width, int height, const char* title);
    ~EyeWindow();
    EyeWindow(const EyeWindow&) = delete;
    EyeWindow& operator=(const EyeWindow&) = delete;
    // Shows `frame` (a texture of the main context) scaled to the window;
    // with `capture`, also returns what the window's back buffer holds.
    void show(const Texture2D& frame, Image* capture = nullptr);
    bool should_close() const;

private:
    const GlContext& main_;
    GLFWwindow* win_ = nullptr;
    const Texture2D* bound_ = nullptr;
    Framebuffer fb_; // belongs to this window's context
};

// What the current context's default framebuffer (back buffer) holds, top
// row first: the pixels a window is about to show.
Image read_back_buffer(int width, int height);

} // namespace fovea::render

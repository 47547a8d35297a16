#include "eye_window.h"

#include "gl_context.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <stdexcept>
#include <vector>

namespace fovea::render {

EyeWindow::EyeWindow(const GlContext& main, int width, int height, const char* title) : main_(main) {
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    win_ = glfwCreateWindow(width, height, title, nullptr, main.window());
    if (!win_) throw std::runtime_error(std::string("cannot open the window '") + title + "'");
    glfwMakeContextCurrent(win_);
    glfwSwapInterval(0); // the main window paces the loop
    glfwMakeContextCurrent(main.window());
}

EyeWindow::~EyeWindow() {
    glfwMakeContextCurrent(win_); // its FBO dies in its own context
    fb_ = Framebuffer();
    glfwMakeContextCurrent(main_.window());
    glfwDestroyWindow(win_);
}

bool EyeWindow::should_close() const { return glfwWindowShouldClose(win_); }

void EyeWindow::show(const Texture2D& frame, Image* capture) {
    glFlush(); // the main context's rendering of `frame` reaches the shared texture
    glfwMakeContextCurrent(win_);
    if (bound_ != &frame) {
        fb_ = Framebuffer(&frame, nullptr, nullptr);
        bound_ = &frame;
    }
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(win_, &fw, &fh);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fb_.id());
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glBlitFramebuffer(0, 0, frame.width(), frame.height(), 0, 0, fw, fh, GL_COLOR_BUFFER_BIT, GL_LINEAR);
    if (capture) *capture = read_back_buffer(fw, fh);
    gl_check("EyeWindow::show");
    glfwSwapBuffers(win_);
    glfwMakeContextCurrent(main_.window());
}

Image read_back_buffer(int w, int h) {
    std::vector<unsigned char> rgba(static_cast<size_t>(w) * h * 4);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    gl_check("read_back_buffer");
    Image img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const unsigned char* s = &rgba[(static_cast<size_t>(h - 1 - y) * w + x) * 4];
            float* d = img.at(x, y);
            for (int c = 0; c < 3; ++c) d[c] = s[c] / 255.0f;
        }
    return img;
}

} // namespace fovea::render

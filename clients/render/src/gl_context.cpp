#include "gl_context.h"

#include "gl.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace fovea::render {

std::string GlContext::describe() const {
    auto str = [](GLenum e) {
        const auto* s = reinterpret_cast<const char*>(glGetString(e));
        return std::string(s ? s : "?");
    };
    return str(GL_VERSION) + " / " + str(GL_RENDERER);
}

namespace {

[[noreturn]] void egl_fail(const char* call) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s failed: EGL error 0x%04x", call, eglGetError());
    throw std::runtime_error(buf);
}

// Surfaceless Mesa platform (see reference/rendering.md §6.2): no display,
// no EGLSurface; everything is drawn into FBOs.
class EglContext final : public GlContext {
public:
    EglContext() {
        // Mesa: the surfaceless platform. GPU drivers without it (NVIDIA):
        // the device platform. FOVEA_EGL_PLATFORM=device tries that first.
        const char* pref = std::getenv("FOVEA_EGL_PLATFORM");
        const bool device_first = pref && std::string(pref) == "device";
        for (int attempt = 0; attempt < 2 && !initialised_; ++attempt)
            if ((attempt == 0) != device_first) try_display(surfaceless_display());
            else try_display(device_display());
        if (!initialised_) try_display(eglGetDisplay(EGL_DEFAULT_DISPLAY));
        if (!initialised_) egl_fail("eglInitialize (surfaceless, device and default displays)");
        const EGLint cfg_attr[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                   EGL_OPENGL_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8,
                                   EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8, EGL_NONE};
        EGLConfig cfg{};
        EGLint n = 0;
        if (!eglChooseConfig(dpy_, cfg_attr, &cfg, 1, &n) || n < 1) egl_fail("eglChooseConfig");
        if (!eglBindAPI(EGL_OPENGL_API)) egl_fail("eglBindAPI(EGL_OPENGL_API)");
        const EGLint ctx_attr[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                   EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                   EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
        ctx_ = eglCreateContext(dpy_, cfg, EGL_NO_CONTEXT, ctx_attr);
        if (ctx_ == EGL_NO_CONTEXT) egl_fail("eglCreateContext(3.3 core)");
        if (!eglMakeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx_))
            egl_fail("eglMakeCurrent(surfaceless)");
    }
    ~EglContext() override {
        eglMakeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (ctx_ != EGL_NO_CONTEXT) eglDestroyContext(dpy_, ctx_);
        eglTerminate(dpy_);
    }
    EglContext(const EglContext&) = delete;
    EglContext& operator=(const EglContext&) = delete;
    bool windowed() const override { return false; }

private:
    static EGLDisplay surfaceless_display() {
        auto get = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
        return get ? get(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr) : EGL_NO_DISPLAY;
    }
    static EGLDisplay device_display() {
        auto query = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
        auto get = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
        EGLDeviceEXT devices[8];
        EGLint n = 0;
        if (!query || !get || !query(8, devices, &n) || n < 1) return EGL_NO_DISPLAY;
        return get(EGL_PLATFORM_DEVICE_EXT, devices[0], nullptr);
    }
    void try_display(EGLDisplay d) {
        EGLint maj = 0, min = 0;
        if (d == EGL_NO_DISPLAY || !eglInitialize(d, &maj, &min)) return;
        dpy_ = d;
        initialised_ = true;
    }

    EGLDisplay dpy_ = EGL_NO_DISPLAY;
    EGLContext ctx_ = EGL_NO_CONTEXT;
    bool initialised_ = false;
};

class GlfwContext final : public GlContext {
public:
    GlfwContext(int w, int h, const std::string& title) {
        if (!glfwInit()) throw std::runtime_error("glfwInit failed (no DISPLAY? use --headless)");
        glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
        glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
        glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
        win_ = glfwCreateWindow(w, h, title.c_str(), nullptr, nullptr);
        if (!win_) {
            glfwTerminate();
            throw std::runtime_error("glfwCreateWindow failed for a 3.3 core context");
        }
        glfwMakeContextCurrent(win_);
        glfwSwapInterval(1);
    }
    ~GlfwContext() override {
        glfwDestroyWindow(win_);
        glfwTerminate();
    }
    GlfwContext(const GlfwContext&) = delete;
    GlfwContext& operator=(const GlfwContext&) = delete;
    bool windowed() const override { return true; }
    bool should_close() const override { return glfwWindowShouldClose(win_); }
    void swap_and_poll() override {
        glfwSwapBuffers(win_);
        glfwPollEvents();
    }
    void framebuffer_size(int& w, int& h) const override { glfwGetFramebufferSize(win_, &w, &h); }
    GLFWwindow* window() const override { return win_; }

private:
    GLFWwindow* win_ = nullptr;
};

} // namespace

std::unique_ptr<GlContext> make_headless_context() { return std::make_unique<EglContext>(); }

std::unique_ptr<GlContext> make_window_context(int width, int height, const std::string& title) {
    return std::make_unique<GlfwContext>(width, height, title);
}

} // namespace fovea::render

#include "viewer.h"

#include "eye_behaviour.h"
#include "frame_renderer.h"
#include "gaze_source.h"
#include "gl_context.h"
#include "observer_view.h"
#include "overlay.h"
#include "png_io.h"
#include "readback.h"
#include "scenes.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>

namespace fovea::render {

namespace {

// Second window for the observer, sharing textures with the subject's context.
struct ObserverWindow {
    GLFWwindow* win = nullptr;
    std::unique_ptr<ObserverView> view;
};

} // namespace

int run_viewer(const Options& o) {
    std::unique_ptr<GlContext> ctx = o.headless ? make_headless_context()
                                                : make_window_context(o.width, o.height, "fovea-view (subject)");
    const int w = o.width, h = o.height;
    auto scene = make_scene(o);
    const Lens lens = scene_lens(o);
    FrameRenderer fr(w, h);
    auto gaze = make_gaze_source(o.gaze);
    FocusFilter focus(o.focus_tau_s);
    const Camera probe = scene->camera_at(0, static_cast<float>(w) / h);
    const double ppd = fr.px_per_deg(probe);
    EyeBehaviour eyes({static_cast<float>(w / ppd), static_cast<float>(h / ppd)});
    Overlay overlay;
    std::unique_ptr<ObserverView> observer;
    if (!o.observer_out.empty()) observer = std::make_unique<ObserverView>(w, h);
    ObserverWindow obs_win;
    if (o.observer && ctx->windowed()) {
        glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
        glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
        glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
        obs_win.win = glfwCreateWindow(w / 2, h / 2, "fovea-view (observer)", nullptr, ctx->window());
        if (!obs_win.win) throw std::runtime_error("cannot open the observer window");
        glfwMakeContextCurrent(obs_win.win);
        obs_win.view = std::make_unique<ObserverView>(w, h); // VAOs belong to this context
        glfwMakeContextCurrent(ctx->window());
    }
    std::ofstream record;
    if (!o.record.empty()) {
        record.open(o.record);
        if (!record) throw std::runtime_error("cannot write gaze record " + o.record);
        record << "# fovea-view gaze record: t_s x_norm y_norm raw_x raw_y [F|S]\n";
    }
    const auto start = std::chrono::steady_clock::now();
    double last_t = 0, focus_m = 0;
    ObserverFrame of;
    for (int frame = 0; o.frames == 0 || frame < o.frames; ++frame) {
        if (ctx->windowed() && ctx->should_close()) break;
        // Scripted and fixed gaze in a headless run follow a virtual clock
        // (reproducible images); a window or live daemon gaze follow real time.
        const bool virtual_clock = o.headless && o.gaze != "daemon";
        const double t = virtual_clock
                             ? frame / o.fps
                             : std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const GazeState g = gaze->poll(t);
        const Camera cam = scene->camera_at(t, static_cast<float>(w) / h);
        GazeView gv{cam, cam.ray_through(g.filtered.x, g.filtered.y), w, h};
        scene->prepare(gv);
        fr.draw_scene(*scene, cam);
        if (o.dof) {
            const double target = fr.focus_target(cam, g.filtered, o.focus_disk_deg);
            focus_m = focus.update(target, t - last_t, g.events_known && g.in_saccade);
            fr.apply_dof(cam, lens, focus_m, o.dof_settings);
        } else {
            fr.copy_scene_to_output();
        }
        last_t = t;
        eyes.update(t, g.filtered, g.valid);
        if (o.markers && g.valid) {
            fr.output().bind();
            add_gaze_markers(overlay, g.filtered, g.raw, w, h);
            overlay.flush(w, h);
        }
        of = {g.filtered, g.raw, g.valid, g.in_saccade,
              g.concentration >= 0 ? g.concentration : eyes.concentration(), focus_m, t};
        if (record && g.valid)
            record << t << ' ' << g.filtered.x << ' ' << g.filtered.y << ' ' << g.raw.x << ' ' << g.raw.y
                   << (g.events_known ? (g.in_saccade ? " S" : " F") : "") << '\n';
        if (ctx->windowed()) {
            int fw = 0, fh = 0;
            ctx->framebuffer_size(fw, fh);
            glBindFramebuffer(GL_READ_FRAMEBUFFER, fr.output().id());
            glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
            glBlitFramebuffer(0, 0, w, h, 0, 0, fw, fh, GL_COLOR_BUFFER_BIT, GL_LINEAR);
            if (obs_win.win) {
                glFlush();
                glfwMakeContextCurrent(obs_win.win);
                int ow = 0, oh = 0;
                glfwGetFramebufferSize(obs_win.win, &ow, &oh);
                obs_win.view->draw(fr.output_texture(), 0, ow, oh, eyes, of);
                glfwSwapBuffers(obs_win.win);
                glfwMakeContextCurrent(ctx->window());
            }
            ctx->swap_and_poll();
        }
        gl_check("frame");
    }
    if (!o.out.empty()) write_png(o.out, read_framebuffer(fr.output()));
    if (observer) {
        observer->draw(fr.output_texture(), observer->framebuffer().id(), w, h, eyes, of);
        write_png(o.observer_out, read_framebuffer(observer->framebuffer()));
    }
    if (obs_win.win) {
        glfwMakeContextCurrent(obs_win.win); // its VAOs die in their own context
        obs_win.view.reset();
        glfwMakeContextCurrent(ctx->window());
        glfwDestroyWindow(obs_win.win);
    }
    std::fprintf(stderr, "fovea-view: %s, scene %s, %dx%d, gaze %s, focus %.3f m, GL errors: none\n",
                 ctx->describe().c_str(), scene->name().c_str(), w, h, gaze->describe().c_str(), focus_m);
    return 0;
}

} // namespace fovea::render

#include "viewer.h"

#include "display_gaze.h"
#include "gaze_daemon.h"
#include "eye_behaviour.h"
#include "eye_window.h"
#include "frame_renderer.h"
#include "gaze_effects.h"
#include "gaze_source.h"
#include "head_pose.h"
#include "self_view.h"
#include "gl_context.h"
#include "observer_view.h"
#include "overlay.h"
#include "png_io.h"
#include "readback.h"
#include "scanpath.h"
#include "scenes.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>

namespace fovea::render {

namespace {

// Ctrl-C / SIGTERM end the frame loop cleanly: the last frame and the
// records are still written.
volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop_signal(int) { g_stop = 1; }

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
    const bool stereo = o.stereo != "none";
    const bool sbs = o.stereo == "sbs"; // else "windows": one window (or image) per eye, each w x h
    const int ew = sbs ? w / 2 : w;     // one eye's image
    auto scene = make_scene(o);
    const Lens lens = scene_lens(o);
    DisplayErrorLog display_log;
    auto gaze = o.gaze == "daemon" ? make_daemon_gaze_source({o.predict_ms, o.display_error.empty() ? nullptr : &display_log,
                                                              o.truth_stream, o.runtime_dir})
                                   : make_gaze_source(o.gaze);
    auto head = make_head_source(o.head, o.runtime_dir);
    std::unique_ptr<SelfView> self_view;
    if (!o.video.empty()) {
        if (o.scene != "room") throw std::runtime_error("--video: the self view stands in the room (use --scene room)");
        self_view = std::make_unique<SelfView>(o.video, o.key_colour == "green" ? KeyColour::Green : KeyColour::Blue);
        scene->set_self_view(self_view.get());
    }
    std::unique_ptr<ScanpathOverlay> scanpath; // --scanpath: seed 001 Figure 4
    if (!o.scanpath.empty()) scanpath = std::make_unique<ScanpathOverlay>(load_scanpath(o.scanpath));
    FocusFilter focus(o.focus_tau_s);
    // One renderer (and one set of gaze effects) per eye.
    std::vector<std::unique_ptr<FrameRenderer>> eyes_fr;
    std::vector<std::unique_ptr<GazeEffects>> fx;
    for (int i = 0; i < (stereo ? 2 : 1); ++i) {
        eyes_fr.push_back(std::make_unique<FrameRenderer>(ew, h));
        fx.push_back(std::make_unique<GazeEffects>(ew, h, o.effects));
    }
    FrameRenderer& fr = *eyes_fr[0];
    Texture2D sbs_tex;
    Framebuffer sbs_fb;
    if (sbs) {
        sbs_tex = Texture2D(w, h, GL_RGBA8);
        sbs_fb = Framebuffer(&sbs_tex, nullptr, nullptr);
    }
    const Framebuffer& final_fb = sbs ? sbs_fb : fr.output(); // --stereo windows: the left eye
    const Texture2D& final_tex = sbs ? sbs_tex : fr.output_texture();
    std::unique_ptr<EyeWindow> right_win;
    if (stereo && !sbs && ctx->windowed()) right_win = std::make_unique<EyeWindow>(*ctx, w, h, "fovea-view (right eye)");
    Image shown_left, shown_right; // --stereo windows: what the windows showed in the last frame
    const Camera probe = scene->camera_at(0, static_cast<float>(ew) / h);
    const double ppd = fr.px_per_deg(probe);
    EyeBehaviour eyes({static_cast<float>(ew / ppd), static_cast<float>(h / ppd)});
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
    std::ofstream record, record_head;
    if (!o.record.empty()) {
        record.open(o.record);
        if (!record) throw std::runtime_error("cannot write gaze record " + o.record);
        record << "# fovea-view gaze record: t_s x_norm y_norm raw_x raw_y [F|S]\n";
    }
    if (!o.record_head.empty()) {
        record_head.open(o.record_head);
        if (!record_head) throw std::runtime_error("cannot write head record " + o.record_head);
        record_head << "# fovea-view head record: t_s yaw_deg pitch_deg roll_deg x_m y_m z_m\n";
    }
    const auto start = std::chrono::steady_clock::now();
    double last_t = 0, focus_m = 0;
    ObserverFrame of;
    std::signal(SIGINT, on_stop_signal);
    std::signal(SIGTERM, on_stop_signal);
    for (int frame = 0; o.frames == 0 || frame < o.frames; ++frame) {
        if (g_stop || (ctx->windowed() && ctx->should_close()) || (right_win && right_win->should_close())) break;
        const bool last = o.frames > 0 && frame == o.frames - 1;
        // Scripted and fixed gaze in a headless run follow a virtual clock
        // (reproducible images); a window or live daemon input follow real time.
        const bool virtual_clock = o.headless && o.gaze != "daemon" && o.head != "daemon";
        const double t = virtual_clock
                             ? frame / o.fps
                             : std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const double dt = t - last_t;
        const GazeState g = gaze->poll(t);
        const glm::vec2 gd = g.at_display(); // focus, LOD and effects: predicted for scan-out when asked
        const HeadPose hp = head ? head->poll(t) : HeadPose{};
        // The seat's attitude joins here once issue 9 publishes it.
        const Camera cam = couple_head(scene->camera_at(t, static_cast<float>(ew) / h), hp, seat_attitude({}));
        if (record_head && hp.valid) {
            const glm::vec3 a = head_angles_deg(hp.rotation);
            record_head << t << ' ' << a.x << ' ' << a.y << ' ' << a.z << ' ' << hp.position_m.x << ' '
                        << hp.position_m.y << ' ' << hp.position_m.z << '\n';
        }
        if (self_view) self_view->update(t);
        GazeView gv{cam, cam.ray_through(gd.x, gd.y), ew, h};
        scene->prepare(gv);
        // Zero parallax at the last focus distance (2 m before the first), the same for both eyes.
        const double convergence = o.convergence_m > 0 ? o.convergence_m : focus_m > 0 ? std::max(focus_m, 0.3) : 2.0;
        for (size_t e = 0; e < eyes_fr.size(); ++e) {
            FrameRenderer& f = *eyes_fr[e];
            const Camera ec = stereo ? stereo_eye(cam, e == 0 ? -1 : 1, o.ipd_m, convergence) : cam;
            f.draw_scene(*scene, ec);
            if (scanpath) {
                f.scene_fb().bind();
                scanpath->draw(ec);
            }
            if (o.effects.exposure) f.scale_scene(static_cast<float>(fx[e]->update_exposure(f.scene_colour(), gd, dt, ppd)));
            if (o.dof) {
                if (e == 0) { // both eyes share one focus (accommodation is binocular)
                    const double target = f.focus_target(ec, gd, o.focus_disk_deg);
                    focus_m = focus.update(target, dt, g.events_known && g.in_saccade);
                }
                f.apply_dof(ec, lens, focus_m, o.dof_settings);
            } else {
                f.copy_scene_to_output();
            }
            fx[e]->apply_afterimages(f.output_texture(), f.output(), gd, dt);
            if (o.markers && g.valid) {
                f.output().bind();
                add_gaze_markers(overlay, g.filtered, g.raw, ew, h);
                overlay.flush(ew, h);
            }
            if (sbs) {
                glBindFramebuffer(GL_READ_FRAMEBUFFER, f.output().id());
                glBindFramebuffer(GL_DRAW_FRAMEBUFFER, sbs_fb.id());
                const int x0 = static_cast<int>(e) * ew;
                glBlitFramebuffer(0, 0, ew, h, x0, 0, x0 + ew, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
            }
        }
        last_t = t;
        eyes.update(t, g.filtered, g.valid);
        of = {g.filtered, g.raw, g.valid, g.in_saccade,
              g.concentration >= 0 ? g.concentration : eyes.concentration(), focus_m, t,
              g.event_type, g.pupil_mm, g.vergence_m};
        if (record && g.valid)
            record << t << ' ' << g.filtered.x << ' ' << g.filtered.y << ' ' << g.raw.x << ' ' << g.raw.y
                   << (g.events_known ? (g.in_saccade ? " S" : " F") : "") << '\n';
        if (ctx->windowed()) {
            int fw = 0, fh = 0;
            ctx->framebuffer_size(fw, fh);
            glBindFramebuffer(GL_READ_FRAMEBUFFER, final_fb.id());
            glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
            glBlitFramebuffer(0, 0, w, h, 0, 0, fw, fh, GL_COLOR_BUFFER_BIT, GL_LINEAR);
            if (right_win) {
                if (last) shown_left = read_back_buffer(fw, fh);
                right_win->show(eyes_fr[1]->output_texture(), last ? &shown_right : nullptr);
            }
            if (obs_win.win) {
                glFlush();
                glfwMakeContextCurrent(obs_win.win);
                int ow = 0, oh = 0;
                glfwGetFramebufferSize(obs_win.win, &ow, &oh);
                obs_win.view->draw(final_tex, 0, ow, oh, eyes, of);
                glfwSwapBuffers(obs_win.win);
                glfwMakeContextCurrent(ctx->window());
            }
            ctx->swap_and_poll();
        }
        gl_check("frame");
    }
    if (!o.out.empty()) write_png(o.out, shown_left.width ? shown_left : read_framebuffer(final_fb));
    if (!o.out_right.empty()) {
        write_png(o.out_right, shown_right.width ? shown_right : read_framebuffer(eyes_fr[1]->output()));
    }
    if (!o.display_error.empty()) {
        std::ofstream de(o.display_error);
        de << display_log.report({}, static_cast<int>(o.predict_ms)) << '\n';
        if (!de) throw std::runtime_error("cannot write " + o.display_error);
    }
    if (observer) {
        observer->draw(final_tex, observer->framebuffer().id(), w, h, eyes, of);
        write_png(o.observer_out, read_framebuffer(observer->framebuffer()));
    }
    if (obs_win.win) {
        glfwMakeContextCurrent(obs_win.win); // its VAOs die in their own context
        obs_win.view.reset();
        glfwMakeContextCurrent(ctx->window());
        glfwDestroyWindow(obs_win.win);
    }
    std::fprintf(stderr, "fovea-view: %s, scene %s, %dx%d%s, gaze %s, head %s, focus %.3f m, exposure %.3f, GL errors: none\n",
                 ctx->describe().c_str(), scene->name().c_str(), w, h, stereo ? (sbs ? " (stereo sbs)" : " (stereo, a window per eye)") : "",
                 gaze->describe().c_str(), head ? head->describe().c_str() : "none", focus_m, fx[0]->exposure());
    return 0;
}

} // namespace fovea::render

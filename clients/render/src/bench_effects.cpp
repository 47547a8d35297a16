// --bench effects: what each new effect costs (bakes once, passes per frame).
// Per-frame passes are timed in interleaved rounds around glFinish(), like
// the DoF bench; medians and quartiles in ms at the bench size (640x360).
#include "bench.h"
#include "eye_behaviour.h"
#include "frame_renderer.h"
#include "gaze_effects.h"
#include "gl_context.h"
#include "head_pose.h"
#include "observer_view.h"
#include "png_io.h"
#include "radiosity.h"
#include "scene_room.h"
#include "scenes.h"
#include "self_view.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>

#include <unistd.h>

namespace fovea::render {

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

} // namespace

int run_bench_effects(const Options& opt) {
    auto ctx = make_headless_context();
    const int w = opt.size_given ? opt.width : 640, h = opt.size_given ? opt.height : 360;
    nlohmann::json out;
    out["bench"] = "effects";
    out["gl"] = ctx->describe();
    out["size"] = {w, h};
    out["repeats"] = opt.bench_repeats;
    out["timing"] = "median wall ms with glFinish, passes interleaved round by round; bakes timed once";

    // Bakes: the radiosity solve uncached (a private empty cache folder), then the cache load.
    const std::string dir = (std::filesystem::temp_directory_path() / ("fovea_bench_rad_" + std::to_string(getpid()))).string();
    RoomOptions ro;
    ro.cache_dir = dir;
    auto t0 = std::chrono::steady_clock::now();
    auto room = std::make_unique<RoomScene>(ro);
    const double first_ms = ms_since(t0);
    const RadSolution& rs = room->radiosity();
    t0 = std::chrono::steady_clock::now();
    RoomScene cached(ro);
    const double cached_ms = ms_since(t0);
    out["radiosity"] = {{"patches", rs.patches}, {"shots", rs.shots}, {"unshot_fraction", rs.unshot_fraction},
                        {"solve_ms", rs.ms}, {"scene_build_ms_uncached", first_ms},
                        {"scene_build_ms_cached", cached_ms}, {"cache_hit_second", cached.radiosity().cache_hit},
                        {"environment_map_ms", room->environment_ms()}};
    std::filesystem::remove_all(dir);

    RoomOptions direct;
    direct.radiosity = direct.glints = false;
    direct.cache_dir = dir;
    RoomScene room_direct(direct);
    RoomOptions no_glints = ro;
    no_glints.glints = false;
    no_glints.cache_dir = dir;
    RoomScene room_rad(no_glints);
    std::filesystem::remove_all(dir);
    Options to = opt;
    to.scene = "terrain";
    auto terrain = make_scene(to);

    FrameRenderer fr(w, h), left(w / 2, h), right(w / 2, h);
    const Camera cam = room->camera_at(0, static_cast<float>(w) / h);
    const Camera half_cam = room->camera_at(0, static_cast<float>(w / 2) / h);
    const Camera tcam = terrain->camera_at(4.0, static_cast<float>(w) / h);
    terrain->prepare({tcam, tcam.ray_through(0.5f, 0.6f), w, h});
    const Lens lens{0.036, 0.05, 1.0 / 40.0};
    DofSettings dof;
    dof.tile_skip = dof.adaptive_taps = dof.packed = true;
    GazeEffectSettings es;
    es.exposure = es.afterimages = true;
    GazeEffects fx(w, h, es);
    SelfView sv(default_key(KeyColour::Blue));
    const Image video = make_key_test_frame(320, 400, 0.5, KeyColour::Blue).frame;
    ObserverView obs(w, h);
    EyeBehaviour eyes({47.0f, 26.5f});
    for (int i = 0; i < 60; ++i) eyes.update(i / 60.0, {0.5f + 0.001f * i, 0.4f}, true);
    ObserverFrame of;
    of.valid = true;
    of.t_s = 1.0;
    of.pupil_mm = 3.2;
    of.vergence_m = 0.7;
    const glm::vec2 gaze{0.5f, 0.36f};
    const double ppd = fr.px_per_deg(cam);
    fr.draw_scene(*room, cam);
    const double focus = fr.focus_target(cam, gaze, 1.0);

    struct Pass {
        const char* name;
        const char* what;
        std::function<void()> run;
    };
    const std::vector<Pass> passes = {
        {"room_draw_direct", "room scene render, point light + ambient (before)", [&] { fr.draw_scene(room_direct, cam); }},
        {"room_draw_radiosity", "room scene render with the baked radiosity mesh", [&] { fr.draw_scene(room_rad, cam); }},
        {"room_draw_radiosity_glints", "... plus environment-mapped glints", [&] { fr.draw_scene(*room, cam); }},
        {"terrain_draw", "terrain render (sun, normals, slope/height albedo; gaze LOD)", [&] { fr.draw_scene(*terrain, tcam); }},
        {"chroma_key_320x400", "upload + key one 320x400 video frame", [&] { sv.key(video); }},
        {"exposure", "meter the gaze disk, read back, scale the HDR scene",
         [&] { fr.scale_scene(static_cast<float>(fx.update_exposure(fr.scene_colour(), gaze, 1.0 / 60, ppd))); }},
        {"afterimages", "retinal adaptation + after-image composite",
         [&] { fx.apply_afterimages(fr.output_texture(), fr.output(), gaze, 1.0 / 60); }},
        {"observer_view", "observer frame: dimmed copy, trail, fixations, bars, 8 text lines",
         [&] { obs.draw(fr.output_texture(), obs.framebuffer().id(), w, h, eyes, of); }},
        {"mono_frame", "room draw + DoF (seed, adaptive, skip, packed), one eye at full size",
         [&] {
             fr.draw_scene(*room, cam);
             fr.apply_dof(cam, lens, focus, dof);
         }},
        {"stereo_sbs_frame", "the same for two eyes at half width (side by side)",
         [&] {
             for (int e = 0; e < 2; ++e) {
                 FrameRenderer& f = e ? right : left;
                 const Camera ec = stereo_eye(half_cam, e ? 1 : -1, 0.064, focus);
                 f.draw_scene(*room, ec);
                 f.apply_dof(ec, lens, focus, dof);
             }
         }},
    };
    std::vector<std::vector<double>> times(passes.size());
    for (int r = 0; r <= opt.bench_repeats; ++r)
        for (size_t k = 0; k < passes.size(); ++k) {
            if (k == 5 || k == 6) { // effects work on a fresh room frame
                fr.draw_scene(*room, cam);
                fr.copy_scene_to_output();
            }
            glFinish();
            const auto t = std::chrono::steady_clock::now();
            passes[k].run();
            glFinish();
            if (r > 0) times[k].push_back(ms_since(t));
        }
    for (size_t k = 0; k < passes.size(); ++k) {
        const Spread s = spread(times[k]);
        out["passes"].push_back({{"name", passes[k].name}, {"what", passes[k].what}, {"ms_median", s.median},
                                 {"ms_p25", s.p25}, {"ms_p75", s.p75}});
    }
    // Keyer quality on the generated frames with a known matte (the test's measure).
    for (KeyColour key : {KeyColour::Blue, KeyColour::Green}) {
        const SyntheticKeyFrame truth = make_key_test_frame(320, 400, 0.7, key);
        SelfView k(default_key(key));
        k.key(truth.frame);
        std::vector<float> rgba(static_cast<size_t>(320) * 400 * 4), gl(rgba.size());
        glBindFramebuffer(GL_READ_FRAMEBUFFER, k.keyed_fb().id());
        glReadPixels(0, 0, 320, 400, GL_RGBA, GL_FLOAT, gl.data());
        for (int y = 0; y < 400; ++y)
            std::copy_n(&gl[static_cast<size_t>(399 - y) * 320 * 4], 320 * 4, &rgba[static_cast<size_t>(y) * 320 * 4]);
        const KeyQuality q = key_quality(rgba, truth, key);
        const char* name = key == KeyColour::Blue ? "blue" : "green";
        out["chroma_key"][name] = {{"matte_mae", q.matte_mae}, {"edge_mae", q.edge_mae}, {"spill_in", q.spill_in},
                                   {"spill_out", q.spill_out}, {"colour_mae", q.colour_mae}};
        if (!opt.bench_images.empty()) { // frame | true matte | keyed matte | keyed over grey
            Image strip(4 * 320, 400);
            for (int y = 0; y < 400; ++y)
                for (int x = 0; x < 320; ++x) {
                    const size_t i = static_cast<size_t>(y) * 320 + x;
                    const float a = rgba[i * 4 + 3];
                    for (int c = 0; c < 3; ++c) {
                        strip.at(x, y)[c] = truth.frame.at(x, y)[c];
                        strip.at(320 + x, y)[c] = truth.alpha[i];
                        strip.at(640 + x, y)[c] = a;
                        strip.at(960 + x, y)[c] = rgba[i * 4 + c] + (1 - a) * 0.5f;
                    }
                }
            write_png(opt.bench_images + "/chroma_key_" + name + ".png", strip);
        }
    }
    gl_check("bench effects");
    std::cout << out.dump(2) << std::endl;
    return 0;
}

} // namespace fovea::render

// --bench lod: triangles, median ms and max screen-space error (fovea and
// periphery) for full resolution, distance-only and gaze-contingent LOD over
// the scripted flight with scripted gaze.
#include "bench.h"
#include "frame_renderer.h"
#include "gl_context.h"
#include "png_io.h"
#include "readback.h"
#include "scene_terrain.h"
#include "dem.h"
#include "observer_view.h"
#include "overlay.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <iterator>

namespace fovea::render {

namespace {

// Scripted gaze: a slow Lissajous over the central screen area.
glm::vec2 bench_gaze(double t) {
    return {0.5f + 0.3f * static_cast<float>(std::sin(0.9 * t)), 0.5f + 0.2f * static_cast<float>(std::sin(1.3 * t + 0.5))};
}

} // namespace

int run_bench_lod(const Options& opt) {
    auto ctx = make_headless_context();
    const int w = opt.size_given ? opt.width : 640, h = opt.size_given ? opt.height : 360;
    TerrainScene scene(opt.dem.empty() ? synthetic_mars_tile() : load_dem(opt.dem), opt.lod);
    FrameRenderer fr(w, h);
    Overlay overlay;
    const int frames = opt.frames > 1 ? opt.frames : 20;
    const double duration_s = 10.0;
    struct Mode {
        const char* name;
        LodMode mode;
        bool strict;
    };
    const Mode modes[] = {{"full", LodMode::Full, false},
                          {"distance", LodMode::Distance, false},
                          {"gaze", LodMode::Gaze, false},
                          {"distance_strict", LodMode::Distance, true},
                          {"gaze_strict", LodMode::Gaze, true}};
    nlohmann::json out;
    out["bench"] = "lod";
    out["gl"] = ctx->describe();
    out["size"] = {w, h};
    out["frames"] = frames;
    out["flight_s"] = duration_s;
    out["tolerance_px"] = opt.lod.tolerance_px;
    out["fovea_deg"] = opt.lod.acuity.fovea_deg;
    out["max_gaze_levels"] = opt.lod.acuity.max_gaze_levels;
    out["level_error_m"] = scene.mesh().level_error_m;
    out["timing"] = "median wall ms of the terrain draw with glFinish; modes interleaved per frame";
    // Frames outer, modes inner: a host stall hits every mode alike.
    const size_t nm = std::size(modes);
    std::vector<std::vector<double>> ms(nm), tris(nm);
    std::vector<double> max_fovea(nm, 0.0), max_periph(nm, 0.0);
    std::vector<long> nodes_fovea(nm, 0);
    for (int f = 0; f < frames; ++f) {
        const double t = duration_s * f / std::max(1, frames - 1);
        const glm::vec2 g = bench_gaze(t);
        const Camera cam = scene.camera_at(t, static_cast<float>(w) / h);
        GazeView gv{cam, cam.ray_through(g.x, g.y), w, h};
        for (size_t k = 0; k < nm; ++k) {
            LodParams p = opt.lod;
            p.mode = modes[k].mode;
            p.strict = modes[k].strict;
            scene.set_lod(p);
            scene.prepare(gv);
            for (int r = 0; r <= opt.bench_repeats; ++r) {
                glFinish();
                const auto t0 = std::chrono::steady_clock::now();
                fr.draw_scene(scene, cam);
                glFinish();
                if (r > 0) ms[k].push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
            }
            tris[k].push_back(static_cast<double>(scene.selection().triangles));
            const LodError e = evaluate_lod_error(scene.selection(), scene.mesh(), gv, p.acuity.fovea_deg);
            max_fovea[k] = std::max(max_fovea[k], e.max_fovea_px);
            max_periph[k] = std::max(max_periph[k], e.max_periphery_px);
            nodes_fovea[k] += e.nodes_fovea;
            if (!opt.bench_images.empty() && f == frames / 2) {
                fr.copy_scene_to_output();
                write_png(opt.bench_images + "/lod_" + modes[k].name + ".png", read_framebuffer(fr.output()));
                scene.set_wireframe(true);
                fr.draw_scene(scene, cam);
                fr.copy_scene_to_output();
                fr.output().bind();
                add_gaze_markers(overlay, g, g, w, h);
                overlay.flush(w, h);
                write_png(opt.bench_images + "/lod_" + modes[k].name + "_wire.png", read_framebuffer(fr.output()));
                scene.set_wireframe(false);
            }
        }
    }
    for (size_t k = 0; k < nm; ++k) {
        const Spread sm = spread(ms[k]), st = spread(tris[k]);
        double tmean = 0;
        for (double x : tris[k]) tmean += x;
        tmean /= static_cast<double>(tris[k].size());
        out["modes"].push_back({{"name", modes[k].name}, {"triangles_median", st.median}, {"triangles_mean", tmean},
                                {"ms_median", sm.median}, {"ms_p25", sm.p25}, {"ms_p75", sm.p75},
                                {"max_error_fovea_px", max_fovea[k]}, {"max_error_periphery_px", max_periph[k]},
                                {"fovea_nodes_checked", nodes_fovea[k]}});
    }
    const auto& m = out["modes"];
    out["summary"] = {
        {"triangle_reduction_distance", m[0]["triangles_mean"].get<double>() / m[1]["triangles_mean"].get<double>()},
        {"triangle_reduction_gaze", m[0]["triangles_mean"].get<double>() / m[2]["triangles_mean"].get<double>()},
        {"time_ratio_gaze_vs_full", m[2]["ms_median"].get<double>() / m[0]["ms_median"].get<double>()},
        {"gaze_max_fovea_error_px", m[2]["max_error_fovea_px"]},
        {"triangle_reduction_gaze_strict", m[0]["triangles_mean"].get<double>() / m[4]["triangles_mean"].get<double>()},
        {"gaze_strict_max_fovea_error_px", m[4]["max_error_fovea_px"]}};
    std::cout << (opt.json ? out.dump(2) : out["summary"].dump(2)) << std::endl;
    return 0;
}

} // namespace fovea::render

// --bench dof: median cost and error against the accumulation reference for
// each DoF method on fixed scripted frames of both scenes.
#include "accum_reference.h"
#include "bench.h"
#include "frame_renderer.h"
#include "gl_context.h"
#include "metrics.h"
#include "png_io.h"
#include "readback.h"
#include "scenes.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

namespace fovea::render {

Spread spread(std::vector<double> v) {
    Spread s;
    if (v.empty()) return s;
    std::sort(v.begin(), v.end());
    auto q = [&](double p) {
        const double x = p * static_cast<double>(v.size() - 1);
        const size_t i = static_cast<size_t>(x);
        const double f = x - static_cast<double>(i);
        return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
    };
    s.median = q(0.5);
    s.p25 = q(0.25);
    s.p75 = q(0.75);
    return s;
}

namespace {

struct BenchFrame {
    const char* name;
    const char* scene;
    double t_s;
    glm::vec2 gaze;
    double aperture_m; // < 0: the scene's default
    const char* what;
};

// Fixed scripted frames: gaze at far, near and mid depths in the room (the
// near pole and box occlude in-focus surfaces), and two terrain frames
// that are mostly in focus.
const BenchFrame kFrames[] = {
    {"room_far", "room", 0.0, {0.50f, 0.36f}, -1, "focus on the back-wall painting; near pole and boxes blurred in front"},
    {"room_edge", "room", 0.0, {0.15f, 0.30f}, -1,
     "focus on the back wall beside the near pole: the fovea holds the pole's silhouette (depth discontinuity)"},
    {"room_near", "room", 0.0, {0.235f, 0.50f}, -1, "focus on the near pole; everything behind blurred"},
    {"room_mid", "room", 0.0, {0.70f, 0.60f}, -1, "focus on the table objects"},
    {"terrain_near", "terrain", 4.0, {0.45f, 0.85f}, -1, "focus on the foreground; the distance blurs"},
    {"room_far_f6", "room", 0.0, {0.50f, 0.36f}, 0.008,
     "mostly in focus: 8 mm aperture (f/6), only the near pole and boxes blur"},
    {"terrain_far_small", "terrain", 4.0, {0.50f, 0.35f}, 0.2,
     "mostly in focus: focus far ahead, 0.2 m aperture, only the foreground blurs"},
};

struct Method {
    const char* name;
    bool dof;
    DofSettings s;
};

std::vector<Method> methods() {
    auto seed = [](int k, bool tiles, bool prefilter = false, bool adaptive = false) {
        DofSettings s;
        s.prefilter = prefilter;
        s.adaptive_taps = adaptive;
        s.seed_pipeline = true;
        s.downsample = k;
        s.taps = 16;
        s.tile_skip = tiles;
        return s;
    };
    auto gather = [](int taps) {
        DofSettings s;
        s.seed_pipeline = false;
        s.taps = taps;
        return s;
    };
    return {{"pinhole", false, {}},
            {"seed_k8_16tap", true, seed(8, false)},
            {"seed_k4_16tap", true, seed(4, false)},
            {"seed_k8_16tap_skip", true, seed(8, true)},
            {"seed_k4_16tap_skip", true, seed(4, true)},
            {"seed_k4_16tap_mip", true, seed(4, false, true)},
            {"seed_k4_16tap_mip_skip", true, seed(4, true, true)},
            {"seed_k4_adaptive", true, seed(4, false, false, true)},
            {"seed_k4_adaptive_skip", true, seed(4, true, false, true)},
            {"seed_k4_adaptive2px_skip", true, [&] {
                 DofSettings s = seed(4, true, false, true);
                 s.tap_spacing_px = 2.0f;
                 return s;
             }()},
            {"seed_k4_adaptive_skip_packed", true, [&] {
                 DofSettings s = seed(4, true, false, true);
                 s.packed = true;
                 return s;
             }()},
            {"seed_k4_adaptive2px_skip_packed", true, [&] {
                 DofSettings s = seed(4, true, false, true);
                 s.tap_spacing_px = 2.0f;
                 s.packed = true;
                 return s;
             }()},
            {"seed_k4_adaptive_skip_half", true, [&] {
                 DofSettings s = seed(4, true, false, true);
                 s.half_res = true;
                 return s;
             }()},
            {"seed_k4_adaptive_skip_half_2px", true, [&] {
                 DofSettings s = seed(4, true, false, true);
                 s.half_res = true;
                 s.half_spacing_px = 2.0f;
                 return s;
             }()},
            {"gather_49tap_packed", true, [&] {
                 DofSettings s = gather(49);
                 s.packed = true;
                 return s;
             }()},
            {"gather_16tap", true, gather(16)},
            {"gather_49tap", true, gather(49)},
            {"gather_71tap", true, gather(71)}};
}

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

nlohmann::json error_json(const ErrorReport& e) {
    return {{"flip", e.frame.flip}, {"one_minus_ssim", e.frame.one_minus_ssim},
            {"fovea_flip", e.fovea.flip}, {"fovea_one_minus_ssim", e.fovea.one_minus_ssim}};
}

} // namespace

int run_bench_dof(const Options& opt) {
    auto ctx = make_headless_context();
    const int w = opt.size_given ? opt.width : 640, h = opt.size_given ? opt.height : 360;
    nlohmann::json out;
    out["bench"] = "dof";
    out["gl"] = ctx->describe();
    out["size"] = {w, h};
    out["repeats"] = opt.bench_repeats;
    out["fovea_deg"] = 5.0;
    out["timing"] = "median wall ms of the DoF passes with glFinish (scene render excluded, same for all); "
                    "methods interleaved round by round";
    FrameRenderer fr(w, h);
    std::unique_ptr<Scene> scenes[2];
    for (const BenchFrame& bf : kFrames) {
        if (!opt.bench_frames.empty() && ("," + opt.bench_frames + ",").find(std::string(",") + bf.name + ",") == std::string::npos)
            continue;
        Options so = opt;
        so.scene = bf.scene;
        auto& scene = scenes[so.scene == "terrain" ? 1 : 0];
        if (!scene) scene = make_scene(so);
        Lens lens = scene_lens(so);
        if (bf.aperture_m >= 0) lens.aperture_m = bf.aperture_m;
        Camera cam = scene->camera_at(bf.t_s, static_cast<float>(w) / h);
        GazeView gv{cam, cam.ray_through(bf.gaze.x, bf.gaze.y), w, h};
        scene->prepare(gv);
        fr.draw_scene(*scene, cam);
        const double focus = fr.focus_target(cam, bf.gaze, opt.focus_disk_deg);
        const double ppd = fr.px_per_deg(cam);
        const Disk fovea{bf.gaze.x * w, bf.gaze.y * h, 5.0 * ppd};
        AccumOptions ao;
        ao.ppd = ppd;
        ao.max_samples = opt.reference_samples; // 1024: large near-focus blurs converge slowly
        AccumResult ref = accumulate_reference(*scene, cam, lens, focus, w, h, ao);
        fr.draw_scene(*scene, cam); // the reference reused GL state; redraw the pinhole frame
        nlohmann::json jf;
        jf["name"] = bf.name;
        jf["scene"] = bf.scene;
        jf["what"] = bf.what;
        jf["gaze"] = {bf.gaze.x, bf.gaze.y};
        jf["focus_m"] = focus;
        jf["aperture_m"] = lens.aperture_m;
        jf["ppd"] = ppd;
        jf["reference"] = {{"samples", ref.samples}, {"converged", ref.converged},
                           {"threshold_flip", ao.threshold_flip}, {"last_doubling_flip", ref.last_delta_flip},
                           {"ms_total", ref.ms}, {"ms_per_sample", ref.ms / std::max(1, ref.samples)}};
        if (!opt.bench_images.empty()) write_png(opt.bench_images + "/" + bf.name + "_reference.png", ref.image);
        // Timing rounds interleave the methods, so a host stall hits them all
        // alike instead of one method's block of repeats.
        const auto ms = methods();
        std::vector<std::vector<double>> times(ms.size());
        auto run_method = [&](const Method& m) {
            return m.dof ? fr.apply_dof(cam, lens, focus, m.s) : (fr.copy_scene_to_output(), DofStats{});
        };
        for (int r = 0; r <= opt.bench_repeats; ++r) // round 0 warms up
            for (size_t k = 0; k < ms.size(); ++k) {
                glFinish();
                const auto t0 = std::chrono::steady_clock::now();
                run_method(ms[k]);
                glFinish();
                if (r > 0) times[k].push_back(ms_since(t0));
            }
        for (size_t k = 0; k < ms.size(); ++k) {
            const Method& m = ms[k];
            const DofStats st = run_method(m);
            const Image img = read_framebuffer(fr.output());
            const ErrorReport err = compare_images(ref.image, img, ppd, fovea);
            const Spread sp = spread(times[k]);
            nlohmann::json jm = error_json(err);
            jm["name"] = m.name;
            jm["ms_median"] = sp.median;
            jm["ms_p25"] = sp.p25;
            jm["ms_p75"] = sp.p75;
            if (m.dof && m.s.tile_skip) {
                jm["tiles_blurred"] = st.tiles_blurred;
                jm["tiles_total"] = st.tiles_total;
                jm["near_pass"] = st.near_pass;
            }
            jf["methods"].push_back(jm);
            if (!opt.bench_images.empty())
                write_png(opt.bench_images + "/" + bf.name + "_" + m.name + ".png", img);
        }
        out["frames"].push_back(jf);
        std::fprintf(stderr, "bench dof: %s done (reference %d samples)\n", bf.name, ref.samples);
    }
    // Summary against the targets, over all frames (means).
    auto mean_of = [&](const char* method, const char* key) {
        double s = 0;
        int n = 0;
        for (const auto& f : out["frames"])
            for (const auto& m : f["methods"])
                if (m["name"] == method) {
                    s += m[key].get<double>();
                    ++n;
                }
        return n ? s / n : 0.0;
    };
    nlohmann::json sum;
    for (const Method& m : methods())
        sum["mean_over_frames"][m.name] = {{"ms_median", mean_of(m.name, "ms_median")},
                                           {"flip", mean_of(m.name, "flip")},
                                           {"fovea_flip", mean_of(m.name, "fovea_flip")},
                                           {"one_minus_ssim", mean_of(m.name, "one_minus_ssim")},
                                           {"fovea_one_minus_ssim", mean_of(m.name, "fovea_one_minus_ssim")}};
    for (const char* seed : {"seed_k8_16tap", "seed_k4_16tap", "seed_k4_16tap_mip", "seed_k4_adaptive", "seed_k4_adaptive_skip",
                             "seed_k4_adaptive2px_skip", "seed_k4_adaptive_skip_packed",
                             "seed_k4_adaptive2px_skip_packed", "seed_k4_adaptive_skip_half",
                             "seed_k4_adaptive_skip_half_2px", "gather_49tap_packed"})
        sum["seed_vs_gather49"][seed] = {{"cost_ratio", mean_of(seed, "ms_median") / mean_of("gather_49tap", "ms_median")},
                                         {"flip_ratio", mean_of(seed, "flip") / mean_of("gather_49tap", "flip")},
                                         {"fovea_flip_ratio", mean_of(seed, "fovea_flip") / mean_of("gather_49tap", "fovea_flip")}};
    for (const auto& f : out["frames"]) {
        double base = 0, tiles = 0, fb = 0, ft = 0;
        for (const auto& m : f["methods"]) {
            if (m["name"] == "seed_k8_16tap") { base = m["ms_median"]; fb = m["flip"]; }
            if (m["name"] == "seed_k8_16tap_skip") { tiles = m["ms_median"]; ft = m["flip"]; }
        }
        sum["tile_skip_k8"][f["name"].get<std::string>()] = {{"speedup", tiles > 0 ? base / tiles : 0.0},
                                                            {"flip_delta", ft - fb}};
    }
    out["summary"] = sum;
    std::cout << (opt.json ? out.dump(2) : out["summary"].dump(2)) << std::endl;
    return 0;
}

} // namespace fovea::render

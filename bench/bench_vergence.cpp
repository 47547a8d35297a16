// fovea-bench-vergence: depth error of each vergence method against truth.
// A 500 Hz stream of 600 ms fixations alternates between a target at the
// test depth (on the midline, as the reference Monte Carlo) and a distractor
// at a random depth (0.3-3 m) and direction (+-10 deg), so a temporal filter
// pays for its lag. Each eye's ray gets independent white Gaussian angular
// noise (horizontal and vertical) per sample; rays are projected onto the
// screen plane and fed to the Vergence3D stage as a tracker would. Scored:
// test-depth fixation samples from settle_ms after target onset. Errors use
// the depth from the cyclopean eye; flagged (parallel/diverging) samples are
// scored at their clamped depth and counted in flagged_pct. median_settle_ms:
// time from target onset until the depth stays within 10 % of the truth for
// 50 ms (600 = never within the fixation).
// Options: --fixations N (60) --settle-ms MS (100) --seed N (1) --json
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "bench_common.h"
#include "vergence.h"

namespace {

using fovea::V3;
using nlohmann::json;

struct Result { std::vector<double> err, signed_err, settle_ms; size_t flagged = 0, n = 0; double ns = 0; };

} // namespace

int main(int argc, char** argv) {
    fovea::bench::Args a(argc, argv, {"json", "fixations", "settle-ms", "seed"});
    const int fix = int(a.num("fixations", 60));
    const double settle_ms = a.num("settle-ms", 100);
    if (fix < 1 || fix > 100000 || !(settle_ms >= 0 && settle_ms < 600)) fovea::bench::Args::fail("--fixations or --settle-ms out of range");
    const double rate = 500, ipd = 0.063;
    fovea::ViewGeometry geo; // 1920x1080, 0.53x0.30 m at 0.65 m
    const double depths[] = {0.3, 0.5, 1.0, 2.0, 3.0};
    const double noises[] = {0.25, 0.5, 1.0};
    const struct { const char* name; fovea::VergenceMethod m; } methods[] = {
        {"screen_disparity", fovea::VergenceMethod::ScreenDisparity},
        {"ray_midpoint", fovea::VergenceMethod::RayMidpoint},
        {"filtered", fovea::VergenceMethod::Filtered}};

    json out = fovea::bench::run_info("vergence");
    out["setup"] = {{"ipd_m", ipd}, {"rate_hz", rate}, {"fixation_ms", 600}, {"settle_ms", settle_ms},
                    {"test_fixations", fix}, {"screen_distance_m", geo.distance_m}, {"max_depth_m", 10.0}};
    const fovea::VergenceParams defaults;
    out["filtered_filter"] = {{"direction_1euro", {{"mincutoff_hz", defaults.direction_filter.mincutoff_hz}, {"beta", defaults.direction_filter.beta}}},
                              {"vergence_1euro", {{"mincutoff_hz", defaults.vergence_filter.mincutoff_hz}, {"beta", defaults.vergence_filter.beta}}}};
    for (const auto& m : methods) {
        for (double sigma : noises) {
            for (double Z : depths) {
                std::mt19937_64 rng(uint64_t(a.num("seed", 1)) * 7919 + uint64_t(Z * 100) + uint64_t(sigma * 1000));
                std::normal_distribution<double> n(0, sigma);
                std::uniform_real_distribution<double> u(0, 1);
                fovea::VergenceParams p;
                p.method = m.m;
                p.geometry = geo;
                p.ipd_m = ipd;
                fovea::Vergence3D stage(p);
                Result r;
                const int per = int(0.6 * rate), settle = int(settle_ms * 1e-3 * rate);
                // Generate the stream first, then time the stage over all of it.
                std::vector<fovea_gaze_sample> in;
                std::vector<double> truth;   // true depth
                std::vector<uint8_t> scored; // test fixation, after settle
                uint64_t k = 0;
                for (int f = 0; f < 2 * fix; ++f) {
                    const bool test = f % 2 == 0;
                    V3<double> target;
                    if (test) {
                        target = {0, 0, -Z};
                    } else {
                        const double dz = 0.3 + 2.7 * u(rng), az = (u(rng) * 20 - 10) * fovea::kDeg, el = (u(rng) * 20 - 10) * fovea::kDeg;
                        target = {dz * std::sin(az) * std::cos(el), dz * std::sin(el), -dz * std::cos(az) * std::cos(el)};
                    }
                    for (int i = 0; i < per; ++i, ++k) {
                        fovea_gaze_sample g{};
                        g.h.type = FOVEA_REC_GAZE;
                        g.h.seq = k;
                        g.h.t_host_ns = int64_t(double(k) / rate * 1e9);
                        g.h.t_device_ns = FOVEA_TIME_NONE;
                        for (int e = 0; e < 2; ++e) {
                            const V3<double> o{(e == 0 ? -0.5 : 0.5) * ipd, 0, 0};
                            const V3<double> d = fovea::normalized(target - o);
                            const double yaw = std::atan2(d.x, -d.z) + n(rng) * fovea::kDeg;
                            const double pitch = std::asin(d.y) + n(rng) * fovea::kDeg;
                            const V3<double> dn{std::cos(pitch) * std::sin(yaw), std::sin(pitch), -std::cos(pitch) * std::cos(yaw)};
                            const double s = -geo.distance_m / dn.z; // meet the screen plane
                            const V3<double> sp = o + dn * s;
                            g.eye[e].x_px = float(geo.width_px / 2 + sp.x * geo.width_px / geo.width_m);
                            g.eye[e].y_px = float(geo.height_px / 2 - sp.y * geo.height_px / geo.height_m);
                            g.eye[e].valid = FOVEA_EYE_GAZE;
                        }
                        in.push_back(g);
                        truth.push_back(glm::length(target));
                        scored.push_back(test && i >= settle);
                    }
                }
                // Keep only what is scored, so the timing is the stage, not page faults.
                std::vector<float> depth(in.size());
                std::vector<uint16_t> flags(in.size());
                std::vector<uint8_t> ok(in.size());
                fovea_gaze3d o3;
                const double t0 = fovea::bench::cpu_ns();
                for (size_t i = 0; i < in.size(); ++i) {
                    ok[i] = stage.push(in[i], nullptr, o3);
                    depth[i] = o3.depth_m;
                    flags[i] = o3.h.flags;
                }
                const double t_ns = fovea::bench::cpu_ns() - t0;
                // Settling: per test fixation, time from target onset until the
                // depth stays within 10 % of the truth for 50 ms.
                for (int f = 0; f < 2 * fix; f += 2) {
                    const size_t a0 = size_t(f) * size_t(per);
                    int run = 0;
                    double settle = NAN;
                    for (int i = 0; i < per; ++i) {
                        const size_t k2 = a0 + size_t(i);
                        run = ok[k2] && std::fabs(depth[k2] - truth[k2]) < 0.1 * truth[k2] ? run + 1 : 0;
                        if (run >= int(0.05 * rate)) {
                            settle = (i - run + 1) * 1e3 / rate;
                            break;
                        }
                    }
                    r.settle_ms.push_back(std::isfinite(settle) ? settle : 600.0); // never: whole fixation
                }
                for (size_t i = 0; i < in.size(); ++i) {
                    if (!scored[i] || !ok[i]) continue;
                    ++r.n;
                    if (flags[i] & FOVEA_G3D_DEPTH_FLAGGED) ++r.flagged;
                    r.err.push_back(std::fabs(depth[i] - truth[i]));
                    r.signed_err.push_back(depth[i] - truth[i]);
                }
                r.ns = t_ns / double(k);
                json row = {{"depth_m", Z}, {"noise_deg", sigma},
                            {"median_abs_error_m", fovea::bench::median(r.err)},
                            {"p90_abs_error_m", fovea::bench::percentile(r.err, 90)},
                            {"median_bias_m", fovea::bench::median(r.signed_err)},
                            {"flagged_pct", 100.0 * double(r.flagged) / double(std::max<size_t>(1, r.n))},
                            {"median_settle_ms", fovea::bench::median(r.settle_ms)},
                            {"samples", r.n}, {"ns_per_sample", r.ns}};
                out["methods"][m.name].push_back(row);
            }
        }
    }
    out["reference_midpoint_0.5deg"] = {{"0.3", 0.012}, {"0.5", 0.033}, {"1.0", 0.13}, {"2.0", 0.52}, {"3.0", 1.12}};
    std::printf("%s\n", out.dump(1).c_str());
    return 0;
}

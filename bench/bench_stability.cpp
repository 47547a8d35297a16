// fovea-bench-stability: number of adversarial inputs tried against every
// stage and invariant violations found (target: >= 1e7 inputs, 0
// violations), plus the drift of 1e8 incremental quaternion updates in float
// and double. Options: --inputs N (1e7) --quat-steps N (1e8) --seed N --json
#include <cstdio>

#include "bench_common.h"
#include "stability_harness.h"

int main(int argc, char** argv) {
    fovea::bench::Args a(argc, argv, {"json", "inputs", "quat-steps", "seed"});
    const double n = a.num("inputs", 1e7), q = a.num("quat-steps", 1e8);
    if (!(n >= 1 && n <= 1e10 && q >= 0 && q <= 1e10)) fovea::bench::Args::fail("--inputs or --quat-steps out of range");
    nlohmann::json out = fovea::bench::run_info("stability");
    const double t0 = fovea::bench::now_ns();
    const auto r = fovea::stress::run(uint64_t(n), uint64_t(a.num("seed", 1)));
    out["inputs"] = r.inputs;
    out["violations"] = r.violations;
    out["examples"] = r.examples;
    out["seconds"] = (fovea::bench::now_ns() - t0) * 1e-9;
    for (int dbl = 0; dbl < 2; ++dbl) {
        double ne, ae;
        const double t1 = fovea::bench::now_ns();
        if (dbl) fovea::stress::quaternion_drift<double>(uint64_t(q), ne, ae);
        else fovea::stress::quaternion_drift<float>(uint64_t(q), ne, ae);
        out["quaternion"][dbl ? "double" : "float"] = {{"steps", uint64_t(q)}, {"norm_error", ne}, {"angle_error_deg", ae},
                                                      {"ns_per_update", (fovea::bench::now_ns() - t1) / std::max(1.0, q)}};
    }
    std::printf("%s\n", out.dump(1).c_str());
    return r.violations == 0 ? 0 : 1;
}

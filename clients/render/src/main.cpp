// fovea-view: Fovea's reference renderer (see docs/renderer.md).
#include "bench.h"
#include "options.h"
#include "viewer.h"

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
    using namespace fovea::render;
    Options o;
    int rc = 0;
    if (!parse_options(argc, argv, o, rc)) return rc;
    try {
        if (o.bench == "dof") return run_bench_dof(o);
        if (o.bench == "lod") return run_bench_lod(o);
        if (o.bench == "effects") return run_bench_effects(o);
        return run_viewer(o);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea-view: %s\n", e.what());
        return 1;
    }
}

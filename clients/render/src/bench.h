// Benchmarks (not tests): print JSON to stdout. See docs/renderer.md.
#pragma once

#include "options.h"

namespace fovea::render {

int run_bench_dof(const Options& o);
int run_bench_lod(const Options& o);
int run_bench_effects(const Options& o);

// Median and quartiles of a sample (copied; the input is left alone).
struct Spread {
    double median = 0, p25 = 0, p75 = 0;
};
Spread spread(std::vector<double> v);

} // namespace fovea::render

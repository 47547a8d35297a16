// fovea-bench-throughput (run as `fovea bench throughput`).
#include <unistd.h>

#include <climits>
#include <cstdio>

#include <CLI/CLI.hpp>

#include "throughput.h"

int main(int argc, char** argv) {
    CLI::App app{"samples/s through the stage graph, writer cost vs readers, instructions per sample"};
    fovea::bench::GraphRateOptions g;
    fovea::bench::WriterCostOptions w;
    bool json = false, no_pin = false, no_callgrind = false;
    std::string phase;
    app.add_flag("--json", json, "one JSON line");
    app.add_option("--samples", g.samples, "samples per round")->check(CLI::Range(1, 100'000'000));
    app.add_option("--rounds", g.rounds, "rounds (the rate is their median)")->check(CLI::Range(1, 1000));
    app.add_option("--readers", w.readers, "reader counts of the writer-cost sweep");
    app.add_option("--seconds", w.seconds, "seconds per reader count")->check(CLI::Range(0.1, 600.0));
    std::string keep_awake;
    fovea::bench::add_keep_awake_option(app, keep_awake, "the writer-cost sweep");
    app.add_flag("--no-pin", no_pin, "do not pin the graph phase to CPU 0");
    app.add_flag("--no-callgrind", no_callgrind, "skip the instruction counts");
    app.add_option("--phase", phase, "(internal, for callgrind) run one phase: graph|publish")
        ->check(CLI::IsMember({"graph", "publish"}));
    CLI11_PARSE(app, argc, argv);
    g.pin = !no_pin;
    w.keep_awake = fovea::bench::resolve_keep_awake(keep_awake);
    try {
        if (!phase.empty()) { // one measured run, nothing else
            g.graph = phase == "graph";
            fovea::bench::graph_rate(g);
            return 0;
        }
        nlohmann::json out;
        out["bench"] = "throughput";
        // Each figure twice, 1.1's counted wakes and 1.0's wake per publish,
        // side by side in one run (this VM's speed drifts between runs).
        fovea::bench::GraphRateOptions old = g, p = g, p_old = g;
        old.unannounced_wake_ns = p_old.unannounced_wake_ns = 0;
        p.graph = p_old.graph = false;
        out["graph"] = fovea::bench::graph_rate(g);
        out["graph_wake_every_publish"] = fovea::bench::graph_rate(old);
        out["publish_only"] = fovea::bench::graph_rate(p);
        out["publish_only_wake_every_publish"] = fovea::bench::graph_rate(p_old);
        out["writer_cost"] = fovea::bench::writer_cost(w);
        fovea::bench::WriterCostOptions paced = w;
        paced.paced = true;
        out["writer_cost_paced"] = fovea::bench::writer_cost(paced);
        if (!no_callgrind) {
            char self[PATH_MAX] = {};
            ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
            out["callgrind"] = n > 0 ? fovea::bench::callgrind_figures(std::string(self, size_t(n)))
                                     : nlohmann::json{{"skipped", "cannot read /proc/self/exe"}};
        }
        std::puts(json ? out.dump().c_str() : out.dump(2).c_str());
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea-bench-throughput: %s\n", e.what());
        return 1;
    }
}

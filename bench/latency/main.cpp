// fovea-bench-latency (run as `fovea bench latency`).
#include <CLI/CLI.hpp>

#include "latency.h"

int main(int argc, char** argv) {
    CLI::App app{"publish -> observe latency over shm (wait, spin), UDP and LSL; writer cost vs readers"};
    fovea::bench::LatencyOptions lo;
    fovea::bench::ReaderOptions ro;
    bool no_pin = false;
    app.add_flag("--json", lo.json, "one JSON line");
    app.add_option("--seconds", lo.seconds, "seconds per phase")->check(CLI::Range(0.5, 600.0));
    app.add_option("--rate", lo.rate_hz, "tracker rate, Hz")->check(CLI::Range(10.0, 10000.0));
    app.add_option("--readers", lo.readers, "only this reader count in the writer-cost sweep")->check(CLI::Range(1, 256));
    app.add_flag("--no-pin", no_pin, "do not pin the spinning-reader phase to its own core");
    std::string keep_awake;
    fovea::bench::add_keep_awake_option(app, keep_awake, "the wait, UDP, LSL and floor phases");
    auto* reader = app.add_option("--reader", ro.mode, "(internal) run one reader: shm_wait|shm_spin|shm_paced|udp");
    app.add_option("--runtime-dir", ro.runtime_dir, "(internal) daemon runtime folder for --reader");
    app.add_option("--port", ro.port, "(internal) daemon UDP port for --reader");
    CLI11_PARSE(app, argc, argv);
    lo.pin = !no_pin;
    lo.keep_awake = fovea::bench::resolve_keep_awake(keep_awake);
    if (*reader) {
        ro.seconds = lo.seconds;
        return fovea::bench::run_reader(ro);
    }
    return fovea::bench::run_latency(lo);
}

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
    app.add_flag("--keep-awake", lo.keep_awake,
                 "during the wait, UDP and LSL phases, a SCHED_IDLE spinner per CPU keeps idle vCPUs from adding their wake-up cost");
    auto* reader = app.add_option("--reader", ro.mode, "(internal) run one reader: shm_wait|shm_spin|shm_paced|udp");
    app.add_option("--runtime-dir", ro.runtime_dir, "(internal) daemon runtime folder for --reader");
    app.add_option("--port", ro.port, "(internal) daemon UDP port for --reader");
    CLI11_PARSE(app, argc, argv);
    lo.pin = !no_pin;
    if (*reader) {
        ro.seconds = lo.seconds;
        return fovea::bench::run_reader(ro);
    }
    return fovea::bench::run_latency(lo);
}

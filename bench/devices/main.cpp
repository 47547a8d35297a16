// fovea-bench-devices [--json] [--records N] [--samples N] [--rate HZ] [--keep-awake]
// (`fovea bench devices --json`). Measurements, not tests: medians and p99.
#include <iostream>

#include <CLI/CLI.hpp>

#include "bench_devices.h"
#include "subprocess.h"

int main(int argc, char** argv) {
    CLI::App app{"decode cost per record and emulator->client latency through a pty"};
    bool json = false;
    int records = 200000, samples = 2000;
    double rate = 500;
    std::string keep_awake;
    app.add_flag("--json", json, "print JSON (always JSON; the flag is accepted for `fovea bench`)");
    app.add_option("--records", records, "records per codec pass");
    app.add_option("--samples", samples, "latency samples per path");
    app.add_option("--rate", rate, "records per second written into the pty");
    fovea::bench::add_keep_awake_option(app, keep_awake, "every latency path");
    CLI11_PARSE(app, argc, argv);
    const std::string dir = fovea::bench::self_dir(); // fovead lives beside this program
    nlohmann::json out;
    out["bench"] = "devices";
    out["decode"] = fovea::bench::decode_cost(records);
    out["latency"] = fovea::bench::pty_latency(samples, rate, dir, fovea::bench::resolve_keep_awake(keep_awake));
    std::cout << out.dump(2) << std::endl;
    return 0;
}

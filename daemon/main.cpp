// fovead: the Fovea daemon.
#include <signal.h>

#include <cstdio>

#include <CLI/CLI.hpp>

#include "config_check.h"
#include "config_error.h"
#include "daemon.h"
#include "device_set.h"
#include "log.h"
#include "runtime_dir.h"

namespace {

// --check-config: every error on its own line (stderr), exit 2 if any.
int check_config(const std::string& file, const std::string& runtime_flag) {
    fovea::ConfigCheck c = fovea::check_config(file, fovea::resolve_runtime_dir(runtime_flag));
    const std::string name = file.empty() ? "<built-in defaults>" : file;
    for (const auto& w : c.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    for (const auto& e : c.errors) std::fprintf(stderr, "error: %s\n", e.c_str());
    if (c.errors.empty()) {
        std::printf("%s: ok (%zu device%s)\n", name.c_str(), c.devices, c.devices == 1 ? "" : "s");
        return 0;
    }
    std::fprintf(stderr, "%s: %zu error%s%s; fovead would refuse to start\n", name.c_str(), c.errors.size(),
                 c.errors.size() == 1 ? "" : "s", c.complete ? "" : " (more may follow the last one)");
    return 2;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"fovead: eye-tracking middleware daemon"};
    std::string config, runtime, check_file;
    bool verbose = false, quiet = false;
    app.add_option("-c,--config", config, "TOML configuration file (default: synthetic tracker)");
    app.add_option("-r,--runtime-dir", runtime,
                   "runtime folder (default $FOVEA_RUNTIME_DIR, $XDG_RUNTIME_DIR/fovea, /run/fovea)");
    CLI::Option* check = app.add_option("--check-config", check_file,
                                        "list every error the daemon would refuse at start in FILE (default: "
                                        "--config), exit 2 if any")
                             ->expected(0, 1);
    app.add_flag("-v,--verbose", verbose, "debug logging");
    app.add_flag("-q,--quiet", quiet, "errors and warnings only");
    CLI11_PARSE(app, argc, argv);
    if (verbose) fovea::log_level() = fovea::LogLevel::Debug;
    if (quiet) fovea::log_level() = fovea::LogLevel::Warn;

    // Block the signals every thread would otherwise receive; the main loop
    // reads them from a signalfd.
    fovea::block_daemon_signals();
    signal(SIGPIPE, SIG_IGN);

    try {
        if (*check) return check_config(check_file.empty() ? config : check_file, runtime);
        fovea::DaemonOptions opt;
        opt.config_path = config;
        opt.runtime_dir = fovea::prepare_runtime_dir(fovea::resolve_runtime_dir(runtime));
        fovea::Daemon d(opt);
        return d.run();
    } catch (const fovea::ConfigError& e) {
        fovea::log_error("configuration error: {} (fovead --check-config lists every error)", e.what());
        return 2;
    } catch (const std::exception& e) {
        fovea::log_error("{}", e.what());
        return 1;
    }
}

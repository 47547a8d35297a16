// fovead: the Fovea daemon.
#include <signal.h>

#include <cstdio>

#include <CLI/CLI.hpp>

#include "config_error.h"
#include "daemon.h"
#include "device_set.h"
#include "log.h"

int main(int argc, char** argv) {
    CLI::App app{"fovead: eye-tracking middleware daemon"};
    std::string config, runtime;
    bool check = false, verbose = false, quiet = false;
    app.add_option("-c,--config", config, "TOML configuration file (default: synthetic tracker)");
    app.add_option("-r,--runtime-dir", runtime,
                   "runtime folder (default $FOVEA_RUNTIME_DIR, $XDG_RUNTIME_DIR/fovea, /run/fovea)");
    app.add_flag("--check-config", check, "validate the configuration and exit");
    app.add_flag("-v,--verbose", verbose, "debug logging");
    app.add_flag("-q,--quiet", quiet, "errors and warnings only");
    CLI11_PARSE(app, argc, argv);
    if (verbose) fovea::log_level() = fovea::LogLevel::Debug;
    if (quiet) fovea::log_level() = fovea::LogLevel::Warn;

    // Block the signals every thread would otherwise receive; the main loop
    // reads them from a signalfd.
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    signal(SIGPIPE, SIG_IGN);

    try {
        if (check) {
            fovea::DaemonConfig cfg = config.empty() ? fovea::parse_config("", "<built-in defaults>")
                                                     : fovea::load_config(config);
            fovea::build_devices(cfg); // every driver validates its own options
            std::printf("%s: ok (%zu device%s)\n", cfg.source.c_str(), cfg.devices.size(),
                        cfg.devices.size() == 1 ? "" : "s");
            return 0;
        }
        fovea::DaemonOptions opt;
        opt.config_path = config;
        opt.runtime_dir = fovea::prepare_runtime_dir(fovea::resolve_runtime_dir(runtime));
        fovea::Daemon d(opt);
        return d.run();
    } catch (const fovea::ConfigError& e) {
        std::fprintf(stderr, "fovead: configuration error: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovead: %s\n", e.what());
        return 1;
    }
}

// fovea: the user CLI for a running fovead.
#include <cstdio>
#include <cstring>
#include <string_view>

#include "commands.h"

namespace {

struct Command {
    std::string_view name;
    int (*run)(const fovea::cli::Args&);
    std::string_view help;
};

const Command kCommands[] = {
    {"status", fovea::cli::cmd_status, "daemon, devices, streams, stages and UDP state"},
    {"devices", fovea::cli::cmd_devices, "devices with capabilities and state"},
    {"streams", fovea::cli::cmd_streams, "streams [--udp HOST[:PORT]] [--json]: every stream (name, record, state, published, demand)"},
    {"tail", fovea::cli::cmd_tail, "tail STREAM [--udp HOST[:PORT]] [--json] [--count N] [--seconds S]: live records"},
    {"calibrate", fovea::cli::cmd_calibrate, "calibrate [--points 5|9|13] [--dwell-ms N] [--settle-ms N] [--no-apply] | --clear"},
    {"validate", fovea::cli::cmd_validate, "validate [--points 5|9|13] [--dwell-ms N] [--settle-ms N]: accuracy and precision"},
    {"seat", fovea::cli::cmd_seat, "seat status|acquire|move P R|burst P R|neutral|stop|watch [--seat NAME] [--hold S]: the motion seat"},
    {"decode", fovea::cli::cmd_decode, "decode DEVICE [options] < raw: device bytes as JSON (docs/decode.md)"},
    {"probe", fovea::cli::cmd_probe, "probe DEVICE [key=value ...]: capabilities claimed vs delivered"},
    {"record", fovea::cli::cmd_record, "record OUT.xdf [STREAM,...] [--seconds S]: streams to XDF (docs/sessions.md)"},
    {"replay", fovea::cli::cmd_replay, "replay SESSION.xdf [--speed N|--fast] [--loop] [--keep]: a recording as live streams"},
    {"lsl", fovea::cli::cmd_lsl, "lsl STREAM[,STREAM...] [--seconds S]: LSL outlets (docs/sessions.md)"},
    {"doctor", fovea::cli::cmd_doctor, "doctor [--config FILE]: daemon, groups, runtime folder, devices, each with the fix"},
    {"plot", fovea::cli::cmd_plot, "plot scanpath|scanpath2d|heatmap SESSION.xdf -o PNG [--image IMG]: figures (Python)"},
    {"compare", fovea::cli::cmd_compare, "compare A.xdf B.xdf [--json]: MultiMatch and string-edit similarity (Python)"},
    {"bench", fovea::cli::cmd_bench, "bench NAME [--json] ...: runs fovea-bench-NAME (latency, ...)"},
};

void usage(FILE* out) {
    std::fprintf(out, "usage: fovea [--runtime-dir DIR] COMMAND [ARGS]\n\ncommands:\n");
    for (const Command& c : kCommands)
        std::fprintf(out, "  %-10.*s %.*s\n", int(c.name.size()), c.name.data(), int(c.help.size()), c.help.data());
    std::fprintf(out, "\nEvery command also takes --runtime-dir DIR (default $FOVEA_RUNTIME_DIR,\n"
                      "$XDG_RUNTIME_DIR/fovea, /run/fovea).\n");
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 2 || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "--help")) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    fovea::cli::Args args(argv + 2, argv + argc);
    for (const Command& c : kCommands)
        if (c.name == argv[1]) return c.run(args);
    std::fprintf(stderr, "fovea: unknown command '%s'\n\n", argv[1]);
    usage(stderr);
    return 2;
}

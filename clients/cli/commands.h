// The `fovea` CLI: one file per subcommand, registered in main.cpp's table.
#pragma once

#include <string>
#include <vector>

namespace fovea::cli {

using Args = std::vector<std::string>; // arguments after the subcommand name

int cmd_status(const Args& a);
int cmd_devices(const Args& a);
int cmd_streams(const Args& a);
int cmd_tail(const Args& a);
int cmd_bench(const Args& a);
int cmd_doctor(const Args& a); // what stands between this user and a working setup
int cmd_calibrate(const Args& a);
int cmd_validate(const Args& a);
int cmd_seat(const Args& a); // the motion seat: status, lease, moves, watch
int cmd_decode(const Args& a); // runs fovea-decode
int cmd_probe(const Args& a);  // runs fovea-probe
int cmd_plot(const Args& a);    // runs fovea-plot (Python): scanpath figures of a recording
int cmd_compare(const Args& a); // runs fovea-compare (Python): MultiMatch of two recordings
int cmd_record(const Args& a); // XDF recording (docs/sessions.md)
int cmd_replay(const Args& a); // a recording through a replay daemon
int cmd_lsl(const Args& a);    // LSL outlets for streams
int cmd_bench_reader(const Args& a); // internal: one reader process of `bench latency`

// Directory of the running executable (to find fovea-bench-*).
std::string self_dir();

} // namespace fovea::cli

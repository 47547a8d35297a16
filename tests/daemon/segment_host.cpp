// fovea-test-segment-host DIR: the daemon's own Segment, as a 1.1 daemon lays
// it out, with two streams beyond the classic seven ("gaze@hmd", and
// "seat.state" of a type 1.0 does not know). Publishes gaze records 0..9 on
// "gaze" (x_norm = seq / 16) and on "gaze@hmd" (x_norm = 0.5 + seq / 16),
// marks the segment running, prints "ready" and holds it until stdin closes.
// A line "gaze T" on stdin publishes one more gaze record stamped T (ns,
// CLOCK_MONOTONIC) and answers "published W", W the FUTEX_WAKE calls that
// publish made on the gaze stream's word (0 or 1: the daemon's own view of
// whether a reader announced a sleep in the wait file). For the test that runs
// protocol 1.0's own Python client against it, and the Python wait tests.
#include <cstdio>
#include <cstring>

#include "segment.h"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: fovea-test-segment-host RUNTIME_DIR\n");
        return 2;
    }
    try {
        auto specs = fovea::classic_streams();
        specs.push_back({"gaze@hmd", FOVEA_REC_GAZE, sizeof(fovea_gaze_sample), 64});
        specs.push_back({"seat.state", 200, 96, 64});
        fovea::Segment seg(argv[1], specs);
        const fovea::StreamId hmd = *seg.find("gaze@hmd"), seat = *seg.find("seat.state");
        for (uint64_t k = 0; k < 10; ++k) {
            fovea_gaze_sample g{};
            g.h.t_host_ns = int64_t(k);
            g.eye[0].x_norm = float(k) / 16;
            g.eye[0].valid = FOVEA_EYE_GAZE;
            seg.publish(FOVEA_STREAM_GAZE, &g);
            g.eye[0].x_norm = 0.5f + float(k) / 16;
            seg.publish(hmd, &g);
            uint8_t rec[96] = {};
            seg.publish(seat, rec);
        }
        seg.mark_running();
        std::printf("ready\n");
        std::fflush(stdout);
        char line[128];
        while (std::fgets(line, sizeof line, stdin)) {
            long long t = 0;
            if (std::sscanf(line, "gaze %lld", &t) != 1) continue;
            fovea_gaze_sample g{};
            g.h.t_host_ns = t;
            g.eye[0].valid = FOVEA_EYE_GAZE;
            const uint64_t before = seg.wake_calls(FOVEA_STREAM_GAZE);
            seg.publish(FOVEA_STREAM_GAZE, &g);
            std::printf("published %llu\n", (unsigned long long)(seg.wake_calls(FOVEA_STREAM_GAZE) - before));
            std::fflush(stdout);
        }
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea-test-segment-host: %s\n", e.what());
        return 1;
    }
}

// Ground truth next to the emulator's output: one JSON object per emitted
// record (emulator CLOCK_MONOTONIC time when its last byte was written;
// for serial devices also t_first_ns, when its first byte was complete on
// the line; record counter, and the model values it encodes), so accuracy
// benchmarks can compare what the daemon published against what was true.
#pragma once

#include <cstdio>
#include <string>

#include "observer.h"

namespace fovea::sim {

class TruthWriter {
public:
    explicit TruthWriter(const std::string& path) {
        if (!path.empty()) f_ = std::fopen(path.c_str(), "w");
    }
    ~TruthWriter() {
        if (f_) std::fclose(f_);
    }
    TruthWriter(const TruthWriter&) = delete;
    TruthWriter& operator=(const TruthWriter&) = delete;
    bool enabled() const { return f_ != nullptr; }
    void gaze(int64_t t_ns, uint64_t seq, const Truth& tr, int64_t t_first_ns = -1) {
        if (!f_) return;
        if (t_first_ns >= 0) std::fprintf(f_, "{\"t_first_ns\":%lld,", (long long)t_first_ns);
        std::fprintf(f_,
                     "%s\"t_ns\":%lld,\"seq\":%llu,\"label\":%d,\"depth_m\":%.4f,"
                     "\"left\":{\"open\":%s,\"x_px\":%.3f,\"y_px\":%.3f,\"pupil_mm\":%.3f},"
                     "\"right\":{\"open\":%s,\"x_px\":%.3f,\"y_px\":%.3f,\"pupil_mm\":%.3f}}\n",
                     t_first_ns >= 0 ? "" : "{", (long long)t_ns, (unsigned long long)seq, int(tr.label), tr.depth_m,
                     tr.eye[0].open ? "true" : "false", tr.eye[0].x_px, tr.eye[0].y_px, tr.eye[0].pupil_mm,
                     tr.eye[1].open ? "true" : "false", tr.eye[1].x_px, tr.eye[1].y_px, tr.eye[1].pupil_mm);
        std::fflush(f_);
    }
    void head(int64_t t_ns, uint64_t seq, int bird, const double pos_in[3], const double q[4], int64_t t_first_ns = -1) {
        if (!f_) return;
        if (t_first_ns >= 0) std::fprintf(f_, "{\"t_first_ns\":%lld,", (long long)t_first_ns);
        std::fprintf(f_, "%s\"t_ns\":%lld,\"seq\":%llu,\"bird\":%d,\"pos_in\":[%.4f,%.4f,%.4f],\"q\":[%.5f,%.5f,%.5f,%.5f]}\n",
                     t_first_ns >= 0 ? "" : "{", (long long)t_ns, (unsigned long long)seq, bird, pos_in[0], pos_in[1], pos_in[2], q[0], q[1],
                     q[2], q[3]);
        std::fflush(f_);
    }

private:
    std::FILE* f_ = nullptr;
};

} // namespace fovea::sim

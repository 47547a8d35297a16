// Fovea's own calibration of the eye device: a live raw -> screen map per eye
// applied to every sample before it is published (the first stage of the
// chain), and the control commands that build and check it.
//
// The client that shows the targets owns the timing: after showing target i
// it sends {"cmd":"calibrate","action":"add","x":..,"y":..,"from_ns":..,
// "to_ns":..} (normalised target, a window of CLOCK_MONOTONIC or, with
// "clock":"device", device time), and the daemon takes that window's samples
// from its own gaze ring. "compute" fits (and with "apply":true installs) the
// map; "validate" does the same with gaze samples and reports accuracy and
// precision. Sessions belong to one control connection.
#pragma once

#include <atomic>
#include <cstddef>
#include <map>
#include <vector>

#include <nlohmann/json.hpp>

#include "fovea_protocol.h"
#include "foundation/geometry.h"
#include "stages/calibration.h"

namespace fovea {

class Segment;

// The installed map. set/clear from the control thread, apply on the device
// thread: a one-slot ring of protocol/fovea_ring.h (the tree's one seqlock)
// over a plain copy, so the sample path never locks.
class CalibrationMap {
public:
    void set(const PolyMap& left, const PolyMap& right, const Screen& screen);
    void clear();
    bool active() const { return active_.load(std::memory_order_acquire); }
    // The installed map (coefficients and normalisation per eye) as JSON, for
    // the `session` query: what a recording stores as its active calibration.
    nlohmann::json describe() const;
    // Maps each eye's raw[] to x/y when the eye has a fitted map. Allocation-free.
    void apply(fovea_gaze_sample& s) const;

private:
    struct Maps {
        PolyMap eye[2];
        Screen screen;
    };
    struct Slot {
        fovea_slot_header lock;
        Maps maps; // right after the lock word, as in a ring slot
    };
    static_assert(offsetof(Slot, maps) == sizeof(fovea_slot_header));
    bool read(Maps& out) const;
    Slot slot_{};
    uint64_t writes_ = 0;                  // control thread only
    std::atomic<uint64_t> published_{0};   // completed writes: the newest is seq published_ - 1
    std::atomic<bool> active_{false};
};

class CalibrationService {
public:
    CalibrationService(Segment& seg, CalibrationMap& map) : seg_(seg), map_(map) {}
    void set_screen(const Screen& s) { screen_ = s; }
    // {"cmd":"calibrate"|"validate", "action":...} for the session of connection fd.
    nlohmann::json handle(int fd, const nlohmann::json& req);
    void drop_session(int fd) { sessions_.erase(fd); }

private:
    struct Session {
        std::vector<CalTarget> cal[2];
        std::vector<ValidationTarget> val[2];
        std::vector<std::array<double, 2>> cal_targets, val_targets; // normalised, for reports
    };
    nlohmann::json add(Session& s, const nlohmann::json& req, bool calibration);
    nlohmann::json compute_calibration(Session& s, bool apply);
    nlohmann::json compute_validation(Session& s);
    std::vector<fovea_gaze_sample> window(int64_t from, int64_t to, bool device_clock) const;

    Segment& seg_;
    CalibrationMap& map_;
    Screen screen_;
    std::map<int, Session> sessions_;
};

} // namespace fovea

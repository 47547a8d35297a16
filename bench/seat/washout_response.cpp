#include "washout_response.h"

#include <cmath>
#include <cstdio>

#include "seat/seat_shaper.h"
#include "seat/washout.h"

namespace fovea::bench {

namespace {
constexpr double kDt = 0.004, kG = 9.80665, kRad = M_PI / 180;

// The reference manoeuvre (docs/seat.md): a car pulls away, brakes, takes a
// left bend and rolls over a kerb.
void manoeuvre(double t, double f[3], double w[3]) {
    f[0] = t >= 1 && t < 9 ? 3.0 : t >= 11 && t < 13 ? -5.0 : 0.0; // accelerate 8 s, brake 2 s
    f[1] = t >= 15 && t < 23 ? 2.5 : 0.0;                          // a left bend: leftward force
    f[2] = kG;
    w[0] = t >= 26 && t < 26.5 ? 20 * kRad : t >= 26.5 && t < 27 ? -20 * kRad : 0.0; // kerb: roll out and back
    w[1] = 0;
    w[2] = t >= 15 && t < 23 ? 15 * kRad : 0.0;                    // yaw in the bend (no seat axis)
}
} // namespace

std::string washout_csv(const std::string& path) {
    FILE* out = std::fopen(path.c_str(), "w");
    if (!out) return "cannot write " + path;
    SeatConfig cfg; // the defaults: +-20 deg, 30 deg/s, 120 deg/s^2
    WashoutFilter wo(cfg.washout);
    SeatShaper sh(cfg);
    std::fprintf(out, "t_s,fx,fy,wx_dps,wo_pitch_deg,wo_roll_deg,tilt_pitch_deg,tilt_roll_deg,rot_roll_deg,"
                      "seat_pitch_deg,seat_roll_deg,seat_pitch_rate_dps,seat_roll_rate_dps\n");
    for (int k = 0; k <= int(32 / kDt); ++k) {
        const double t = k * kDt;
        double f[3], w[3];
        manoeuvre(t, f, w);
        wo.step(f, w, kDt);
        SeatIntent in;
        in.kind = SeatIntent::Cue;
        for (int i = 0; i < 3; ++i) in.v[i] = f[i], in.v[3 + i] = w[i];
        sh.apply(in);
        sh.step(kDt);
        std::fprintf(out, "%.3f,%.3f,%.3f,%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n", t, f[0], f[1],
                     w[0] / kRad, wo.pitch_deg(), wo.roll_deg(), wo.tilt_deg(0), wo.tilt_deg(1), wo.rotation_deg(1),
                     sh.pos(0), sh.pos(1), sh.vel(0), sh.vel(1));
    }
    std::fclose(out);
    return "";
}

} // namespace fovea::bench

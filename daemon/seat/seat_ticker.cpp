#include "seat_ticker.h"

#include <algorithm>

#include "foundation/clock.h"

namespace fovea {

bool SeatTicker::next(DeviceCommand& c) {
    if (emitted_) {
        emitted_ = false;
        return false;
    }
    SeatLink& link = link_;
    SeatShaper& sh = shaper_;
    const int64_t now = mono_ns();
    if (!started_) {
        // Start from where the seat is: its first measured attitude, or
        // neutral when none comes within half a second (no feedback).
        if (!wait_since_ns_) wait_since_ns_ = now;
        const bool measured = std::isfinite(measured_[0]) && std::isfinite(measured_[1]);
        if (!measured && now - wait_since_ns_ < 500'000'000) return false;
        if (measured) sh.reset(measured_[0], measured_[1]);
        else sh.reset(link.cfg.axis[0].neutral, link.cfg.axis[1].neutral);
        started_ = true;
        last_ns_ = now;
        epoch_ = link.neutral_epoch.load();
        SeatIntent in;
        while (link.intents.pop(in)) {} // nothing meant for a seat we did not know the attitude of
        link.take_latest(in, latest_seen_);
        link.shaping.store(true);
    }
    const double dt = std::clamp(double(now - last_ns_) * 1e-9, 0.0, 0.1);
    last_ns_ = now;
    const uint64_t epoch = link.neutral_epoch.load();
    if (epoch != epoch_) { // watchdog, vanished controller, release or shutdown
        epoch_ = epoch;
        SeatIntent n;
        n.kind = SeatIntent::Neutral;
        n.seq = link.neutral_seq.load();
        sh.apply(n);
    }
    // Queued intents and the newest streamed one, in command order; those of
    // an older epoch were voided by a neutral.
    SeatIntent in, streamed;
    const bool have_streamed = link.take_latest(streamed, latest_seen_) && streamed.epoch == epoch;
    bool streamed_done = !have_streamed;
    while (link.intents.pop(in)) {
        if (in.epoch != epoch) continue;
        if (!streamed_done && streamed.seq < in.seq) sh.apply(streamed), streamed_done = true;
        sh.apply(in);
    }
    if (!streamed_done) sh.apply(streamed);
    sh.step(dt);
    c = DeviceCommand{};
    c.op = DeviceCommand::SetTarget;
    c.axis_count = axis_count_;
    c.seq = sh.seq();
    c.target[link.axes.pitch] = sh.pos(0);
    c.target[link.axes.roll] = sh.pos(1);
    link.setpoint[0].store(sh.pos(0), std::memory_order_relaxed);
    link.setpoint[1].store(sh.pos(1), std::memory_order_relaxed);
    link.at_neutral.store(sh.at_neutral(), std::memory_order_release);
    emitted_ = true;
    return true;
}

void SeatTicker::overlay(fovea_seat_state& st) {
    measured_[0] = st.pitch_deg;
    measured_[1] = st.roll_deg;
    if (!started_) return; // not shaping yet: the device's own view
    const SeatShaper& sh = shaper_;
    uint32_t f = st.flags & ~uint32_t(FOVEA_SEAT_CONTROLLED | FOVEA_SEAT_WATCHDOG);
    f |= link_.daemon_flags.load(std::memory_order_relaxed);
    if (sh.moving()) f |= FOVEA_SEAT_MOVING;
    st.flags = f;
    st.command_seq = sh.seq();
    st.cmd_pitch_deg = float(sh.pos(0));
    st.cmd_roll_deg = float(sh.pos(1));
    st.cmd_pitch_rate_dps = float(sh.vel(0));
    st.cmd_roll_rate_dps = float(sh.vel(1));
}

void SeatTicker::restart() {
    started_ = false;
    wait_since_ns_ = 0;
    measured_[0] = measured_[1] = NAN;
    link_.shaping.store(false);
}

} // namespace fovea

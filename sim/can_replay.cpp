#include "can_replay.h"

#include <algorithm>
#include <stdexcept>

#include "adaptor.h"
#include "foundation/clock.h"

namespace fovea::sim {

using seat_canopen::CandumpEntry;

CanReplayer::CanReplayer(const std::string& log, std::string bus, int host_node, int cycle_frames, int sync_timeout_ms)
    : log_(seat_canopen::read_candump_log(log)), bus_(std::move(bus)), host_node_(host_node),
      cycle_frames_(cycle_frames), sync_timeout_ms_(sync_timeout_ms) {
    for (const CandumpEntry& e : log_.entries)
        if (e.kind == CandumpEntry::Kind::Frame && e.tx) directed_ = true;
    for (size_t i = 0; i < log_.entries.size(); ++i) {
        const CandumpEntry& e = log_.entries[i];
        if (e.kind == CandumpEntry::Kind::Event && e.event == "close") break;
        if (e.kind == CandumpEntry::Kind::Frame && !host_frame(e) && (e.frame.id & 0x780) == 0x180) last_tpdo_ = i;
    }
}

void CanReplayer::start() { listen_ = std::make_unique<seat_canopen::UnixCanListener>(bus_); }

bool CanReplayer::host_frame(const CandumpEntry& e) const {
    if (directed_) return e.tx;
    const uint32_t id = e.frame.id, fn = id & 0x780;
    return id == 0x000 || id == 0x080 || fn == 0x200 || fn == 0x600 || id == 0x700u + uint32_t(host_node_);
}

// Takes what the host sent within timeout_ms (counting its non-heartbeat
// frames); accepts the host (again) when it has no connection.
void CanReplayer::drain(int timeout_ms) {
    if (!host_) {
        host_ = listen_->accept(timeout_ms);
        return;
    }
    seat_canopen::CanFrame f;
    try {
        while (host_->recv(f, timeout_ms, nullptr)) {
            if ((f.id & 0x780) != 0x700) ++host_frames_;
            timeout_ms = 0;
        }
    } catch (const DeviceError&) {
        host_.reset(); // the host closed the bus: it will reconnect
    }
}

void CanReplayer::run(const std::atomic<bool>& stop) {
    if (!listen_) start();
    uint64_t expect = 0;
    int64_t base = mono_ns();
    for (size_t i = 0; i < log_.entries.size(); ++i) {
        const CandumpEntry& e = log_.entries[i];
        if (stop.load()) break;
        if (e.kind == CandumpEntry::Kind::Event) {
            if (e.event == "close") break;
            continue;
        }
        if (host_frame(e)) {
            if ((e.frame.id & 0x780) == 0x700) continue; // the host's heartbeat: periodic, not a request
            ++expect;
            const int64_t deadline = mono_ns() + int64_t(sync_timeout_ms_) * 1'000'000;
            while (host_frames_ < expect && mono_ns() < deadline && !stop.load()) drain(10);
            base = mono_ns() - e.t_ns; // re-anchor: the host's frame marks the log's time
            continue;
        }
        if (last_tpdo_ != SIZE_MAX && i > last_tpdo_) continue; // after the last TPDO: nothing the host publishes
        const int64_t due = base + e.t_ns;
        while (!stop.load() && mono_ns() < due) drain(int(std::clamp<int64_t>((due - mono_ns()) / 1'000'000, 0, 10)));
        if (!host_) drain(sync_timeout_ms_);
        if (!host_) continue;
        if (i == last_tpdo_) last_sent_ = true; // before the send: the host may publish at once
        try {
            host_->send(e.frame);
        } catch (const DeviceError&) {
            host_.reset();
        }
    }
    // The host has read the last frames once it has gone through two more
    // cycles (it reads between its ticks): then stop it, before a third
    // cycle without TPDOs makes it publish a comm loss the log did not have.
    const int64_t deadline = mono_ns() + int64_t(sync_timeout_ms_) * 1'000'000;
    while (host_ && host_frames_ < expect + 2 * uint64_t(cycle_frames_) && mono_ns() < deadline && !stop.load())
        drain(5);
    delivered_ = true;
    const int64_t end = mono_ns() + 200'000'000; // let the host's close run into an open bus
    while (!stop.load() && mono_ns() < end) drain(10);
    finished_ = true;
}

} // namespace fovea::sim

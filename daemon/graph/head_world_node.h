// Graph node: a head source's pose -> its pose in the room ("head.world",
// "head.world@DEV"). With the tracker's transmitter in the room the world
// pose is the measured one; with the transmitter on the motion seat
// ([vergence] transmitter = "seat") the primary seat's state is a declared
// side input and its attitude is composed in (stages/seat_frame.h). Runs on
// the head device's thread, only while someone needs head.world.
#pragma once

#include <array>
#include <string>

#include "stage_graph.h"

namespace fovea {

class HeadWorldNode final : public Node {
public:
    // seat: the seat.state stream to compose, kNoStream = transmitter in the room.
    HeadWorldNode(const DaemonConfig& cfg, const Segment& seg, StreamId head, StreamId out, std::string name,
                  StreamId seat = kNoStream);
    std::string_view name() const override { return name_; }
    std::span<const StreamId> inputs() const override { return in_; }
    std::span<const StreamId> side_inputs() const override {
        return std::span<const StreamId>(seat_.data(), seat_[0] == kNoStream ? 0 : 1);
    }
    std::span<const StreamId> outputs() const override { return out_; }
    void process(StreamId, const void* record, Emitter& out) override;
    void reset() override {}
    void configure(const DaemonConfig& cfg) override;

private:
    const Segment& seg_;
    std::string name_;
    std::array<StreamId, 1> in_, out_, seat_;
    double pivot_[3] = {0, 0, 0};
};

} // namespace fovea

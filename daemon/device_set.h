// Builds every configured device's adaptor (so validating its options),
// decides which eye and which head source is primary, and lays out the
// stream table: the seven classic streams (fed by the primaries), then
// "KIND@DEVICE" for every other source, its configured derived streams,
// each head source's world pose and every output a device declares; the
// primary seat's state is plain "seat.state" and the primary head's world
// pose "head.world". The one place roles are read.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "adaptor.h"
#include "config.h"
#include "seat/seat_config.h"
#include "segment.h"
#include "stream_route.h"

namespace fovea {

// Where one device's records go.
struct DeviceRoute {
    StreamId gaze = kNoStream; // eye role: raw gaze
    StreamId head = kNoStream; // head role: head pose
    StreamId head_world = kNoStream; // head role: its pose in the room (head.world[@NAME])
    std::vector<StreamId> outputs; // one per Capabilities::outputs entry
    bool primary_eye = false, primary_head = false;
    bool primary_seat = false; // its seat.state is "seat.state", not "seat.state@NAME"
    int seat_output = -1;      // index into outputs of its seat.state (seats only)
};

// Derived streams of one eye source, computed by its graph nodes (kNoStream:
// not configured).
struct DerivedRoute {
    StreamId gaze = kNoStream;
    StreamId filtered = kNoStream, gaze3d = kNoStream, events = kNoStream, metrics = kNoStream;
    StreamId predicted = kNoStream; // gaze.predicted (not a classic stream: an id >= 7 even for the primary)
    StreamId head = kNoStream; // the head pose its 3D node takes as a side input
    StreamId seat = kNoStream; // the seat.state it composes when the transmitter rides the seat
    std::string source;        // device name
    double rate_hz = 0;        // its nominal rate: sizes the nodes
};

// The world pose of one head source: head.world (the primary's) or
// head.world@NAME, composing the primary seat's attitude when the
// transmitter rides the seat.
struct HeadWorldRoute {
    StreamId head = kNoStream, world = kNoStream;
    StreamId seat = kNoStream; // kNoStream: the transmitter is in the room
    std::string source;        // device name
};

struct BuiltDevice {
    const DeviceEntry* entry;
    uint16_t id;
    std::unique_ptr<Adaptor> adaptor;
    Capabilities caps; // as built (before open)
    DeviceRoute route;
    std::shared_ptr<const SeatConfig> seat; // seats: the daemon's envelope ([device.seat])
};

struct DevicePlan {
    std::vector<BuiltDevice> devices;
    std::vector<StreamSpec> streams;   // classic first
    std::vector<DerivedRoute> derived; // one per eye source with derived streams, primary first
    std::vector<HeadWorldRoute> head_world; // one per head source
    std::string primary_eye, primary_head; // device names, "" = none
    std::string primary_seat;              // "" = none
    StreamId primary_seat_stream = kNoStream; // its seat.state
    double eye_rate_hz = 0;                // the primary eye's nominal rate (0 = none)
};

// Throws ConfigError naming the file, line and key at fault.
DevicePlan build_devices(const DaemonConfig& cfg);

// The stream set only: two plans with the same one can share a segment.
bool same_streams(const std::vector<StreamSpec>& a, const std::vector<StreamSpec>& b);

} // namespace fovea

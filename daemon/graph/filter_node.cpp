#include "filter_node.h"

#include "stage_params.h"

namespace fovea {

FilterNode::FilterNode(const DaemonConfig& cfg, StreamId in, StreamId out, std::string name, double rate_hz)
    : name_(std::move(name)), rate_hz_(rate_hz), in_{in}, out_{out}, f_(filter_params(at_rate(cfg, rate_hz))) {}

void FilterNode::configure(const DaemonConfig& cfg) { f_ = GazeFilter(filter_params(at_rate(cfg, rate_hz_))); }

void FilterNode::process(StreamId, const void* record, Emitter& out) {
    const auto& raw = *static_cast<const fovea_gaze_sample*>(record);
    fovea_gaze_sample s;
    f_.push(raw, s); // copies raw (device id, times), filters valid eyes, source_seq = raw seq
    out.emit(out_[0], &s);
}

} // namespace fovea

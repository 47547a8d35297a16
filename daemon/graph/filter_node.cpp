#include "filter_node.h"

#include "stage_params.h"

namespace fovea {

FilterNode::FilterNode(const DaemonConfig& cfg) : f_(filter_params(cfg)) {}

void FilterNode::configure(const DaemonConfig& cfg) { f_ = GazeFilter(filter_params(cfg)); }

void FilterNode::process(fovea_stream_id, const void* record, Emitter& out) {
    const auto& raw = *static_cast<const fovea_gaze_sample*>(record);
    fovea_gaze_sample s;
    f_.push(raw, s); // copies raw, filters valid eyes, source_seq = raw seq
    s.h.type = FOVEA_REC_GAZE_FILTERED;
    out.emit(FOVEA_STREAM_GAZE_FILTERED, &s);
}

} // namespace fovea

#include "iscan_emulator.h"

#include <algorithm>
#include <cmath>

#include "iscan/codec.h"
#include "foundation/clock.h"

namespace fovea::sim {

IscanEmulator::IscanEmulator(const IscanEmuOptions& o)
    : SerialEmulator(o.serial), io_(o), obs_(o.observer), streaming_(o.start_byte < 0) {}

int16_t IscanEmulator::word_value(const std::string& base, const EyeTruth& e, double noise) {
    auto q = [](double v) { return int16_t(std::clamp(std::lround(v), -32768L, 32767L)); };
    if (!e.open) return 0;
    if (base == "por_h") return q(e.x_px + noise);
    if (base == "por_v") return q(e.y_px + noise);
    if (base == "pupil_h") return q(256 + 8 * e.x_deg);
    if (base == "pupil_v") return q(128 + 8 * e.y_deg);
    if (base == "cr_h") return q(256 + 2 * e.x_deg);
    if (base == "cr_v") return q(128 + 2 * e.y_deg);
    if (base == "pcr_h") return q(6 * e.x_deg * 10);
    if (base == "pcr_v") return q(6 * e.y_deg * 10);
    if (base == "pupil_d") return q(e.pupil_mm * 10);
    return 1;
}

void IscanEmulator::on_host(std::span<const uint8_t> bytes, int64_t) {
    for (uint8_t b : bytes) {
        if (io_.start_byte >= 0 && b == io_.start_byte) streaming_ = true;
        if (io_.stop_byte >= 0 && b == io_.stop_byte) streaming_ = false;
    }
}

void IscanEmulator::tick(int64_t t) {
    if (!streaming_) return;
    const Truth& tr = obs_.at(std::max<int64_t>(0, t - int64_t(o_.latency_ms * 1e6)));
    int16_t w[iscan::kMaxWords];
    size_t n = std::min(io_.words.size(), iscan::kMaxWords);
    double nx = o_.noise * gauss_(rng_), ny = o_.noise * gauss_(rng_);
    for (size_t k = 0; k < n; ++k) {
        const std::string& name = io_.words[k];
        bool second = !name.empty() && name.back() == '2';
        std::string base = second ? name.substr(0, name.size() - 1) : name;
        int eye = (second != io_.first_eye_left) ? 0 : 1; // 0 = left
        w[k] = word_value(base, tr.eye[eye], base.back() == 'v' ? ny : nx);
    }
    std::vector<uint8_t> b(iscan::record_bytes(n));
    iscan::encode({w, n}, b);
    if (send_record(std::move(b))) truth_.gaze(mono_ns(), seq_++, tr, last_first_byte_ns());
}

} // namespace fovea::sim

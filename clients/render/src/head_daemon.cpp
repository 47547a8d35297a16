// --head daemon: the head-pose stream through libfovea.
#include "head_pose.h"

#include <stdexcept>

#ifdef FOVEA_VIEW_HAVE_LIBFOVEA
#include <fovea/fovea.h>

#include <glm/gtc/quaternion.hpp>

#include <cmath>
#include <string>

namespace fovea::render {

namespace {

// Flock transmitter / sensor axes (x forward, y right, z down) as GL
// camera axes (x right, y up, z back): columns are the Flock axes in GL.
const glm::mat3 kFlockToGl(glm::vec3(0, 0, -1), glm::vec3(1, 0, 0), glm::vec3(0, -1, 0));

class DaemonHead final : public HeadSource {
public:
    explicit DaemonHead(const std::string& runtime_dir) {
        if (fovea_open(&client_, runtime_dir.empty() ? nullptr : runtime_dir.c_str()) != FOVEA_OK) fail("fovea_open");
        if (fovea_reader_open(client_, FOVEA_STREAM_HEAD_POSE, &reader_) != FOVEA_OK) {
            fovea_close(client_);
            fail("fovea_reader_open(head_pose)");
        }
    }
    ~DaemonHead() override {
        fovea_reader_close(reader_);
        fovea_close(client_);
    }
    DaemonHead(const DaemonHead&) = delete;
    DaemonHead& operator=(const DaemonHead&) = delete;

    HeadPose poll(double) override {
        fovea_head_pose p{};
        if (fovea_latest(reader_, &p, sizeof p) != FOVEA_OK) return last_;
        if (!(p.h.flags & FOVEA_POSE_ORIENTATION)) return last_;
        const glm::quat q(p.orientation[0], p.orientation[1], p.orientation[2], p.orientation[3]);
        if (!std::isfinite(q.w) || std::abs(glm::length(q) - 1.0f) > 0.05f) return last_; // untrusted record
        const glm::mat3 r = glm::mat3_cast(glm::normalize(q));
        glm::vec3 pos(0);
        const bool has_pos = (p.h.flags & FOVEA_POSE_POSITION) && std::isfinite(p.position_m[0]) &&
                             std::isfinite(p.position_m[1]) && std::isfinite(p.position_m[2]);
        if (has_pos) pos = glm::vec3(p.position_m[0], p.position_m[1], p.position_m[2]);
        if (!have_ref_) {
            r0_ = r;
            p0_ = pos;
            have_ref_ = true;
        }
        // Relative to the reference head frame, then into GL axes.
        const glm::mat3 rel = glm::transpose(r0_) * r;
        last_.rotation = kFlockToGl * rel * glm::transpose(kFlockToGl);
        last_.position_m = has_pos ? kFlockToGl * (glm::transpose(r0_) * (pos - p0_)) : glm::vec3(0);
        last_.valid = true;
        return last_;
    }
    std::string describe() const override { return "daemon"; }

private:
    [[noreturn]] static void fail(const char* what) {
        throw std::runtime_error(std::string("--head daemon: ") + what + " failed: " + fovea_last_error());
    }
    fovea_client* client_ = nullptr;
    fovea_reader* reader_ = nullptr;
    HeadPose last_;
    glm::mat3 r0_{1.0f};
    glm::vec3 p0_{0.0f};
    bool have_ref_ = false;
};

} // namespace

std::unique_ptr<HeadSource> make_daemon_head_source(const std::string& runtime_dir) {
    return std::make_unique<DaemonHead>(runtime_dir);
}

} // namespace fovea::render

#else

namespace fovea::render {
std::unique_ptr<HeadSource> make_daemon_head_source(const std::string&) {
    throw std::runtime_error("--head daemon: fovea-view was built without libfovea (fovea::client)");
}
} // namespace fovea::render

#endif

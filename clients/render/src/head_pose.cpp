#include "head_pose.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace fovea::render {

namespace {

[[noreturn]] void fail(const std::string& name, size_t line, const std::string& what) {
    throw std::runtime_error(name + ":" + std::to_string(line) + ": " + what);
}

class FixedHead final : public HeadSource {
public:
    explicit FixedHead(glm::vec3 a) : a_(a) {}
    HeadPose poll(double) override { return {head_rotation(a_.x, a_.y, a_.z), glm::vec3(0), true}; }
    std::string describe() const override { return "fixed"; }

private:
    glm::vec3 a_;
};

class ScriptHead final : public HeadSource {
public:
    ScriptHead(std::vector<HeadScriptSample> s, std::string n) : s_(std::move(s)), name_(std::move(n)) {}
    HeadPose poll(double t) override { return sample_head_script(s_, t); }
    std::string describe() const override { return "script:" + name_; }

private:
    std::vector<HeadScriptSample> s_;
    std::string name_;
};

} // namespace

glm::mat3 head_rotation(double yaw, double pitch, double roll) {
    const float k = static_cast<float>(3.14159265358979323846 / 180.0);
    glm::mat4 m = glm::rotate(glm::mat4(1.0f), static_cast<float>(yaw) * k, glm::vec3(0, 1, 0));
    m = glm::rotate(m, static_cast<float>(pitch) * k, glm::vec3(1, 0, 0));
    m = glm::rotate(m, static_cast<float>(roll) * k, glm::vec3(0, 0, -1));
    return glm::mat3(m);
}

glm::vec3 head_angles_deg(const glm::mat3& r) {
    // r = Ry(y) Rx(p) Rz'(roll): forward = -r[2], right = r[0].
    const glm::vec3 f = -r[2];
    const double d = 180.0 / 3.14159265358979323846;
    const double yaw = std::atan2(-f.x, -f.z), pitch = std::asin(std::clamp(static_cast<double>(f.y), -1.0, 1.0));
    const glm::mat3 yp = head_rotation(yaw * d, pitch * d, 0);
    const glm::vec3 rr = glm::transpose(yp) * r[0]; // right axis in the yaw-pitch frame
    const double roll = std::atan2(-rr.y, rr.x);
    return {static_cast<float>(yaw * d), static_cast<float>(pitch * d), static_cast<float>(roll * d)};
}

glm::mat3 seat_attitude(const SeatAttitude& s) {
    // Issue 9 will feed this from the seat's stream; the order matches the head's.
    return head_rotation(s.yaw_deg, s.pitch_deg, s.roll_deg);
}

Camera couple_head(const Camera& scene, const HeadPose& head, const glm::mat3& seat) {
    Camera c = scene;
    if (!head.valid) return c;
    const glm::mat3 base = scene.basis();
    c.head = scene.head * seat * head.rotation;
    c.position = scene.position + base * (seat * head.position_m);
    return c;
}

Camera stereo_eye(const Camera& centre, int side, double ipd_m, double convergence_m) {
    Camera c = centre;
    const float half = static_cast<float>(side * ipd_m / 2);
    c.position = centre.position + centre.right() * half;
    c.frustum_shift_x = half * centre.near_m / static_cast<float>(convergence_m);
    return c;
}

std::vector<HeadScriptSample> parse_head_script(const std::string& text, const std::string& name) {
    constexpr size_t kMaxLines = 1'000'000;
    std::vector<HeadScriptSample> out;
    std::istringstream in(text);
    std::string line;
    size_t n = 0;
    while (std::getline(in, line)) {
        if (++n > kMaxLines) fail(name, n, "too many lines (limit 1,000,000)");
        if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
        std::istringstream ls(line);
        std::vector<double> v;
        for (std::string t; ls >> t;) {
            size_t used = 0;
            double x = 0;
            try {
                x = std::stod(t, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used != t.size() || !std::isfinite(x)) fail(name, n, "not a number: '" + t + "'");
            v.push_back(x);
        }
        if (v.empty()) continue;
        if (v.size() != 4 && v.size() != 7) fail(name, n, "expected t yaw pitch roll [x y z]");
        HeadScriptSample s{v[0], glm::vec3(v[1], v[2], v[3]), glm::vec3(0)};
        if (v.size() == 7) s.position_m = glm::vec3(v[4], v[5], v[6]);
        if (s.t_s < 0) fail(name, n, "negative time");
        if (!out.empty() && s.t_s < out.back().t_s) fail(name, n, "time goes backwards");
        if (std::abs(s.angles_deg.y) > 90 || std::abs(s.angles_deg.x) > 360 || std::abs(s.angles_deg.z) > 180)
            fail(name, n, "angle out of range (|yaw| <= 360, |pitch| <= 90, |roll| <= 180 degrees)");
        if (glm::length(s.position_m) > 10) fail(name, n, "head moved more than 10 m from the reference");
        out.push_back(s);
    }
    if (out.empty()) fail(name, n, "no samples");
    return out;
}

HeadPose sample_head_script(const std::vector<HeadScriptSample>& s, double t) {
    HeadPose p;
    if (s.empty()) return p;
    size_t lo = 0, hi = s.size();
    while (hi - lo > 1) {
        const size_t mid = (lo + hi) / 2;
        (s[mid].t_s <= t ? lo : hi) = mid;
    }
    const auto& a = s[lo];
    const auto& b = lo + 1 < s.size() ? s[lo + 1] : a;
    float k = 0;
    if (t > a.t_s && b.t_s > a.t_s) k = static_cast<float>(std::min(1.0, (t - a.t_s) / (b.t_s - a.t_s)));
    const glm::vec3 ang = glm::mix(a.angles_deg, b.angles_deg, k);
    p.rotation = head_rotation(ang.x, ang.y, ang.z);
    p.position_m = glm::mix(a.position_m, b.position_m, k);
    p.valid = true;
    return p;
}

std::unique_ptr<HeadSource> make_head_source(const std::string& spec, const std::string& runtime_dir) {
    if (spec.empty() || spec == "none") return nullptr;
    if (spec.rfind("fixed:", 0) == 0) {
        std::istringstream in(spec.substr(6));
        float y = 0, p = 0, r = 0;
        char c1 = 0, c2 = 0;
        if (!(in >> y >> c1 >> p >> c2 >> r) || c1 != ',' || c2 != ',' || std::abs(p) > 90)
            throw std::runtime_error("--head fixed:YAW,PITCH,ROLL needs three angles in degrees (|pitch| <= 90), got '" +
                                     spec + "'");
        return std::make_unique<FixedHead>(glm::vec3(y, p, r));
    }
    if (spec.rfind("script:", 0) == 0) {
        const std::string file = spec.substr(7);
        std::ifstream f(file);
        if (!f) throw std::runtime_error("cannot open head script " + file);
        std::stringstream ss;
        ss << f.rdbuf();
        if (ss.str().size() > 64u * 1024 * 1024) throw std::runtime_error("head script " + file + " is larger than 64 MiB");
        return std::make_unique<ScriptHead>(parse_head_script(ss.str(), file), file);
    }
    if (spec == "daemon") return make_daemon_head_source(runtime_dir);
    throw std::runtime_error("--head must be none, daemon, script:FILE or fixed:YAW,PITCH,ROLL (got '" + spec + "')");
}

} // namespace fovea::render

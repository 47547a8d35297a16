#include "gaze_source.h"

#include "gaze_daemon.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace fovea::render {

namespace {

class FixedGaze final : public GazeSource {
public:
    explicit FixedGaze(glm::vec2 p) : p_(p) {}
    GazeState poll(double) override {
        GazeState g;
        g.filtered = g.raw = p_;
        g.valid = true;
        return g;
    }
    std::string describe() const override {
        std::ostringstream o;
        o << "fixed:" << p_.x << "," << p_.y;
        return o.str();
    }

private:
    glm::vec2 p_;
};

class ScriptGaze final : public GazeSource {
public:
    ScriptGaze(std::vector<ScriptSample> s, std::string name) : s_(std::move(s)), name_(std::move(name)) {}
    GazeState poll(double t) override { return sample_script(s_, t); }
    std::string describe() const override { return "script:" + name_; }

private:
    std::vector<ScriptSample> s_;
    std::string name_;
};

[[noreturn]] void fail(const std::string& name, size_t line, const std::string& what) {
    throw std::runtime_error(name + ":" + std::to_string(line) + ": " + what);
}

bool in_range(float v) { return std::isfinite(v) && v >= -1.0f && v <= 2.0f; }

} // namespace

std::vector<ScriptSample> parse_gaze_script(const std::string& text, const std::string& name) {
    constexpr size_t kMaxLines = 2'000'000;
    std::vector<ScriptSample> out;
    std::istringstream in(text);
    std::string line;
    size_t n = 0;
    while (std::getline(in, line)) {
        if (++n > kMaxLines) fail(name, n, "too many lines (limit 2,000,000)");
        if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
        std::istringstream ls(line);
        std::vector<std::string> tok;
        float pupil = out.empty() ? -1.0f : out.back().pupil_mm, depth = out.empty() ? -1.0f : out.back().vergence_m;
        for (std::string t; ls >> t;) {
            if (const auto eq = t.find('='); eq != std::string::npos) {
                const std::string key = t.substr(0, eq), val = t.substr(eq + 1);
                if (key != "pupil" && key != "depth") fail(name, n, "unknown key '" + key + "' (pupil=MM, depth=M)");
                size_t used = 0;
                float v = 0;
                try {
                    v = std::stof(val, &used);
                } catch (const std::exception&) {
                    used = 0;
                }
                if (used != val.size() || !std::isfinite(v) || v <= 0 || v > 1000)
                    fail(name, n, key + " must be a positive number up to 1000, got '" + val + "'");
                (key == "pupil" ? pupil : depth) = v;
                continue;
            }
            if (tok.size() == 6) fail(name, n, "too many fields (expected t x y [rx ry] [F|S])");
            tok.push_back(t);
        }
        if (tok.empty()) continue;
        int event = 0;
        if (tok.back() == "S" || tok.back() == "F") {
            event = tok.back() == "S" ? 2 : 1;
            tok.pop_back();
        }
        if (tok.size() != 3 && tok.size() != 5) fail(name, n, "expected t x y [rx ry] [F|S]");
        float v[5] = {};
        for (size_t i = 0; i < tok.size(); ++i) {
            size_t used = 0;
            try {
                v[i] = std::stof(tok[i], &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used != tok[i].size() || !std::isfinite(v[i])) fail(name, n, "not a number: '" + tok[i] + "'");
        }
        ScriptSample s{v[0], {v[1], v[2]}, {v[1], v[2]}, event, pupil, depth};
        s.state = event ? event : out.empty() ? 0 : out.back().state;
        if (tok.size() == 5) s.raw = {v[3], v[4]};
        if (s.t_s < 0) fail(name, n, "negative time");
        if (!out.empty() && s.t_s < out.back().t_s) fail(name, n, "time goes backwards");
        if (!in_range(s.filtered.x) || !in_range(s.filtered.y) || !in_range(s.raw.x) || !in_range(s.raw.y))
            fail(name, n, "coordinate outside [-1, 2] (normalized screen units)");
        out.push_back(s);
    }
    if (out.empty()) fail(name, n, "no samples");
    return out;
}

GazeState sample_script(const std::vector<ScriptSample>& s, double t) {
    GazeState g;
    g.valid = !s.empty();
    if (s.empty()) return g;
    size_t lo = 0, hi = s.size();
    while (hi - lo > 1) { // last sample with t_s <= t
        size_t mid = (lo + hi) / 2;
        (s[mid].t_s <= t ? lo : hi) = mid;
    }
    const ScriptSample& a = s[lo];
    const ScriptSample& b = lo + 1 < s.size() ? s[lo + 1] : a;
    float k = 0;
    if (t > a.t_s && b.t_s > a.t_s) k = static_cast<float>(std::min(1.0, (t - a.t_s) / (b.t_s - a.t_s)));
    if (t < a.t_s) k = 0;
    g.filtered = glm::mix(a.filtered, b.filtered, k);
    g.raw = glm::mix(a.raw, b.raw, k);
    for (const auto& e : s)
        if (e.event) {
            g.events_known = true;
            break;
        }
    g.in_saccade = a.event == 2;
    // F/S hold from their line on (parse_gaze_script carries them forward).
    if (t >= a.t_s && a.state) {
        g.event_type = a.state; // FOVEA_EVENT_FIXATION = 1, FOVEA_EVENT_SACCADE = 2
        g.in_saccade = a.state == 2;
    }
    g.pupil_mm = a.pupil_mm;
    g.vergence_m = a.vergence_m;
    return g;
}

std::unique_ptr<GazeSource> make_gaze_source(const std::string& spec) {
    if (spec.rfind("fixed:", 0) == 0) {
        float x = 0, y = 0;
        char comma = 0;
        std::istringstream in(spec.substr(6));
        if (!(in >> x >> comma >> y) || comma != ',' || !in_range(x) || !in_range(y))
            throw std::runtime_error("--gaze fixed:X,Y needs two numbers in [-1,2], got '" + spec + "'");
        return std::make_unique<FixedGaze>(glm::vec2(x, y));
    }
    if (spec.rfind("script:", 0) == 0) {
        const std::string file = spec.substr(7);
        std::ifstream f(file, std::ios::binary);
        if (!f) throw std::runtime_error("cannot open gaze script " + file);
        f.seekg(0, std::ios::end);
        const auto size = f.tellg();
        if (size > 256 * 1024 * 1024) throw std::runtime_error("gaze script " + file + " is larger than 256 MiB");
        f.seekg(0);
        std::string text(static_cast<size_t>(size), '\0');
        f.read(text.data(), size);
        return std::make_unique<ScriptGaze>(parse_gaze_script(text, file), file);
    }
    if (spec == "daemon") return make_daemon_gaze_source();
    throw std::runtime_error("--gaze must be daemon, script:FILE or fixed:X,Y (got '" + spec + "')");
}

} // namespace fovea::render

#include "observer_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fovea::render {

namespace {

const char* const kBlitFs = R"(#version 330 core
in vec2 uv;
uniform sampler2D u_src;
out vec4 frag;
void main() { frag = vec4(texture(u_src, uv).rgb * 0.85, 1.0); }
)";

} // namespace

std::vector<std::string> observer_lines(const ObserverFrame& f, const EyeBehaviour& eyes) {
    auto num = [](double v, const char* fmt) {
        if (v < 0) return std::string("--");
        char b[32];
        std::snprintf(b, sizeof b, fmt, v);
        return std::string(b);
    };
    static const char* const kEvents[] = {"?", "fixation", "saccade", "PSO", "blink", "pursuit"};
    std::string event;
    double fix_s = -1;
    if (f.event_type > 0) {
        event = f.event_type <= 5 ? kEvents[f.event_type] : "event " + std::to_string(f.event_type);
    } else {
        event = eyes.in_fixation() ? "fixation (I-DT)" : "saccade (I-DT)";
    }
    if (eyes.in_fixation() && !eyes.fixations().empty() && !f.in_saccade) fix_s = eyes.fixations().back().duration_s;
    std::vector<std::string> l;
    l.push_back("t " + num(f.t_s, "%.2f") + " s");
    l.push_back(f.valid ? "gaze " + num(f.filtered.x, "%.3f") + " " + num(f.filtered.y, "%.3f") : "gaze --");
    l.push_back("event " + event);
    l.push_back("fixation " + num(fix_s, "%.2f") + " s");
    l.push_back("concentration " + num(f.concentration, "%.2f"));
    l.push_back("pupil " + num(f.pupil_mm, "%.2f") + " mm");
    l.push_back("vergence " + num(f.vergence_m, "%.2f") + " m");
    l.push_back("focus " + num(f.focus_m, "%.2f") + " m");
    return l;
}

void add_gaze_markers(Overlay& o, glm::vec2 filtered, glm::vec2 raw, int w, int h) {
    const float s = std::max(6.0f, h / 30.0f);
    const glm::vec2 size(static_cast<float>(w), static_cast<float>(h));
    o.cross(raw * size, s * 0.6f, {0.95f, 0.1f, 0.1f, 0.9f});
    o.crosshair(filtered * size, s, {0.1f, 0.95f, 0.2f, 0.9f});
}

ObserverView::ObserverView(int w, int h)
    : tex_(w, h, GL_RGBA8), fb_(&tex_, nullptr, nullptr), blit_(make_program(kFullscreenVs, kBlitFs, "observer.blit")) {}

void ObserverView::draw(const Texture2D& subject, GLuint target, int w, int h, const EyeBehaviour& eyes,
                        const ObserverFrame& f) {
    glBindFramebuffer(GL_FRAMEBUFFER, target);
    glViewport(0, 0, w, h);
    glUseProgram(blit_.id());
    subject.bind(0);
    glUniform1i(uniform(blit_, "u_src"), 0);
    tri_.draw();
    const glm::vec2 size(static_cast<float>(w), static_cast<float>(h));
    const float unit = h / 180.0f;
    // Scanpath, older segments fainter.
    const auto& path = eyes.scanpath();
    for (size_t i = 1; i < path.size(); ++i) {
        const float age = static_cast<float>(f.t_s - path[i].first) / 3.0f;
        overlay_.segment(path[i - 1].second * size, path[i].second * size, std::max(1.0f, unit * 0.6f),
                         {1.0f, 0.9f, 0.2f, std::clamp(1.0f - age, 0.1f, 1.0f)});
    }
    // Fixations: circle area grows with duration (radius ~ sqrt(ms)).
    for (const auto& fx : eyes.fixations()) {
        const float r = unit * 1.2f * std::sqrt(static_cast<float>(fx.duration_s * 1000.0)) / 3.0f;
        overlay_.circle(fx.centre * size, std::max(r, 2.0f), std::max(1.0f, unit * 0.5f), {0.2f, 0.9f, 1.0f, 0.9f});
    }
    if (f.valid) add_gaze_markers(overlay_, f.filtered, f.raw, w, h);
    // Concentration bar (left) and focus distance bar (right).
    const float bh = h * 0.6f, y0 = h * 0.2f, bw = std::max(3.0f, unit * 3);
    overlay_.rect({unit * 2, y0}, {unit * 2 + bw, y0 + bh}, {0, 0, 0, 0.5f});
    const float c = static_cast<float>(std::clamp(f.concentration, 0.0, 1.0));
    overlay_.rect({unit * 2, y0 + bh * (1 - c)}, {unit * 2 + bw, y0 + bh}, {0.2f, 0.9f, 0.3f, 0.9f});
    const float fz = static_cast<float>(std::clamp((std::log10(f.focus_m) + 1.0) / 3.0, 0.0, 1.0));
    overlay_.rect({w - unit * 2 - bw, y0}, {w - unit * 2, y0 + bh}, {0, 0, 0, 0.5f});
    overlay_.rect({w - unit * 2 - bw, y0 + bh * (1 - fz) - unit}, {w - unit * 2, y0 + bh * (1 - fz) + unit},
                  f.in_saccade ? glm::vec4(1, 0.3f, 0.3f, 1) : glm::vec4(1, 1, 1, 1));
    // Text panel: integer font scale so glyphs stay crisp.
    const float fs = std::max(1.0f, std::floor(h / 180.0f));
    const auto lines = observer_lines(f, eyes);
    size_t widest = 0;
    for (const auto& l : lines) widest = std::max(widest, l.size());
    const glm::vec2 p0(unit * 2 + bw + 3 * fs, 3 * fs);
    overlay_.rect(p0 - glm::vec2(2 * fs), p0 + glm::vec2(widest * 6 * fs + 2 * fs, lines.size() * 9 * fs + fs),
                  {0, 0, 0, 0.6f});
    for (size_t i = 0; i < lines.size(); ++i)
        overlay_.text(p0 + glm::vec2(0, i * 9 * fs), fs, {1, 1, 1, 1}, lines[i]);
    overlay_.flush(w, h);
}

} // namespace fovea::render

#include "accum_reference.h"

#include "gl_util.h"
#include "metrics.h"
#include "poisson_disk.h"
#include "readback.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace fovea::render {

namespace {

const char* const kAddFs = R"(#version 330 core
uniform sampler2D u_src;
out vec4 frag;
void main() { frag = vec4(texelFetch(u_src, ivec2(gl_FragCoord.xy), 0).rgb, 1.0); }
)";

const char* const kScaleFs = R"(#version 330 core
uniform sampler2D u_sum;
uniform float u_scale;
out vec4 frag;
void main() { frag = vec4(texelFetch(u_sum, ivec2(gl_FragCoord.xy), 0).rgb * u_scale, 1.0); }
)";

} // namespace

AccumResult accumulate_reference(Scene& scene, const Camera& cam, const Lens& lens, double focus_m,
                                 int width, int height, const AccumOptions& opt) {
    const auto t0 = std::chrono::steady_clock::now();
    Texture2D colour(width, height, GL_RGBA16F), depth(width, height, GL_DEPTH_COMPONENT32F, GL_NEAREST);
    Framebuffer sample_fb(&colour, nullptr, &depth);
    Texture2D sum(width, height, GL_RGBA32F, GL_NEAREST);
    Framebuffer sum_fb(&sum, nullptr, nullptr);
    Texture2D mean(width, height, GL_RGBA32F, GL_NEAREST);
    Framebuffer mean_fb(&mean, nullptr, nullptr);
    Program add = make_program(kFullscreenVs, kAddFs, "accum.add");
    Program scale = make_program(kFullscreenVs, kScaleFs, "accum.scale");
    FullscreenTriangle tri;
    sum_fb.bind();
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT);

    const float lens_radius = static_cast<float>(lens.aperture_m / 2);
    const glm::vec3 bg = scene.clear_colour();
    AccumResult res;
    Image previous;
    int done = 0;
    for (int target = opt.start_samples;; target *= 2) {
        for (; done < target; ++done) {
            const glm::vec2 l = lens_sample(done) * lens_radius;
            sample_fb.bind();
            glEnable(GL_DEPTH_TEST);
            glClearColor(bg.r, bg.g, bg.b, 1);
            glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
            scene.draw(cam.lens_view(l.x, l.y), cam.lens_projection(l.x, l.y, static_cast<float>(focus_m)),
                       cam.position + cam.right() * l.x + cam.up() * l.y);
            glDisable(GL_DEPTH_TEST);
            sum_fb.bind();
            glEnable(GL_BLEND);
            glBlendFunc(GL_ONE, GL_ONE);
            glUseProgram(add.id());
            colour.bind(0);
            glUniform1i(uniform(add, "u_src"), 0);
            tri.draw();
            glDisable(GL_BLEND);
        }
        mean_fb.bind();
        glUseProgram(scale.id());
        sum.bind(0);
        glUniform1i(uniform(scale, "u_sum"), 0);
        glUniform1f(uniform(scale, "u_scale"), 1.0f / static_cast<float>(done));
        tri.draw();
        Image img = read_framebuffer(mean_fb);
        if (!previous.rgb.empty()) {
            auto f = flip_map(img, previous, opt.ppd);
            res.last_delta_flip = masked_mean(f, width, height, Disk{});
            if (res.last_delta_flip < opt.threshold_flip) res.converged = true;
        }
        previous = std::move(img);
        if (res.converged || done >= opt.max_samples) break;
    }
    gl_check("accumulate_reference");
    // Quantise like the 8-bit output the methods are read back from, so the
    // comparison measures the blur, not the framebuffer format.
    for (auto& v : previous.rgb) v = std::round(std::clamp(v, 0.0f, 1.0f) * 255.0f) / 255.0f;
    res.image = std::move(previous);
    res.samples = done;
    res.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

} // namespace fovea::render

#include "poisson_disk.h"

#include <cmath>
#include <cstdint>
#include <limits>

namespace fovea::render {

namespace {

double halton(int i, int base) {
    double f = 1, r = 0;
    for (int n = i; n > 0; n /= base) {
        f /= base;
        r += f * (n % base);
    }
    return r;
}

} // namespace

std::vector<glm::vec2> poisson_disk(int count, unsigned seed) {
    uint32_t s = seed * 747796405u + 2891336453u;
    auto rnd = [&s]() {
        s = s * 1664525u + 1013904223u;
        return static_cast<float>(s >> 8) / 16777216.0f;
    };
    auto in_disk = [&]() {
        for (;;) {
            glm::vec2 p(rnd() * 2 - 1, rnd() * 2 - 1);
            if (glm::dot(p, p) <= 1.0f) return p;
        }
    };
    std::vector<glm::vec2> pts;
    pts.reserve(static_cast<size_t>(count));
    if (count > 0) pts.push_back({0.0f, 0.0f}); // the centre tap
    while (static_cast<int>(pts.size()) < count) {
        glm::vec2 best{};
        float best_d = -1;
        for (int c = 0; c < 30; ++c) {
            glm::vec2 cand = in_disk();
            float d = std::numeric_limits<float>::max();
            for (const auto& p : pts) d = std::min(d, glm::dot(cand - p, cand - p));
            if (d > best_d) {
                best_d = d;
                best = cand;
            }
        }
        pts.push_back(best);
    }
    return pts;
}

glm::vec2 lens_sample(int i) {
    const double r = std::sqrt(halton(i + 1, 2)), a = 2 * 3.14159265358979323846 * halton(i + 1, 3);
    return {static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a))};
}

} // namespace fovea::render

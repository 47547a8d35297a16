// CPU-side RGB image in display (sRGB-encoded) values in [0,1], row 0 = top.
#pragma once

#include <cstddef>
#include <vector>

namespace fovea::render {

struct Image {
    int width = 0, height = 0;
    std::vector<float> rgb; // width*height*3

    Image() = default;
    Image(int w, int h) : width(w), height(h), rgb(static_cast<size_t>(w) * h * 3, 0.0f) {}
    float* at(int x, int y) { return &rgb[(static_cast<size_t>(y) * width + x) * 3]; }
    const float* at(int x, int y) const { return &rgb[(static_cast<size_t>(y) * width + x) * 3]; }
    bool same_size(const Image& o) const { return width == o.width && height == o.height; }
};

// Disk in pixel coordinates (for foveal statistics); radius <= 0 = whole frame.
struct Disk {
    double cx = 0, cy = 0, radius = 0;
    bool contains(int x, int y) const {
        if (radius <= 0) return true;
        double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
        return dx * dx + dy * dy <= radius * radius;
    }
};

// Mean of a per-pixel map inside `disk` (whole frame when radius <= 0).
double masked_mean(const std::vector<float>& map, int w, int h, const Disk& disk);

} // namespace fovea::render

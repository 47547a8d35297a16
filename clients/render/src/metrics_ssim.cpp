#include "metrics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fovea::render {

namespace {

std::vector<float> luma(const Image& im) {
    std::vector<float> y(static_cast<size_t>(im.width) * im.height);
    for (size_t i = 0; i < y.size(); ++i)
        y[i] = 0.2126f * im.rgb[3 * i] + 0.7152f * im.rgb[3 * i + 1] + 0.0722f * im.rgb[3 * i + 2];
    return y;
}

// Separable convolution with clamped borders.
std::vector<float> blur(const std::vector<float>& in, int w, int h, const std::vector<float>& k) {
    const int r = static_cast<int>(k.size() / 2);
    std::vector<float> tmp(in.size()), out(in.size());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float s = 0;
            for (int i = -r; i <= r; ++i) s += k[i + r] * in[static_cast<size_t>(y) * w + std::clamp(x + i, 0, w - 1)];
            tmp[static_cast<size_t>(y) * w + x] = s;
        }
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float s = 0;
            for (int i = -r; i <= r; ++i) s += k[i + r] * tmp[static_cast<size_t>(std::clamp(y + i, 0, h - 1)) * w + x];
            out[static_cast<size_t>(y) * w + x] = s;
        }
    return out;
}

} // namespace

std::vector<float> ssim_map(const Image& a, const Image& b) {
    if (!a.same_size(b)) throw std::invalid_argument("ssim_map: images differ in size");
    const int w = a.width, h = a.height;
    std::vector<float> k(11);
    float sum = 0;
    for (int i = 0; i < 11; ++i) sum += k[i] = std::exp(-(i - 5) * (i - 5) / (2 * 1.5f * 1.5f));
    for (auto& v : k) v /= sum;
    auto x = luma(a), y = luma(b);
    std::vector<float> xx(x.size()), yy(x.size()), xy(x.size());
    for (size_t i = 0; i < x.size(); ++i) {
        xx[i] = x[i] * x[i];
        yy[i] = y[i] * y[i];
        xy[i] = x[i] * y[i];
    }
    auto mx = blur(x, w, h, k), my = blur(y, w, h, k);
    auto sxx = blur(xx, w, h, k), syy = blur(yy, w, h, k), sxy = blur(xy, w, h, k);
    const float c1 = 0.01f * 0.01f, c2 = 0.03f * 0.03f;
    std::vector<float> m(x.size());
    for (size_t i = 0; i < m.size(); ++i) {
        float vx = sxx[i] - mx[i] * mx[i], vy = syy[i] - my[i] * my[i], cxy = sxy[i] - mx[i] * my[i];
        m[i] = ((2 * mx[i] * my[i] + c1) * (2 * cxy + c2)) /
               ((mx[i] * mx[i] + my[i] * my[i] + c1) * (vx + vy + c2));
    }
    return m;
}

ErrorReport compare_images(const Image& reference, const Image& test, double ppd, const Disk& fovea) {
    auto f = flip_map(reference, test, ppd);
    auto s = ssim_map(reference, test);
    const int w = reference.width, h = reference.height;
    ErrorReport r;
    r.frame.flip = masked_mean(f, w, h, Disk{});
    r.frame.one_minus_ssim = 1.0 - masked_mean(s, w, h, Disk{});
    r.fovea.flip = masked_mean(f, w, h, fovea);
    r.fovea.one_minus_ssim = 1.0 - masked_mean(s, w, h, fovea);
    return r;
}

} // namespace fovea::render

// LDR-FLIP (Andersson, Nilsson, Akenine-Moeller, Oskarsson, Astroem &
// Fairchild, "FLIP: A Difference Evaluator for Alternating Images", HPG 2020).
// Constants are the paper's; see metrics.h for the pipeline.
#include "metrics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace fovea::render {

namespace {

constexpr double kPi = 3.14159265358979323846;
using Vec3 = std::array<float, 3>;

// D65 reference white of linear sRGB (1,1,1).
constexpr Vec3 kWhite = {0.950428545f, 1.0f, 1.088900371f};

float srgb_to_linear(float c) {
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

Vec3 rgb_to_xyz(const Vec3& c) {
    return {0.4124564f * c[0] + 0.3575761f * c[1] + 0.1804375f * c[2],
            0.2126729f * c[0] + 0.7151522f * c[1] + 0.0721750f * c[2],
            0.0193339f * c[0] + 0.1191920f * c[1] + 0.9503041f * c[2]};
}

Vec3 xyz_to_rgb(const Vec3& c) {
    return {3.2404542f * c[0] - 1.5371385f * c[1] - 0.4985314f * c[2],
            -0.9692660f * c[0] + 1.8760108f * c[1] + 0.0415560f * c[2],
            0.0556434f * c[0] - 0.2040259f * c[1] + 1.0572252f * c[2]};
}

Vec3 xyz_to_ycxcz(const Vec3& c) {
    const float x = c[0] / kWhite[0], y = c[1] / kWhite[1], z = c[2] / kWhite[2];
    return {116.0f * y - 16.0f, 500.0f * (x - y), 200.0f * (y - z)};
}

Vec3 ycxcz_to_xyz(const Vec3& c) {
    const float y = (c[0] + 16.0f) / 116.0f;
    return {(c[1] / 500.0f + y) * kWhite[0], y * kWhite[1], (y - c[2] / 200.0f) * kWhite[2]};
}

Vec3 xyz_to_lab(const Vec3& c) {
    auto f = [](float t) {
        constexpr float d = 6.0f / 29.0f;
        return t > d * d * d ? std::cbrt(t) : t / (3 * d * d) + 4.0f / 29.0f;
    };
    const float fx = f(c[0] / kWhite[0]), fy = f(c[1] / kWhite[1]), fz = f(c[2] / kWhite[2]);
    return {116.0f * fy - 16.0f, 500.0f * (fx - fy), 200.0f * (fy - fz)};
}

// Hunt effect: chroma scaled by lightness.
Vec3 hunt(const Vec3& lab) { return {lab[0], 0.01f * lab[0] * lab[1], 0.01f * lab[0] * lab[2]}; }

float hyab(const Vec3& a, const Vec3& b) {
    const float da = a[1] - b[1], db = a[2] - b[2];
    return std::abs(a[0] - b[0]) + std::sqrt(da * da + db * db);
}

using Plane = std::vector<float>;

Plane convolve_sep(const Plane& in, int w, int h, const std::vector<float>& kx, const std::vector<float>& ky) {
    const int rx = static_cast<int>(kx.size() / 2), ry = static_cast<int>(ky.size() / 2);
    Plane tmp(in.size()), out(in.size());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float s = 0;
            for (int i = -rx; i <= rx; ++i) s += kx[i + rx] * in[static_cast<size_t>(y) * w + std::clamp(x + i, 0, w - 1)];
            tmp[static_cast<size_t>(y) * w + x] = s;
        }
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float s = 0;
            for (int i = -ry; i <= ry; ++i) s += ky[i + ry] * tmp[static_cast<size_t>(std::clamp(y + i, 0, h - 1)) * w + x];
            out[static_cast<size_t>(y) * w + x] = s;
        }
    return out;
}

// CSF of one opponent channel: a1*sqrt(pi/b1)*exp(-pi^2 r^2/b1) + (a2, b2) term,
// r in degrees; applied as two separable Gaussians normalised jointly.
struct Csf {
    float a1, b1, a2, b2;
};

Plane csf_filter(const Plane& in, int w, int h, const Csf& p, double ppd, int radius) {
    auto term = [&](float b) {
        std::vector<float> k(2 * radius + 1);
        for (int i = -radius; i <= radius; ++i) {
            const double d = i / ppd;
            k[i + radius] = static_cast<float>(std::exp(-kPi * kPi * d * d / b));
        }
        return k;
    };
    auto k1 = term(p.b1), k2 = term(p.b2);
    double s1 = 0, s2 = 0;
    for (int i = 0; i <= 2 * radius; ++i) {
        s1 += k1[i];
        s2 += k2[i];
    }
    const double w1 = p.a1 * std::sqrt(kPi / p.b1), w2 = p.a2 * std::sqrt(kPi / p.b2);
    const double total = w1 * s1 * s1 + w2 * s2 * s2;
    Plane out = convolve_sep(in, w, h, k1, k1);
    const float f1 = static_cast<float>(w1 / total);
    for (auto& v : out) v *= f1;
    if (p.a2 != 0) {
        Plane o2 = convolve_sep(in, w, h, k2, k2);
        const float f2 = static_cast<float>(w2 / total);
        for (size_t i = 0; i < out.size(); ++i) out[i] += f2 * o2[i];
    }
    return out;
}

// Edge (first derivative) and point (second derivative) responses of
// Gaussian kernels, positive and negative lobes normalised to +1 / -1.
struct FeatureKernels {
    std::vector<float> g, d1, d2;
};

FeatureKernels feature_kernels(double ppd) {
    const double sigma = 0.5 * 0.082 * ppd;
    const int r = std::max(1, static_cast<int>(std::ceil(3 * sigma)));
    FeatureKernels k;
    k.g.resize(2 * r + 1);
    k.d1.resize(2 * r + 1);
    k.d2.resize(2 * r + 1);
    double sg = 0, p1 = 0, p2 = 0, n2 = 0;
    for (int i = -r; i <= r; ++i) {
        const double g = std::exp(-(i * i) / (2 * sigma * sigma));
        const double d1 = -i * g, d2 = (i * i / (sigma * sigma) - 1) * g;
        k.g[i + r] = static_cast<float>(g);
        k.d1[i + r] = static_cast<float>(d1);
        k.d2[i + r] = static_cast<float>(d2);
        sg += g;
        if (d1 > 0) p1 += d1;
        if (d2 > 0) p2 += d2;
        else n2 -= d2;
    }
    for (int i = 0; i <= 2 * r; ++i) {
        k.g[i] = static_cast<float>(k.g[i] / sg);
        k.d1[i] = static_cast<float>(k.d1[i] / p1);
        k.d2[i] = static_cast<float>(k.d2[i] > 0 ? k.d2[i] / p2 : (n2 > 0 ? k.d2[i] / n2 : 0.0));
    }
    return k;
}

struct Features {
    Plane edge, point;
};

Features features(const Plane& lum, int w, int h, const FeatureKernels& k) {
    auto ex = convolve_sep(lum, w, h, k.d1, k.g), ey = convolve_sep(lum, w, h, k.g, k.d1);
    auto px = convolve_sep(lum, w, h, k.d2, k.g), py = convolve_sep(lum, w, h, k.g, k.d2);
    Features f{Plane(lum.size()), Plane(lum.size())};
    for (size_t i = 0; i < lum.size(); ++i) {
        f.edge[i] = std::sqrt(ex[i] * ex[i] + ey[i] * ey[i]);
        f.point[i] = std::sqrt(px[i] * px[i] + py[i] * py[i]);
    }
    return f;
}

struct Opponent {
    std::array<Plane, 3> ycxcz;
    Plane luminance; // normalised Y, input of the feature detector
};

Opponent to_opponent(const Image& im) {
    const size_t n = static_cast<size_t>(im.width) * im.height;
    Opponent o;
    for (auto& p : o.ycxcz) p.resize(n);
    o.luminance.resize(n);
    for (size_t i = 0; i < n; ++i) {
        Vec3 lin = {srgb_to_linear(im.rgb[3 * i]), srgb_to_linear(im.rgb[3 * i + 1]),
                    srgb_to_linear(im.rgb[3 * i + 2])};
        Vec3 ycc = xyz_to_ycxcz(rgb_to_xyz(lin));
        for (int c = 0; c < 3; ++c) o.ycxcz[c][i] = ycc[c];
        o.luminance[i] = (ycc[0] + 16.0f) / 116.0f;
    }
    return o;
}

// CSF-filtered, clamped, Hunt-adjusted Lab per pixel.
std::vector<Vec3> perceived(const Opponent& o, int w, int h, double ppd) {
    static constexpr std::array<Csf, 3> kCsf = {Csf{1.0f, 0.0047f, 0.0f, 1e-5f},
                                                Csf{1.0f, 0.0053f, 0.0f, 1e-5f},
                                                Csf{34.1f, 0.04f, 13.5f, 0.025f}};
    const int radius = static_cast<int>(std::ceil(3.0 * std::sqrt(0.04 / (2 * kPi * kPi)) * ppd));
    std::array<Plane, 3> f;
    for (int c = 0; c < 3; ++c) f[c] = csf_filter(o.ycxcz[c], w, h, kCsf[c], ppd, radius);
    std::vector<Vec3> out(f[0].size());
    for (size_t i = 0; i < out.size(); ++i) {
        Vec3 rgb = xyz_to_rgb(ycxcz_to_xyz({f[0][i], f[1][i], f[2][i]}));
        for (auto& v : rgb) v = std::clamp(v, 0.0f, 1.0f);
        out[i] = hunt(xyz_to_lab(rgb_to_xyz(rgb)));
    }
    return out;
}

} // namespace

std::vector<float> flip_map(const Image& reference, const Image& test, double ppd) {
    if (!reference.same_size(test)) throw std::invalid_argument("flip_map: images differ in size");
    if (!(ppd > 0)) throw std::invalid_argument("flip_map: ppd must be positive");
    const int w = reference.width, h = reference.height;
    constexpr float qc = 0.7f, qf = 0.5f, pc = 0.4f, pt = 0.95f;
    const Opponent oref = to_opponent(reference), otest = to_opponent(test);
    const auto cref = perceived(oref, w, h, ppd), ctest = perceived(otest, w, h, ppd);
    const float cmax = std::pow(hyab(hunt(xyz_to_lab(rgb_to_xyz({0, 1, 0}))),
                                     hunt(xyz_to_lab(rgb_to_xyz({0, 0, 1})))), qc);
    const auto fk = feature_kernels(ppd);
    const Features fref = features(oref.luminance, w, h, fk), ftest = features(otest.luminance, w, h, fk);
    std::vector<float> out(cref.size());
    const float pccmax = pc * cmax;
    for (size_t i = 0; i < out.size(); ++i) {
        float dc = std::pow(hyab(cref[i], ctest[i]), qc);
        dc = dc < pccmax ? dc * (pt / pccmax) : pt + (dc - pccmax) / (cmax - pccmax) * (1.0f - pt);
        const float de = std::abs(fref.edge[i] - ftest.edge[i]);
        const float dp = std::abs(fref.point[i] - ftest.point[i]);
        const float df = std::pow(std::max(de, dp) / std::sqrt(2.0f), qf);
        out[i] = std::clamp(std::pow(dc, 1.0f - df), 0.0f, 1.0f);
    }
    return out;
}

} // namespace fovea::render

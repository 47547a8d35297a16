#include "calibration.h"

#include <algorithm>
#include <cmath>

namespace fovea {

namespace {

constexpr size_t kTerms = 6;

void terms(double u, double v, double* t) {
    t[0] = 1;
    t[1] = u;
    t[2] = v;
    t[3] = u * v;
    t[4] = u * u;
    t[5] = v * v;
}

// Least squares A x = b for the columns of A (n x 6, column-major) by
// one-sided Jacobi SVD: rotates column pairs until orthogonal; then
// A = U S V^T with U's columns A's columns / S. Returns the singular values.
struct Svd {
    std::vector<double> a; // n x 6, column-major, becomes U S
    std::array<double, kTerms * kTerms> v{};
    std::array<double, kTerms> s{};
    size_t n = 0;

    void compute() {
        for (size_t i = 0; i < kTerms; ++i) v[i * kTerms + i] = 1;
        for (int sweep = 0; sweep < 60; ++sweep) {
            double off = 0;
            for (size_t p = 0; p < kTerms; ++p)
                for (size_t q = p + 1; q < kTerms; ++q) {
                    double alpha = 0, beta = 0, gamma = 0;
                    for (size_t i = 0; i < n; ++i) {
                        const double x = a[p * n + i], y = a[q * n + i];
                        alpha += x * x;
                        beta += y * y;
                        gamma += x * y;
                    }
                    if (alpha == 0 || beta == 0) continue;
                    const double c0 = std::fabs(gamma) / std::sqrt(alpha * beta);
                    off = std::max(off, c0);
                    if (c0 < 1e-15) continue;
                    const double zeta = (beta - alpha) / (2 * gamma);
                    const double t = std::copysign(1.0, zeta) / (std::fabs(zeta) + std::sqrt(1 + zeta * zeta));
                    const double c = 1 / std::sqrt(1 + t * t), s1 = c * t;
                    for (size_t i = 0; i < n; ++i) {
                        const double x = a[p * n + i], y = a[q * n + i];
                        a[p * n + i] = c * x - s1 * y;
                        a[q * n + i] = s1 * x + c * y;
                    }
                    for (size_t i = 0; i < kTerms; ++i) {
                        const double x = v[i * kTerms + p], y = v[i * kTerms + q];
                        v[i * kTerms + p] = c * x - s1 * y;
                        v[i * kTerms + q] = s1 * x + c * y;
                    }
                }
            if (off < 1e-15) break;
        }
        for (size_t j = 0; j < kTerms; ++j) {
            double ss = 0;
            for (size_t i = 0; i < n; ++i) ss += a[j * n + i] * a[j * n + i];
            s[j] = std::sqrt(ss);
        }
    }
    double condition() const {
        const double mx = *std::max_element(s.begin(), s.end()), mn = *std::min_element(s.begin(), s.end());
        return mn > 0 ? mx / mn : INFINITY;
    }
    // x = V S^-1 U^T b = V S^-2 (U S)^T b
    std::array<double, kTerms> solve(const std::vector<double>& b) const {
        std::array<double, kTerms> w{}, x{};
        for (size_t j = 0; j < kTerms; ++j) {
            double d = 0;
            for (size_t i = 0; i < n; ++i) d += a[j * n + i] * b[i];
            w[j] = s[j] > 0 ? d / (s[j] * s[j]) : 0;
        }
        for (size_t i = 0; i < kTerms; ++i)
            for (size_t j = 0; j < kTerms; ++j) x[i] += v[i * kTerms + j] * w[j];
        return x;
    }
};

// Angle (deg) between the directions from the eye (on the axis at the viewing
// distance) to two screen points.
double angle_deg(const ViewGeometry& g, double x1, double y1, double x2, double y2) {
    auto dir = [&](double x, double y, double* d) {
        d[0] = (x - g.width_px / 2) * g.width_m / g.width_px;
        d[1] = (y - g.height_px / 2) * g.height_m / g.height_px;
        d[2] = g.distance_m;
    };
    double a[3], b[3];
    dir(x1, y1, a);
    dir(x2, y2, b);
    const double cr[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    const double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    return std::atan2(std::sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]), dot) / kDeg; // stable for tiny angles
}

double median_of(std::vector<double> v) {
    if (v.empty()) return NAN;
    const size_t m = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + m, v.end());
    if (v.size() % 2) return v[m];
    const double hi = v[m];
    return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + m));
}

} // namespace

bool PolyMap::map(double rx, double ry, double& x, double& y) const {
    if (!valid || !std::isfinite(rx) || !std::isfinite(ry)) return false;
    double t[kTerms];
    terms((rx - cx) / sx, (ry - cy) / sy, t);
    x = y = 0;
    for (size_t i = 0; i < kTerms; ++i) {
        x += ax[i] * t[i];
        y += ay[i] * t[i];
    }
    if (degrees) {
        if (!(std::fabs(x) < 89 && std::fabs(y) < 89)) return false; // beyond the screen plane
        x = geometry.x_px(x);
        y = geometry.y_px(y);
    }
    return std::isfinite(x) && std::isfinite(y) && std::fabs(x) < 1e7 && std::fabs(y) < 1e7;
}

CalibrationResult fit_calibration(const std::vector<CalTarget>& targets, const CalibrationParams& p) {
    CalibrationResult r;
    std::vector<size_t> keep;
    for (size_t i = 0; i < targets.size(); ++i) {
        const CalTarget& t = targets[i];
        if (std::isfinite(t.raw_x) && std::isfinite(t.raw_y) && std::isfinite(t.target_x_px) && std::isfinite(t.target_y_px))
            keep.push_back(i);
        else
            r.dropped.push_back(i); // no usable data for this target
    }
    r.residual_deg.assign(targets.size(), NAN);
    const size_t min_n = std::max(p.min_targets, kTerms);
    for (;;) {
        if (keep.size() < min_n) {
            r.error = "calibration needs at least " + std::to_string(min_n) + " usable targets, have " +
                      std::to_string(keep.size());
            return r;
        }
        {   // Targets on a line cannot fix a 2D mapping, whatever the raw noise says.
            double mx = 0, my = 0, sxx = 0, syy = 0, sxy = 0;
            for (size_t i : keep) { mx += targets[i].target_x_px; my += targets[i].target_y_px; }
            mx /= double(keep.size());
            my /= double(keep.size());
            for (size_t i : keep) {
                const double dx = (targets[i].target_x_px - mx) / p.geometry.width_px;
                const double dy = (targets[i].target_y_px - my) / p.geometry.height_px;
                sxx += dx * dx; syy += dy * dy; sxy += dx * dy;
            }
            const double tr = sxx + syy, det = sxx * syy - sxy * sxy;
            const double lmin = tr / 2 - std::sqrt(std::max(0.0, tr * tr / 4 - det));
            if (!(lmin > 0.01 * tr)) {
                r.error = "calibration targets are (nearly) collinear on screen: they must span both axes";
                return r;
            }
        }
        // Normalise raw to about [-1, 1] around the targets' centre.
        PolyMap m;
        double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
        for (size_t i : keep) {
            x0 = std::min(x0, targets[i].raw_x); x1 = std::max(x1, targets[i].raw_x);
            y0 = std::min(y0, targets[i].raw_y); y1 = std::max(y1, targets[i].raw_y);
        }
        m.cx = (x0 + x1) / 2;
        m.cy = (y0 + y1) / 2;
        m.sx = (x1 - x0) / 2;
        m.sy = (y1 - y0) / 2;
        if (!(m.sx > 1e-12 && m.sy > 1e-12)) {
            r.error = "raw measure does not vary across the targets (degenerate calibration)";
            return r;
        }
        Svd svd;
        svd.n = keep.size();
        svd.a.assign(kTerms * svd.n, 0);
        std::vector<double> bx(svd.n), by(svd.n);
        for (size_t k = 0; k < svd.n; ++k) {
            const CalTarget& t = targets[keep[k]];
            double tt[kTerms];
            terms((t.raw_x - m.cx) / m.sx, (t.raw_y - m.cy) / m.sy, tt);
            for (size_t j = 0; j < kTerms; ++j) svd.a[j * svd.n + k] = tt[j];
            bx[k] = p.fit_in_degrees ? p.geometry.x_deg(t.target_x_px) : t.target_x_px;
            by[k] = p.fit_in_degrees ? p.geometry.y_deg(t.target_y_px) : t.target_y_px;
        }
        svd.compute();
        r.condition = svd.condition();
        if (!(r.condition <= p.max_condition)) {
            r.error = "calibration matrix ill-conditioned (condition number " + std::to_string(r.condition) +
                      " > " + std::to_string(p.max_condition) + "): targets too few or collinear";
            return r;
        }
        m.ax = svd.solve(bx);
        m.ay = svd.solve(by);
        m.valid = true;
        m.degrees = p.fit_in_degrees;
        m.geometry = p.geometry;
        // Residuals in degrees at every target (dropped ones too, for the report).
        std::vector<double> res;
        size_t worst = keep[0];
        double worst_res = -1;
        for (size_t i = 0; i < targets.size(); ++i) {
            double x, y;
            if (!m.map(targets[i].raw_x, targets[i].raw_y, x, y)) continue;
            r.residual_deg[i] = angle_deg(p.geometry, x, y, targets[i].target_x_px, targets[i].target_y_px);
        }
        for (size_t i : keep) {
            res.push_back(r.residual_deg[i]);
            if (r.residual_deg[i] > worst_res) {
                worst_res = r.residual_deg[i];
                worst = i;
            }
        }
        const double med = median_of(res);
        if (worst_res > p.outlier_deg && worst_res > p.outlier_factor * med && keep.size() > min_n) {
            r.dropped.push_back(worst);
            keep.erase(std::find(keep.begin(), keep.end(), worst));
            continue;
        }
        r.map = m;
        r.ok = true;
        double sum = 0;
        for (double v : res) sum += v;
        r.residual_mean_deg = sum / double(res.size());
        r.residual_max_deg = worst_res;
        return r;
    }
}

ValidationReport validate(const std::vector<ValidationTarget>& targets, const ViewGeometry& g) {
    ValidationReport rep;
    double acc_sum = 0, rms_sum = 0, sd_sum = 0;
    size_t used = 0;
    for (const ValidationTarget& t : targets) {
        TargetQuality q;
        double mx = 0, my = 0;
        std::vector<std::array<double, 2>> s;
        for (const auto& p : t.samples_px)
            if (std::isfinite(p[0]) && std::isfinite(p[1])) s.push_back(p);
        q.samples = s.size();
        if (s.size() < 2) {
            q.accuracy_deg = q.rms_s2s_deg = q.sd_deg = NAN;
            rep.targets.push_back(q);
            continue;
        }
        for (const auto& p : s) { mx += p[0]; my += p[1]; }
        mx /= double(s.size());
        my /= double(s.size());
        q.accuracy_deg = angle_deg(g, mx, my, t.target_x_px, t.target_y_px);
        double s2 = 0, vx = 0, vy = 0;
        for (size_t i = 1; i < s.size(); ++i) {
            const double th = angle_deg(g, s[i - 1][0], s[i - 1][1], s[i][0], s[i][1]);
            s2 += th * th;
        }
        q.rms_s2s_deg = std::sqrt(s2 / double(s.size() - 1));
        const double mxd = g.x_deg(mx), myd = g.y_deg(my);
        for (const auto& p : s) {
            vx += (g.x_deg(p[0]) - mxd) * (g.x_deg(p[0]) - mxd);
            vy += (g.y_deg(p[1]) - myd) * (g.y_deg(p[1]) - myd);
        }
        q.sd_deg = std::sqrt(vx / double(s.size() - 1) + vy / double(s.size() - 1));
        rep.targets.push_back(q);
        acc_sum += q.accuracy_deg;
        rms_sum += q.rms_s2s_deg;
        sd_sum += q.sd_deg;
        rep.accuracy_max_deg = std::max(rep.accuracy_max_deg, q.accuracy_deg);
        ++used;
    }
    if (used == 0) {
        rep.error = "no validation target has at least 2 valid samples";
        return rep;
    }
    rep.ok = true;
    rep.accuracy_mean_deg = acc_sum / double(used);
    rep.rms_s2s_mean_deg = rms_sum / double(used);
    rep.sd_mean_deg = sd_sum / double(used);
    rep.grade = rep.accuracy_mean_deg < 1.0 && rep.accuracy_max_deg < 1.5   ? "GOOD"
                : rep.accuracy_mean_deg < 1.5 && rep.accuracy_max_deg < 2.0 ? "FAIR"
                                                                           : "POOR";
    return rep;
}

void TargetSampler::begin(double tx, double ty, int64_t onset_ns) {
    tx_ = tx;
    ty_ = ty;
    onset_ = onset_ns;
    n_ = 0;
}

void TargetSampler::push(int64_t t_ns, double a, double b) {
    if (t_ns - onset_ < settle_ns_ || n_ >= kCapacity || !std::isfinite(a) || !std::isfinite(b)) return;
    a_[n_] = a;
    b_[n_] = b;
    ++n_;
}

CalTarget TargetSampler::calibration_target() const {
    CalTarget t;
    t.target_x_px = tx_;
    t.target_y_px = ty_;
    t.raw_x = median_of(std::vector<double>(a_.begin(), a_.begin() + long(n_)));
    t.raw_y = median_of(std::vector<double>(b_.begin(), b_.begin() + long(n_)));
    return t;
}

ValidationTarget TargetSampler::validation_target() const {
    ValidationTarget v;
    v.target_x_px = tx_;
    v.target_y_px = ty_;
    for (size_t i = 0; i < n_; ++i) v.samples_px.push_back({a_[i], b_[i]});
    return v;
}

} // namespace fovea

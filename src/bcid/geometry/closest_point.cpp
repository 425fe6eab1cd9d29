// Closest points on a triangle (Voronoi regions, Ericson 2005) and on a PN patch (projected
// Newton with an active set on the triangle's three constraints w_k >= 0).
#include <bcid/geometry/closest_point.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace bcid::geometry {

TriangleClosestPoint closest_point_on_triangle(const Vec3& q, const Vec3& p0, const Vec3& p1,
                                               const Vec3& p2) {
    const auto result = [&](double w0, double w1, double w2) {
        const Vec3 w(w0, w1, w2);
        const Vec3 x = w0 * p0 + w1 * p1 + w2 * p2;
        return TriangleClosestPoint{w, x, (x - q).squaredNorm()};
    };
    // Ericson's region tests, with his names: a = p0, b = p1, c = p2.
    const Vec3 ab = p1 - p0, ac = p2 - p0, ap = q - p0;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0 && d2 <= 0) return result(1, 0, 0);
    const Vec3 bp = q - p1;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) return result(0, 1, 0);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        const double t = d1 / (d1 - d3);
        return result(1 - t, t, 0);
    }
    const Vec3 cp = q - p2;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0 && d5 <= d6) return result(0, 0, 1);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        const double t = d2 / (d2 - d6);
        return result(1 - t, 0, t);
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return result(0, 1 - t, t);
    }
    const double scale = 1.0 / (va + vb + vc);
    const double w1 = vb * scale, w2 = vc * scale;
    return result(1 - w1 - w2, w1, w2);
}

namespace {

using Mat2 = Eigen::Matrix2d;

// Sufficient decrease of the backtracking line search, and its number of halvings.
constexpr double kArmijo = 1e-4;
constexpr int kMaxHalvings = 60;
// Newton steps shorter than this (barycentric units) skip the line search.
constexpr double kShortStep = 1e-7;

// In (u, v) = (w1, w2): inward normal of the constraint w_k >= 0 (w0 = 1 - u - v) and the
// direction along the edge w_k = 0 (it leaves w_k unchanged exactly).
const Vec2 kInward[3] = {Vec2(-1, -1), Vec2(1, 0), Vec2(0, 1)};
const Vec2 kAlong[3] = {Vec2(-1, 1), Vec2(0, 1), Vec2(1, 0)};

struct Solve {
    Vec3 w;
    double f;  // |P(w) - q|^2 / 2 (m^2)
    int iterations;
    bool converged;
};

// Newton step -H^-1 g, with the Gauss-Newton matrix where H is not positive definite, and a
// scaled steepest descent where that is singular too (a degenerate point of the patch).
Vec2 newton_2d(const Vec2& g, const Mat2& H, const Mat2& Hgn) {
    for (const Mat2* M : {&H, &Hgn})
        if ((*M)(0, 0) > 0 && M->determinant() > 0) return -M->inverse() * g;
    return -g / std::max(Hgn.trace(), std::numeric_limits<double>::min());
}

// 1-D Newton step along direction t, with the Gauss-Newton curvature if H's is not positive.
Vec2 newton_along(const Vec2& t, const Vec2& g, const Mat2& H, const Mat2& Hgn) {
    double curvature = t.dot(H * t);
    if (!(curvature > 0)) curvature = t.dot(Hgn * t);
    curvature = std::max(curvature, std::numeric_limits<double>::min());
    return -(g.dot(t) / curvature) * t;
}

// Largest alpha with w + alpha dw >= 0 for the move d in (u, v), and the constraint it hits.
std::pair<double, int> max_step(const Vec3& w, const Vec2& d) {
    const Vec3 dw(-(d[0] + d[1]), d[0], d[1]);
    double alpha = std::numeric_limits<double>::infinity();
    int hit = -1;
    for (int k = 0; k < 3; ++k)
        if (dw[k] < 0 && -w[k] / dw[k] < alpha) {
            alpha = -w[k] / dw[k];
            hit = k;
        }
    return {alpha, hit};
}

// w moved by alpha d in (u, v); the constraint `hit` (or -1) is clamped to exactly 0.
Vec3 moved(const Vec3& w, const Vec2& d, double alpha, int hit) {
    Vec3 x(w[0] - alpha * (d[0] + d[1]), w[1] + alpha * d[0], w[2] + alpha * d[1]);
    if (hit >= 0) x[hit] = 0.0;
    x = x.cwiseMax(0.0);
    return x / x.sum();
}

Solve projected_newton(const PnPatch& patch, const Vec3& q, const Vec3& start, int max_iterations,
                       double tolerance) {
    Vec3 w = start.cwiseMax(0.0);
    w /= w.sum();
    PatchJet jet = patch_jet(patch, w);
    Vec3 r = jet.position - q;
    double f = 0.5 * r.squaredNorm();
    for (int it = 0; it < max_iterations; ++it) {
        const Vec2 g(jet.du.dot(r), jet.dv.dot(r));
        Mat2 Hgn;
        Hgn << jet.du.dot(jet.du), jet.du.dot(jet.dv), jet.du.dot(jet.dv), jet.dv.dot(jet.dv);
        Mat2 H = Hgn;
        H(0, 0) += jet.duu.dot(r);
        H(0, 1) += jet.duv.dot(r);
        H(1, 0) = H(0, 1);
        H(1, 1) += jet.dvv.dot(r);
        const int zeros = static_cast<int>((w.array() == 0.0).count());
        Vec2 d;
        if (zeros >= 2) {
            // At vertex a: a KKT point unless moving along one of its two edges descends.
            int a = 0;
            w.maxCoeff(&a);
            double steepest = 0.0;
            Vec2 along = Vec2::Zero();
            for (int m = 0; m < 3; ++m) {
                if (m == a) continue;
                const Vec2 t(double(m == 1) - double(a == 1), double(m == 2) - double(a == 2));
                const double slope = g.dot(t) / t.norm();
                if (slope < steepest) {
                    steepest = slope;
                    along = t;
                }
            }
            if (steepest == 0.0) return {w, f, it, true};
            d = newton_along(along, g, H, Hgn);
        } else if (zeros == 1) {
            // On edge k: slide along it until stationary there, and only then leave it if the
            // gradient points into the triangle (releasing earlier zigzags between edge and
            // interior).
            int k = 0;
            w.minCoeff(&k);
            d = newton_along(kAlong[k], g, H, Hgn);
            if (d.cwiseAbs().maxCoeff() <= tolerance) {
                if (!(kInward[k].dot(g) < 0)) return {w, f, it, true};  // KKT point on the edge
                d = newton_2d(g, H, Hgn);
                if (!(kInward[k].dot(d) > 0))
                    d = -g / std::max(Hgn.trace(), std::numeric_limits<double>::min());
            }
        } else {
            d = newton_2d(g, H, Hgn);
        }
        const double slope = g.dot(d);
        if (!(slope < 0)) return {w, f, it, true};  // stationary to rounding
        const auto [alpha_max, hit] = max_step(w, d);
        double alpha = std::min(1.0, alpha_max);
        bool accepted = false;
        for (int halving = 0; halving < kMaxHalvings && !accepted; ++halving, alpha *= 0.5) {
            const bool clamped = alpha == alpha_max;
            const Vec3 w_new = moved(w, d, alpha, clamped ? hit : -1);
            const double f_new = 0.5 * (patch_position(patch, w_new) - q).squaredNorm();
            // Short steps are taken whole: there the decrease of f is below its rounding, while
            // the gradient, and so the Newton step, still has its digits.
            const bool short_step = alpha * d.cwiseAbs().maxCoeff() <= kShortStep;
            if (!(f_new <= f + kArmijo * alpha * slope) && !short_step) continue;
            accepted = true;
            const double step = (w_new - w).cwiseAbs().maxCoeff();
            if (step == 0.0) return {w, f, it + 1, true};  // below the resolution of w
            w = w_new;
            jet = patch_jet(patch, w);
            r = jet.position - q;
            f = 0.5 * r.squaredNorm();
            // Converged inside; on an edge or vertex the next pass checks whether to leave it,
            // and a step onto a new edge or vertex continues there, however short it was.
            if (step <= tolerance && !clamped && zeros == 0) return {w, f, it + 1, true};
        }
        if (!accepted) return {w, f, it + 1, true};  // no measurable decrease: rounding floor
    }
    return {w, f, max_iterations, false};
}

}  // namespace

PatchClosestPoint closest_point_on_patch(const PnPatch& patch, const Vec3& q, const Vec3& start,
                                         const PatchNewtonOptions& options) {
    BCID_ASSERT(q.allFinite() && start.allFinite() && start.sum() > 0,
                "closest_point_on_patch: non-finite query or invalid start");
    Solve s = projected_newton(patch, q, start, options.max_iterations, options.step_tolerance);
    int iterations = s.iterations;
    const bool fallback = !s.converged;
    if (fallback) {
        // Restart from the best sample of a regular grid (or the current iterate, if better).
        const int n = std::max(1, options.fallback_divisions);
        Vec3 best_w = s.w;
        double best_f = s.f;
        for (int i = 0; i <= n; ++i)
            for (int j = 0; i + j <= n; ++j) {
                const Vec3 w(double(i) / n, double(j) / n, double(n - i - j) / n);
                const double f = 0.5 * (patch_position(patch, w) - q).squaredNorm();
                if (f < best_f) {
                    best_f = f;
                    best_w = w;
                }
            }
        s = projected_newton(patch, q, best_w, options.fallback_iterations, options.step_tolerance);
        iterations += s.iterations;
    }
    PatchClosestPoint out;
    out.barycentric = s.w;
    out.point = patch_position(patch, s.w);
    out.squared_distance = (out.point - q).squaredNorm();
    out.iterations = iterations;
    out.converged = s.converged;
    out.used_fallback = fallback;
    return out;
}

}  // namespace bcid::geometry

// Brute-force minimum of a function over a triangle's barycentric coordinates: dense sampling,
// then a shrinking-grid pattern search (no derivatives, no Newton), the reference for the
// closest-point tests.
#pragma once

#include <bcid/core/types.hpp>

#include <algorithm>
#include <functional>

namespace bcid::test {

/// A barycentric point (w0, w1, w2) and the value of the function there.
struct BarycentricMinimum {
    Vec3 w;
    double value;
};

/// (u, v) = (w1, w2) moved into the triangle u, v >= 0, u + v <= 1.
inline Vec3 clamped_barycentric(double u, double v) {
    u = std::max(u, 0.0);
    v = std::max(v, 0.0);
    if (u + v > 1.0) {
        const double excess = (u + v - 1.0) / 2.0;
        u = std::clamp(u - excess, 0.0, 1.0);
        v = 1.0 - u;
    }
    return {1.0 - u - v, u, v};
}

/// Best of the samples w = (i, j, k) / divisions, i + j + k = divisions.
inline BarycentricMinimum sampled_minimum(const std::function<double(const Vec3&)>& f,
                                          int divisions) {
    BarycentricMinimum best{Vec3(1, 0, 0), f(Vec3(1, 0, 0))};
    for (int i = 0; i <= divisions; ++i)
        for (int j = 0; i + j <= divisions; ++j) {
            const Vec3 w(double(divisions - i - j) / divisions, double(i) / divisions,
                         double(j) / divisions);
            const double value = f(w);
            if (value < best.value) best = {w, value};
        }
    return best;
}

/// Pattern search from `start`: a (2 m + 1)^2 grid of half-width h around the best point,
/// shrunk by 4 each round while h > `resolution` (in barycentric units).
inline BarycentricMinimum refined_minimum(const std::function<double(const Vec3&)>& f,
                                          BarycentricMinimum start, double h,
                                          double resolution = 1e-12, int m = 5) {
    for (; h > resolution; h /= 4.0) {
        const BarycentricMinimum centre = start;
        for (int i = -m; i <= m; ++i)
            for (int j = -m; j <= m; ++j) {
                const Vec3 w =
                    clamped_barycentric(centre.w[1] + h * i / m, centre.w[2] + h * j / m);
                const double value = f(w);
                if (value < start.value) start = {w, value};
            }
    }
    return start;
}

/// Dense sampling refined by pattern search.
inline BarycentricMinimum brute_force_minimum(const std::function<double(const Vec3&)>& f,
                                              int divisions = 40) {
    return refined_minimum(f, sampled_minimum(f, divisions), 1.0 / divisions);
}

}  // namespace bcid::test

// Central finite differences for derivative tests.
#pragma once

#include <bcid/core/types.hpp>

#include <functional>

namespace bcid::test {

/// Central-difference Jacobian d f / d x (f: R^n -> R^m) with step h.
inline MatX central_difference_jacobian(const std::function<VecX(const VecX&)>& f, const VecX& x,
                                        double h) {
    const VecX f0 = f(x);
    MatX J(f0.size(), x.size());
    for (Index j = 0; j < x.size(); ++j) {
        VecX xp = x, xm = x;
        xp[j] += h;
        xm[j] -= h;
        J.col(j) = (f(xp) - f(xm)) / (2.0 * h);
    }
    return J;
}

/// Relative difference |a - b|_max / max(|b|_max, floor).
inline double relative_difference(const MatX& a, const MatX& b, double floor = 1e-300) {
    return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), floor);
}

}  // namespace bcid::test

// Rotation samples. The super-Fibonacci spiral places sample i + 1/2 of n on the unit
// quaternion sphere S^3 with radii sqrt(s / n), sqrt(1 - s / n) in two orthogonal planes and
// angles 2 pi s / phi, 2 pi s / psi (phi = sqrt 2, psi the real root of psi^4 = psi + 4).
#include <bcid/geometry/rotation_samples.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace bcid::geometry {

std::vector<Mat3> cube_rotations() {
    std::vector<Mat3> out;
    std::array<int, 3> p = {0, 1, 2};
    do {
        for (int signs = 0; signs < 8; ++signs) {
            Mat3 m = Mat3::Zero();
            for (int i = 0; i < 3; ++i)
                m(i, p[static_cast<size_t>(i)]) = (signs >> i & 1) != 0 ? -1.0 : 1.0;
            if (m.determinant() > 0.0) out.push_back(m);
        }
    } while (std::next_permutation(p.begin(), p.end()));
    return out;
}

std::vector<Mat3> uniform_rotations(Index count) {
    constexpr double kPhi = std::numbers::sqrt2;
    constexpr double kPsi = 1.533751168755204288118041;
    std::vector<Mat3> out;
    for (Index i = 0; i < count; ++i) {
        const double s = static_cast<double>(i) + 0.5;
        const double u = s / static_cast<double>(count);
        const double r = std::sqrt(u), big_r = std::sqrt(1.0 - u);
        const double alpha = 2.0 * std::numbers::pi * s / kPhi,
                     beta = 2.0 * std::numbers::pi * s / kPsi;
        const Eigen::Quaterniond q(big_r * std::cos(beta), r * std::sin(alpha), r * std::cos(alpha),
                                   big_r * std::sin(beta));
        out.push_back(q.normalized().toRotationMatrix());
    }
    return out;
}

}  // namespace bcid::geometry

// Trimmed point-to-plane ICP. The residual of a point is its signed distance r to the surface,
// whose gradient is n = (x - q_s) / r (the face normal inside a face, the direction to the edge
// or vertex elsewhere), so the classic point-to-plane linearisation (Chen and Medioni 1992) is
// Gauss-Newton on the distances; the trimmed set (Chetverikov et al. 2002) is chosen again at
// every pass. Levenberg-Marquardt damping (Marquardt 1963) makes each accepted step lower the
// trimmed sum; directions the surface does not fix (the slide of points over a plane) get no
// step, where plain Gauss-Newton would take an unbounded one.
#include <bcid/registration/rigid_icp.hpp>

#include <bcid/core/error.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace bcid::registration {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

constexpr double kInitialDamping = 1e-3;
constexpr double kDampingUp = 10.0, kDampingDown = 3.0;
constexpr double kMinDamping = 1e-9;
constexpr double kGaussNewtonDamping = 1.0;
constexpr double kRankTolerance = 1e-9;

Index kept_count(Index n, double keep_fraction) {
    return std::clamp<Index>(static_cast<Index>(std::ceil(keep_fraction * static_cast<double>(n))),
                             1, n);
}

// Squared distances (m^2) of the closest points.
VecX squared_distances(const std::vector<geometry::ClosestPoint>& cps) {
    VecX out(static_cast<Index>(cps.size()));
    for (size_t i = 0; i < cps.size(); ++i)
        out[static_cast<Index>(i)] = cps[i].signed_distance * cps[i].signed_distance;
    return out;
}

// Indices of the `keep` smallest squared distances (lowest index first on ties), unordered.
std::vector<Index> closest_share(const VecX& squared, Index keep) {
    std::vector<Index> order(static_cast<size_t>(squared.size()));
    std::iota(order.begin(), order.end(), Index{0});
    std::nth_element(order.begin(), order.begin() + (keep - 1), order.end(), [&](Index a, Index b) {
        return squared[a] < squared[b] || (squared[a] == squared[b] && a < b);
    });
    order.resize(static_cast<size_t>(keep));
    return order;
}

// The normal equations of one pass, in the unknowns (size w, v): the rotation vector w (rad)
// scaled by the length scale, so that all six columns are lengths, and the translation v (m).
struct Linearisation {
    double sum = 0.0;  // sum of the kept squared distances (m^2)
    Mat6 normal = Mat6::Zero();
    Vec6 gradient = Vec6::Zero();
    Vec3 centre = Vec3::Zero();  // the rotation is about the kept points' centroid (m)
    double radius = 0.0;         // their largest distance from it (m)
};

Linearisation linearise(const MatX3& moved, const geometry::PnSurface& surface, Index keep,
                        double size) {
    const auto cps = surface.closest_points(moved);
    const std::vector<Index> kept = closest_share(squared_distances(cps), keep);
    Linearisation out;
    for (const Index i : kept) out.centre += moved.row(i).transpose();
    out.centre /= static_cast<double>(kept.size());
    for (const Index i : kept) {
        const geometry::ClosestPoint& cp = cps[static_cast<size_t>(i)];
        const Vec3 x = moved.row(i).transpose();
        const double r = cp.signed_distance;
        const Vec3 n = std::abs(r) > 1e-12 * size ? Vec3((x - cp.point) / r) : cp.normal;
        Vec6 row;
        row << (x - out.centre).cross(n) / size, n;
        out.normal += row * row.transpose();
        out.gradient += row * r;
        out.sum += r * r;
        out.radius = std::max(out.radius, (x - out.centre).norm());
    }
    return out;
}

// The Levenberg-Marquardt step, Marquardt's scaling by the diagonal. Directions the surface
// does not fix (eigenvalues below kRankTolerance of the largest, as the slide of points over a
// plane) get no step: rounding in the normals would otherwise drive them.
Vec6 damped_step(const Linearisation& l, double damping) {
    Mat6 damped = l.normal;
    damped.diagonal() *= 1.0 + damping;
    const Eigen::SelfAdjointEigenSolver<Mat6> eig(damped);
    const double cutoff = kRankTolerance * eig.eigenvalues().maxCoeff();
    Vec6 step = Vec6::Zero();
    for (int k = 0; k < 6; ++k)
        if (eig.eigenvalues()[k] > cutoff)
            step -= eig.eigenvectors().col(k) *
                    (eig.eigenvectors().col(k).dot(l.gradient) / eig.eigenvalues()[k]);
    return step;
}

}  // namespace

IcpResult refine_rigidly(const MatX3& points, const geometry::PnSurface& surface,
                         const RigidTransform& start, double size, const IcpOptions& options) {
    if (points.rows() == 0) fail("rigid ICP: no points");
    if (!(size > 0.0)) fail("rigid ICP: the length scale must be positive, got {}", size);
    const Index keep = kept_count(points.rows(), options.keep_fraction);
    const auto kept = static_cast<double>(keep);
    const double tolerance = options.tolerance * size;
    IcpResult out;
    out.transform = start;
    Linearisation current = linearise(start.apply(points), surface, keep, size);
    out.iterations = 1;
    double damping = kInitialDamping;
    while (out.iterations < options.max_iterations) {
        const Vec6 step = damped_step(current, damping);
        const Vec3 w = step.head<3>() / size, v = step.tail<3>();
        const double motion = w.norm() * current.radius + v.norm();
        const Mat3 turn =
            Eigen::AngleAxisd(w.norm(), w.norm() > 0.0 ? Vec3(w.normalized()) : Vec3::UnitZ())
                .toRotationMatrix();
        const RigidTransform candidate{
            turn * out.transform.rotation,
            turn * (out.transform.translation - current.centre) + current.centre + v};
        const Linearisation next = linearise(candidate.apply(points), surface, keep, size);
        ++out.iterations;
        if (next.sum < current.sum) {
            const double change = std::sqrt(current.sum / kept) - std::sqrt(next.sum / kept);
            out.transform = candidate;
            current = next;
            // A small change after a strongly damped step says little: only a step of at least
            // half Gauss-Newton's (damping <= 1) ends the iteration. Not stricter: where closest
            // points change faces the distance has kinks, and near the minimum the damping
            // settles between 0.01 and 0.1.
            const bool near_gauss_newton = damping <= kGaussNewtonDamping;
            damping = std::max(damping / kDampingDown, kMinDamping);
            if (near_gauss_newton && (change <= tolerance || motion <= tolerance)) {
                out.converged = true;
                break;
            }
        } else {
            damping *= kDampingUp;
            // No shorter step in this direction can lower the sum by a measurable amount.
            if (motion <= tolerance) {
                out.converged = true;
                break;
            }
        }
    }
    out.rms = std::sqrt(current.sum / kept);
    return out;
}

double trimmed_rms_distance(const MatX3& points, const geometry::PnSurface& surface,
                            double keep_fraction) {
    if (points.rows() == 0) fail("trimmed RMS distance: no points");
    const Index keep = kept_count(points.rows(), keep_fraction);
    const VecX squared = squared_distances(surface.closest_points(points));
    double sum = 0.0;
    for (const Index i : closest_share(squared, keep)) sum += squared[i];
    return std::sqrt(sum / static_cast<double>(keep));
}

}  // namespace bcid::registration

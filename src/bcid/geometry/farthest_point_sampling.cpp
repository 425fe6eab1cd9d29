// Greedy farthest-point sampling (Gonzalez 1985), keeping each point's squared distance to the
// chosen set and updating it with every new choice.
#include <bcid/geometry/farthest_point_sampling.hpp>

#include <limits>
#include <numeric>

namespace bcid::geometry {

std::vector<Index> farthest_point_sampling(const MatX3& points, Index count) {
    const Index n = points.rows();
    std::vector<Index> out;
    if (count >= n) {
        out.resize(static_cast<size_t>(n));
        std::iota(out.begin(), out.end(), Index{0});
        return out;
    }
    if (count <= 0) return out;
    const Eigen::RowVector3d centroid = points.colwise().mean();
    VecX nearest = (points.rowwise() - centroid).rowwise().squaredNorm();
    Index next = 0;
    nearest.maxCoeff(&next);
    nearest.setConstant(std::numeric_limits<double>::infinity());
    while (static_cast<Index>(out.size()) < count) {
        out.push_back(next);
        nearest = nearest.cwiseMin((points.rowwise() - points.row(next)).rowwise().squaredNorm());
        nearest.maxCoeff(&next);
    }
    return out;
}

}  // namespace bcid::geometry

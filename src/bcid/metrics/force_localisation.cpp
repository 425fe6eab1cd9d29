// Significant-force node sets and their precision, recall and F1.
#include <bcid/metrics/force_localisation.hpp>

#include <bcid/core/error.hpp>

#include <cmath>
#include <limits>

namespace bcid::metrics {

namespace {

// Number of nodes of `from` with a node of `to` within `distance` (brute force: the sets are
// surface patches of at most a few thousand nodes).
Index count_within(const MatX3& positions, const std::vector<Index>& from,
                   const std::vector<Index>& to, double distance) {
    const double d2 = distance * distance;
    Index count = 0;
    for (const Index i : from)
        for (const Index j : to)
            if (i == j || (positions.row(i) - positions.row(j)).squaredNorm() <= d2) {
                ++count;
                break;
            }
    return count;
}

}  // namespace

std::vector<Index> significant_nodes(const MatX3& forces, double fraction) {
    if (!(fraction >= 0.0 && fraction <= 1.0))
        fail("force threshold fraction {} is outside [0, 1]", fraction);
    const VecX magnitude = forces.rowwise().norm();
    std::vector<Index> out;
    if (magnitude.size() == 0) return out;
    const double threshold = fraction * magnitude.maxCoeff();
    for (Index i = 0; i < magnitude.size(); ++i)
        if (magnitude[i] > 0.0 && magnitude[i] >= threshold) out.push_back(i);
    return out;
}

LocalisationScores localisation_scores(const MatX3& positions, const std::vector<Index>& truth,
                                       const std::vector<Index>& identified,
                                       double match_distance) {
    if (!(match_distance >= 0.0)) fail("match distance {} m is negative", match_distance);
    for (const auto* set : {&truth, &identified})
        for (const Index i : *set)
            if (i < 0 || i >= positions.rows())
                fail("node {} is outside 0..{}", i, positions.rows() - 1);
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    LocalisationScores s;
    s.truth_nodes = static_cast<Index>(truth.size());
    s.identified_nodes = static_cast<Index>(identified.size());
    s.matched = count_within(positions, identified, truth, match_distance);
    s.recalled = count_within(positions, truth, identified, match_distance);
    s.precision = identified.empty()
                      ? kNaN
                      : static_cast<double>(s.matched) / static_cast<double>(s.identified_nodes);
    s.recall =
        truth.empty() ? kNaN : static_cast<double>(s.recalled) / static_cast<double>(s.truth_nodes);
    // Nothing found (or nothing right) scores 0 even if the other ratio is undefined.
    if (s.precision == 0.0 || s.recall == 0.0)
        s.f1 = 0.0;
    else if (std::isnan(s.precision) || std::isnan(s.recall))
        s.f1 = kNaN;
    else
        s.f1 = 2.0 * s.precision * s.recall / (s.precision + s.recall);
    return s;
}

}  // namespace bcid::metrics

// Global and per-region balance of identified against true constraint forces.
#include <bcid/metrics/force_balance.hpp>

#include <bcid/core/error.hpp>
#include <bcid/metrics/nearest_node.hpp>

#include <algorithm>
#include <limits>
#include <utility>

namespace bcid::metrics {

namespace {

constexpr double kBalanceNaN = std::numeric_limits<double>::quiet_NaN();

void check_rows(const MatX3& truth_forces, const MatX3& identified_forces, Index num_nodes) {
    if (truth_forces.rows() != num_nodes || identified_forces.rows() != num_nodes)
        fail(
            "force balance needs one row per node: {} nodes, {} truth forces, {} identified "
            "forces",
            num_nodes, truth_forces.rows(), identified_forces.rows());
}

}  // namespace

GlobalBalance global_balance(const MatX3& truth_forces, const MatX3& identified_forces) {
    check_rows(truth_forces, identified_forces, truth_forces.rows());
    GlobalBalance b;
    // Row by row: the same field gives the same bits whatever its alignment in memory.
    for (Index i = 0; i < truth_forces.rows(); ++i) {
        b.truth_resultant += truth_forces.row(i).transpose();
        b.identified_resultant += identified_forces.row(i).transpose();
        b.truth_magnitude += truth_forces.row(i).norm();
    }
    b.rel_error = (b.identified_resultant - b.truth_resultant).norm() /
                  std::max(b.truth_magnitude, kTinyForce);
    return b;
}

RegionBalances region_balance(const MatX3& positions, const std::vector<ConstraintRegion>& regions,
                              const MatX3& truth_forces, const MatX3& identified_forces,
                              double distance, double significant_share) {
    const Index nv = positions.rows();
    check_rows(truth_forces, identified_forces, nv);
    if (!(significant_share >= 0.0 && significant_share <= 1.0))
        fail("significant region share {} is outside [0, 1]", significant_share);
    std::vector<Index> region_of(static_cast<size_t>(nv), -1);
    std::vector<Index> all_nodes;
    for (size_t r = 0; r < regions.size(); ++r)
        for (const Index i : regions[r].nodes) {
            if (i < 0 || i >= nv) fail("node {} is outside 0..{}", i, nv - 1);
            if (region_of[static_cast<size_t>(i)] >= 0)
                fail("node {} is in regions {} and {}: regions must not overlap", i,
                     region_of[static_cast<size_t>(i)], r);
            region_of[static_cast<size_t>(i)] = static_cast<Index>(r);
            all_nodes.push_back(i);
        }
    RegionBalances out;
    out.distance = distance;
    out.significant_share = significant_share;
    std::vector<RegionBalance> balances(regions.size());
    for (size_t r = 0; r < regions.size(); ++r) {
        balances[r].region = regions[r];
        for (const Index i : regions[r].nodes) {
            balances[r].truth_resultant += truth_forces.row(i).transpose();
            balances[r].centroid += positions.row(i).transpose();
        }
        if (!regions[r].nodes.empty())
            balances[r].centroid /= static_cast<double>(regions[r].nodes.size());
    }
    const std::vector<Index> nearest = nearest_nodes_within(positions, all_nodes, distance);
    for (Index i = 0; i < nv; ++i) {
        const Vec3 f = identified_forces.row(i);
        if (f.isZero(0.0)) continue;
        const Index node = nearest[static_cast<size_t>(i)];
        if (node < 0) {
            out.unassigned_force += f.norm();
            continue;
        }
        RegionBalance& b = balances[static_cast<size_t>(region_of[static_cast<size_t>(node)])];
        b.identified_resultant += f;
        ++b.identified_nodes;
    }
    double largest = 0.0;
    for (const RegionBalance& b : balances) largest = std::max(largest, b.truth_resultant.norm());
    for (RegionBalance& b : balances) {
        const double truth = b.truth_resultant.norm();
        b.share = largest > 0.0 ? truth / largest : kBalanceNaN;
        b.rel_error =
            truth > 0.0 ? (b.identified_resultant - b.truth_resultant).norm() / truth : kBalanceNaN;
    }
    // A stable sort keeps the input order (constraint_regions: by smallest node) among ties.
    std::stable_sort(balances.begin(), balances.end(),
                     [](const RegionBalance& a, const RegionBalance& b) {
                         return a.truth_resultant.norm() > b.truth_resultant.norm();
                     });
    out.worst_rel_error = kBalanceNaN;
    for (size_t r = 0; r < balances.size(); ++r) {
        const RegionBalance& b = balances[r];
        if (!(b.share >= significant_share)) continue;
        ++out.significant_regions;
        if (out.worst_region < 0 || b.rel_error > out.worst_rel_error) {
            out.worst_rel_error = b.rel_error;
            out.worst_region = static_cast<Index>(r);
        }
    }
    out.regions = std::move(balances);
    return out;
}

}  // namespace bcid::metrics

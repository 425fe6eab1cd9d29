// The force recovery figures assembled from force_near_truth, constraint_regions,
// force_balance and nodes_under_data.
#include <bcid/metrics/force_recovery.hpp>

#include <bcid/core/error.hpp>
#include <bcid/metrics/force_localisation.hpp>
#include <bcid/metrics/nodes_under_data.hpp>

namespace bcid::metrics {

namespace {
constexpr int kRecoveryFixedKind = 1;  // constraint_kind of a fixed node (simulation::NodeConstraintKind)
}  // namespace

ForceRecovery force_recovery(const MatX3& truth_positions, const MatX4i& truth_tets,
                             const MatX3& truth_forces, const VecXi& truth_kinds,
                             const MatX3& identified_forces, const ForceRecoveryOptions& options,
                             const std::optional<mesh::SurfaceMesh>& data) {
    const Index nv = truth_positions.rows();
    if (truth_forces.rows() != nv || identified_forces.rows() != nv)
        fail(
            "force recovery needs one row per node: {} truth positions, {} truth forces, {} "
            "identified forces",
            nv, truth_forces.rows(), identified_forces.rows());
    if (!(options.near_fraction >= 0.0))
        fail("near fraction {} of the size is negative", options.near_fraction);
    if (!(options.data_tolerance_fraction >= 0.0))
        fail("data tolerance {} of the size is negative", options.data_tolerance_fraction);
    ForceRecovery out;
    out.size = bounding_box_diagonal(truth_positions);
    out.near_distance = options.near_fraction * out.size;
    if (truth_kinds.size() != 0 && truth_kinds.size() != nv)
        fail("force recovery: {} constraint kinds for {} nodes", truth_kinds.size(), nv);
    // Every node with F_t != 0, and every fixed node whatever its reaction: a held node inside
    // a clamped patch carries none (exactly none when the solver eliminates its dofs) but is
    // part of the support all the same.
    std::vector<Index> truth_nodes;
    for (Index i = 0; i < nv; ++i)
        if (truth_forces.row(i).squaredNorm() > 0.0 || (truth_kinds.size() != 0 && truth_kinds[i] == kRecoveryFixedKind))
            truth_nodes.push_back(i);
    out.truth_nodes = static_cast<Index>(truth_nodes.size());
    if (data) {
        out.under_data = true;
        out.data_tolerance = options.data_tolerance_fraction * out.size;
        truth_nodes = nodes_under_data(truth_positions, truth_nodes, data->positions, data->faces,
                                       out.data_tolerance);
    }
    out.kept_truth_nodes = static_cast<Index>(truth_nodes.size());
    out.near = force_near_truth(truth_positions, truth_nodes, identified_forces, out.near_distance);
    const std::vector<ConstraintRegion> regions =
        constraint_regions(truth_tets, nv, truth_nodes, truth_kinds);
    out.regions = region_balance(truth_positions, regions, truth_forces, identified_forces,
                                 out.near_distance, options.significant_share);
    out.global = global_balance(truth_forces, identified_forces);
    return out;
}

}  // namespace bcid::metrics

// Global rigid alignment. The starting rotations pair the principal frames of target and
// source in all 24 ways (every axis matching, every sign) and add a uniform spiral over SO(3)
// between them, for partial views, whose principal axes are not the source's; each rotation
// is tried with three translations. The search scores each start by the trimmed RMS after a
// short ICP on a farthest-point subset; only the best distinct poses are refined on all
// points. The score is the distance of the target points to the source surface only, not the
// converse, so that a partial view, which covers part of the source, scores as well as a full
// target.
#include <bcid/registration/rigid_alignment.hpp>

#include <bcid/core/error.hpp>
#include <bcid/geometry/farthest_point_sampling.hpp>
#include <bcid/geometry/pn_surface.hpp>
#include <bcid/geometry/principal_axes.hpp>
#include <bcid/geometry/rotation_samples.hpp>
#include <bcid/registration/rigid_icp.hpp>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace bcid::registration {

namespace {

// Two poses are one when their rotations differ by less than this (degrees) and they put the
// target's centroid within kSamePlace of the size of each other.
constexpr double kSameAngleDeg = 5.0;
constexpr double kSamePlace = 0.01;
// Shift of the translation starts along the target's thinnest axis, as a fraction of the
// source's half-extent sqrt(3 m) along it (m its second moment there: a^2 / 3 on a sphere of
// radius a). A partial view's centroid lies off the source's, towards the viewer, along that
// axis: at a / 2 for the half of a sphere facing the viewer, 3 a / 4 for the cap within 60
// degrees of the view.
constexpr double kViewShift = 0.6;
// Search scores (on a subset, not converged) within this fraction of the best are refined
// too, up to kMostRefinedPoses poses: enough for the eight poses of a square-section beam.
constexpr double kSearchTiedFraction = 0.1;
constexpr Index kMostRefinedPoses = 12;
// A far alignment's trimmed pose replaces the least-squares one when the RMS distance of its
// closest points is at most this fraction of the least-squares pose's (AlignmentOptions::
// deformed_keep_fraction).
constexpr double kDeformedGain = 0.5;
// Its search runs this many times the closest-point passes from each start: half the points
// trimmed, a rough pose moves less per pass, and a rigid part of the target that holds 40 % of
// it (a folded flap) fits nearly as closely as the 60 % that did not move, so both must be
// reached (the folded bar of the tests: 6 passes found the flap's pose, 12 and more the body's).
constexpr Index kDeformedSearchFactor = 3;

// The starts: every pairing rotation between the two principal frames, each with the centroids
// matched and with the target shifted either way along its thinnest axis.
std::vector<RigidTransform> starting_poses(const geometry::PrincipalAxes& from,
                                           const geometry::PrincipalAxes& to,
                                           Index uniform_starts) {
    std::vector<Mat3> pairings = geometry::cube_rotations();
    for (const Mat3& r : geometry::uniform_rotations(uniform_starts)) pairings.push_back(r);
    const Mat3 covariance = to.axes * to.moments.asDiagonal() * to.axes.transpose();
    std::vector<RigidTransform> out;
    for (const Mat3& g : pairings) {
        const Mat3 rotation = to.axes * g * from.axes.transpose();
        const Vec3 centred = to.centroid - rotation * from.centroid;
        const Vec3 u = rotation * from.axes.col(2);
        const double shift = kViewShift * std::sqrt(3.0 * u.dot(covariance * u));
        for (const double side : {0.0, 1.0, -1.0})
            out.push_back({rotation, centred + side * shift * u});
    }
    return out;
}

// The ICP from each start, in parallel; each result depends on its start only.
std::vector<IcpResult> refine_all(const MatX3& points, const geometry::PnSurface& surface,
                                  const std::vector<RigidTransform>& starts, double size,
                                  const IcpOptions& options) {
    std::vector<IcpResult> out(starts.size());
    tbb::parallel_for(size_t{0}, starts.size(), [&](size_t k) {
        out[k] = refine_rigidly(points, surface, starts[k], size, options);
    });
    return out;
}

// One pass of the search and refinement: its chosen pose, where it started, its distinct poses.
struct Stage {
    IcpResult best;
    Index start = 0;
    Index tied_poses = 0;
    std::vector<AlignmentCandidate> candidates;
};

// Indices of `results` ordered by score (RMS), then by index.
std::vector<size_t> by_score(const std::vector<IcpResult>& results) {
    std::vector<size_t> order(results.size());
    std::iota(order.begin(), order.end(), size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return results[a].rms < results[b].rms; });
    return order;
}

void check_options(const AlignmentOptions& o) {
    const auto at_least = [](const char* name, Index value, Index least) {
        if (value < least)
            fail("rigid alignment: {} must be at least {}, got {}", name, least, value);
    };
    at_least("max_iterations", o.max_iterations, 1);
    at_least("uniform_starts", o.uniform_starts, 0);
    at_least("search_points", o.search_points, 3);
    at_least("search_iterations", o.search_iterations, 1);
    at_least("refined_poses", o.refined_poses, 1);
    for (const auto& [name, value] : {std::pair{"keep_fraction", o.keep_fraction},
                                      std::pair{"search_keep_fraction", o.search_keep_fraction},
                                      std::pair{"deformed_keep_fraction", o.deformed_keep_fraction}})
        if (!(value > 0.0 && value <= 1.0))
            fail("rigid alignment: {} must be in (0, 1], got {}", name, value);
    if (!(o.warn_rms_fraction > 0.0))
        fail("rigid alignment: warn_rms_fraction must be positive, got {}", o.warn_rms_fraction);
}

}  // namespace

AlignmentResult align_rigidly(const MatX3& target, const mesh::SurfaceMesh& source,
                              const AlignmentOptions& options) {
    check_options(options);
    if (target.rows() < 3)
        fail("rigid alignment: {} target points; at least 3 are needed", target.rows());
    for (Index i = 0; i < target.rows(); ++i)
        if (!target.row(i).allFinite())
            fail("rigid alignment: target point {} is not finite ({}, {}, {})", i, target(i, 0),
                 target(i, 1), target(i, 2));
    geometry::PnSurfaceOptions flat;
    flat.kind = geometry::SurfaceKind::Flat;
    const geometry::PnSurface surface(source.positions, source.faces, flat);
    AlignmentResult out;
    out.size = bounding_box_diagonal(source.positions);

    // The subset is spread evenly over the target whatever its sampling, so that its principal
    // axes approach the area-weighted ones of the source for a full target.
    const std::vector<Index> subset =
        geometry::farthest_point_sampling(target, options.search_points);
    MatX3 sample(static_cast<Index>(subset.size()), 3);
    for (size_t k = 0; k < subset.size(); ++k)
        sample.row(static_cast<Index>(k)) = target.row(subset[k]);
    const std::vector<RigidTransform> starts = starting_poses(
        geometry::principal_axes(sample), geometry::principal_axes(source.positions, source.faces),
        options.uniform_starts);
    out.starts = static_cast<Index>(starts.size());
    const Vec3 centroid = target.colwise().mean().transpose();
    const auto same_pose = [&](const RigidTransform& a, const RigidTransform& b) {
        return rotation_distance_deg(a.rotation, b.rotation) < kSameAngleDeg &&
               (a.apply(centroid) - b.apply(centroid)).norm() < kSamePlace * out.size;
    };
    // The search from every start and the refinement of its best distinct poses, each scoring
    // the closest `keep` of the points (the search at most its own share).
    const auto search_and_refine = [&](double keep, Index search_iterations) {
        Stage stage;
        IcpOptions search;
        search.max_iterations = search_iterations;
        search.keep_fraction = std::min(options.search_keep_fraction, keep);
        const std::vector<IcpResult> searched = refine_all(sample, surface, starts, out.size, search);
        // The best distinct poses of the search, and all those about tied with the best one (a
        // symmetric shape's copies, among which the final choice takes the smallest rotation).
        std::vector<RigidTransform> best;
        std::vector<Index> best_start;
        const std::vector<size_t> search_order = by_score(searched);
        const double search_tie =
            searched[search_order.front()].rms * (1.0 + kSearchTiedFraction) + 1e-9 * out.size;
        for (const size_t k : search_order) {
            const auto n = static_cast<Index>(best.size());
            if (n >= options.refined_poses && (searched[k].rms > search_tie || n >= kMostRefinedPoses))
                break;
            const RigidTransform& t = searched[k].transform;
            if (std::none_of(best.begin(), best.end(),
                             [&](const RigidTransform& b) { return same_pose(t, b); })) {
                best.push_back(t);
                best_start.push_back(static_cast<Index>(k));
            }
        }
        IcpOptions refine;
        refine.max_iterations = options.max_iterations;
        refine.keep_fraction = keep;
        const std::vector<IcpResult> refined = refine_all(target, surface, best, out.size, refine);

        // Distinct refined poses, best first; among those tied with the best, the smallest
        // rotation, so that a target given in about the source's frame stays there (a box-like
        // beam has eight poses of equal score).
        const std::vector<size_t> order = by_score(refined);
        const double tie = refined[order.front()].rms * (1.0 + kTiedFraction) + 1e-9 * out.size;
        size_t chosen = order.front();
        for (const size_t k : order) {
            const bool repeated = std::any_of(stage.candidates.begin(), stage.candidates.end(),
                                              [&](const AlignmentCandidate& c) {
                                                  return same_pose(refined[k].transform, c.transform);
                                              });
            if (repeated) continue;
            stage.candidates.push_back(
                {refined[k].transform, refined[k].rms,
                 keep < 1.0 ? trimmed_rms_distance(refined[k].transform.apply(target), surface, 1.0) : refined[k].rms,
                 best_start[k]});
            if (refined[k].rms > tie) continue;
            ++stage.tied_poses;
            if (refined[k].transform.angle_deg() < refined[chosen].transform.angle_deg()) chosen = k;
        }
        stage.best = refined[chosen];
        stage.start = best_start[chosen];
        return stage;
    };
    Stage stage = search_and_refine(options.keep_fraction, options.search_iterations);
    out.rms_distance = trimmed_rms_distance(stage.best.transform.apply(target), surface, 1.0);
    if (out.rms_distance > options.warn_rms_fraction * out.size && options.deformed_keep_fraction < options.keep_fraction) {
        // Far: the target may be deformed rather than misplaced. The pose that lays the part of
        // the organ that did not move onto the source fits the closest points closely, where a
        // least-squares pose spreads the misfit over all of them and can turn the organ over
        // (a liver whose flap droops 9 cm fits best upside down). The trimmed pose is taken when
        // it is another pose and the RMS distance of its closest points is at most kDeformedGain
        // of that of the least-squares pose's closest ones.
        Stage trimmed =
            search_and_refine(options.deformed_keep_fraction, kDeformedSearchFactor * options.search_iterations);
        out.least_squares_trimmed_rms =
            trimmed_rms_distance(stage.best.transform.apply(target), surface, options.deformed_keep_fraction);
        out.deformed_trimmed_rms = trimmed.best.rms;
        if (!same_pose(trimmed.best.transform, stage.best.transform) &&
            trimmed.best.rms <= kDeformedGain * out.least_squares_trimmed_rms) {
            stage = std::move(trimmed);
            out.deformed = true;
            out.rms_distance = trimmed_rms_distance(stage.best.transform.apply(target), surface, 1.0);
        }
    }
    out.candidates = std::move(stage.candidates);
    out.tied_poses = stage.tied_poses;
    const IcpResult& r = stage.best;
    out.transform = r.transform;
    out.axis = r.transform.axis();
    out.angle_deg = r.transform.angle_deg();
    out.start = stage.start;
    out.iterations = r.iterations;
    out.converged = r.converged;
    out.initial_rms_distance = trimmed_rms_distance(target, surface, 1.0);
    out.far = out.rms_distance > options.warn_rms_fraction * out.size;
    return out;
}

}  // namespace bcid::registration

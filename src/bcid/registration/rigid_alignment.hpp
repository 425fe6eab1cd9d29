// Rigid pre-alignment of target points onto the source surface: a global search over starting
// poses (principal axes paired in every way, a uniform grid of rotations, three translations
// each), a short trimmed ICP from each, the best few refined to convergence.
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/mesh/surface_mesh.hpp>
#include <bcid/registration/rigid_transform.hpp>

#include <vector>

namespace bcid::registration {

/// RMS distance above which an alignment is reported far from the target, as a fraction of
/// the source's bounding-box diagonal (the default of AlignmentOptions::warn_rms_fraction).
inline constexpr double kAlignmentWarnRmsFraction = 0.03;

/// Poses whose score is within this fraction of the best one's (plus 1e-9 of the size) tie.
inline constexpr double kTiedFraction = 0.01;

/// Controls of align_rigidly.
struct AlignmentOptions {
    /// Closest-point passes of the final refinement of each kept pose.
    Index max_iterations = 100;
    /// far is set when the final RMS distance exceeds this fraction of the source's
    /// bounding-box diagonal. 3 %: the rigid fit of the paper's scenario 1 (the beam sagging
    /// 6.8 mm, a ninth of its length, under gravity) leaves 2.2 %, scenario 2 0.4 %; the wrong
    /// poses the former centroid-only ICP converged to left 3.3 % to 7.6 % on the liver and
    /// 24 % on the beam (one more, at 1.8 %, stopped at its iteration cap, which warns too).
    double warn_rms_fraction = kAlignmentWarnRmsFraction;
    /// Share of the target points, closest first, that the final fit and its score use (1: all,
    /// the least-squares fit; lower for targets with outliers). Not lower by default: a
    /// feature holding few points, as the end faces of a long beam, would be trimmed away, and
    /// the pose could slide along the beam at no cost.
    double keep_fraction = 1.0;
    /// The same for the search from the starts, where a rough pose leaves some points far off.
    double search_keep_fraction = 0.9;
    /// When the least-squares pose is far (warn_rms_fraction), the search and refinement run
    /// again scoring this share of the points, closest first: a strongly deformed target (a
    /// flap drooping by a third of the organ's size) fits best as a whole in a wrong pose, often
    /// turned over, while the right pose lays the part that did not move onto the source. That
    /// trimmed pose is taken if it is another pose and the RMS distance of its closest points is
    /// at most half that of the least-squares pose's closest points (AlignmentResult::deformed).
    /// 1: off.
    double deformed_keep_fraction = 0.5;
    /// Uniformly spread rotations tried besides the 24 principal-axes pairings.
    Index uniform_starts = 24;
    /// Target points (farthest-point subset) in the search from the starts.
    Index search_points = 100;
    /// Closest-point passes from each start.
    Index search_iterations = 6;
    /// Distinct poses, best scores of the search first, refined with all target points (and
    /// any more, up to 12, whose search score is within 10 % of the best: a symmetric shape's).
    Index refined_poses = 4;
};

/// A refined pose of the search.
struct AlignmentCandidate {
    RigidTransform transform;  ///< moves the target onto the source
    double rms = 0.0;          ///< RMS distance (m) of the kept target points there (the score)
    double full_rms = 0.0;     ///< RMS distance (m) of all target points there
    Index start = 0;           ///< the start it came from (see AlignmentResult::start)
};

/// Outcome of align_rigidly.
struct AlignmentResult {
    RigidTransform transform;   ///< moves the target onto the source
    Vec3 axis = Vec3::UnitZ();  ///< unit axis of transform.rotation
    double angle_deg = 0.0;     ///< its angle (degrees, [0, 180])
    Index starts = 0;           ///< starting poses tried: 3 x (24 + uniform_starts)
    /// The start the pose came from: rotation k / 3 (below 24: cube rotation k / 3 pairing the
    /// principal axes; else uniform rotation k / 3 - 24 between them), translation k % 3 (0:
    /// centroids matched; 1, 2: shifted along the target's thinnest axis, + or -).
    Index start = 0;
    double initial_rms_distance = 0.0;  ///< RMS distance (m) of all target points as given
    double rms_distance = 0.0;          ///< RMS distance (m) of all target points after transform
    double size = 0.0;                  ///< the source's bounding-box diagonal (m)
    Index iterations = 0;               ///< closest-point passes of the final refinement
    bool converged = false;             ///< the final refinement met its tolerance before its cap
    bool far = false;                   ///< rms_distance > warn_rms_fraction size
    /// The pose is the trimmed one of a far alignment (AlignmentOptions::deformed_keep_fraction):
    /// it fits the closest share of the points, and the rest lies off (a deformed target).
    bool deformed = false;
    /// For a far alignment: the RMS distance (m) of the closest deformed_keep_fraction of the
    /// points at the least-squares pose, and at the trimmed pose (0 when not far).
    double least_squares_trimmed_rms = 0.0;
    double deformed_trimmed_rms = 0.0;
    /// Distinct refined poses tied with the best (kTiedFraction), the chosen one included: more
    /// than one for a shape with a symmetry (a box-like beam), whose poses no geometric
    /// criterion tells apart; the one of smallest rotation angle is taken.
    Index tied_poses = 1;
    std::vector<AlignmentCandidate> candidates;  ///< distinct refined poses, best score first
};

/// Rigid motion moving the target points (#P x 3, m: a surface's vertices, a point cloud or a
/// partial view, which need not cover the source) onto the closed source surface: trimmed ICP
/// on a farthest-point subset from each start, the best distinct poses refined on all points
/// (point-to-plane, rigid_icp), the lowest RMS kept (ties: the smallest rotation); when that
/// pose is far, the same with a trimmed score may replace it (deformed_keep_fraction).
/// Deterministic, whatever the thread count. Throws bcid::Error for fewer than 3 target
/// points, a non-finite one, an invalid source surface or an option out of range.
AlignmentResult align_rigidly(const MatX3& target, const mesh::SurfaceMesh& source,
                              const AlignmentOptions& options = {});

}  // namespace bcid::registration

// The regularised identification (identification: regularised): the target is matched within
// its noise level instead of exactly, and the boundary forces are sought sparse over the
// surface. With rows of compliance c_i the registration solves
//   min_x  Pi(x) + sum_i g_i(x)^2 / (2 c_i),
// whose row forces are lambda_i = g_i / c_i and whose dual is the force prior
// sum_i c_i lambda_i^2 / 2. Iteratively reweighted, c_i = alpha m^(1-p) / (|f_i| + eps)^(2-p)
// (m the mean |f_i|), that prior becomes the group-lp penalty sum_i |f_i|^p of the control
// points' force vectors f_i (p = 1 the group L1; sparse: few points carry force); alpha is set
// by the discrepancy principle, so that the RMS
// distance of the control points to the registered surface equals the noise level sigma.
#pragma once

#include <bcid/core/log.hpp>
#include <bcid/fem/corotational_model.hpp>
#include <bcid/registration/row_builder.hpp>
#include <bcid/solver/static_solve.hpp>

#include <optional>
#include <string>
#include <vector>

namespace bcid::registration {

/// Controls of the regularised identification.
struct RegularisedOptions {
    double noise_level = 0.0;  ///< sigma (m): the data's noise, given or estimated (> 0)
    Index passes = 12;         ///< reweighting passes at most
    /// p of the force prior sum_i |f_i|^p (group lp): 1 is the convex group L1; below 1 sparser
    /// and not convex (IRLS for lp, e.g. Chartrand and Yin 2008; Daubechies et al. 2010): 0.5
    /// takes scenario 1 at 50 um of noise from precision 0.77 to 0.85 but a coarse liver's recall
    /// from 0.90 to 0.85 (bench/RESULTS.md).
    double prior_exponent = 1.0;
    /// eps of the weights, as a fraction of the mean force magnitude of a control point.
    double epsilon = 0.01;
    /// The discrepancy is met when the RMS distance is within this fraction of sigma.
    double discrepancy_tolerance = 0.05;
};

/// What it did.
struct RegularisedReport {
    double noise_level = 0.0;   ///< sigma used (m)
    double alpha = 0.0;         ///< the force prior's weight found (m: compliance times force)
    double rms_distance = 0.0;  ///< of the control points at the end (m)
    Index passes = 0;
    bool met = false;           ///< the discrepancy was met within its tolerance
    /// The passes ended because the fit stayed below the noise level however loose the rows
    /// were (alpha multiplied, the RMS distance unchanged): the holds or the exact rows' forces
    /// explain the data, and no tolerance can be met by giving up more force.
    bool below_noise = false;
    double force_sum = 0.0;     ///< sum_i |f_i| over the control points and held nodes at the end (N): the prior's value
    /// The binding rows of the returned solve's constraint set, in the order of its first
    /// multipliers (which control point each belongs to, and its direction).
    std::vector<BindingRow> rows;
    /// Not empty when the first pass did not converge: why, and that the exact rows' solve is
    /// what is returned (its holds as they were, rms_distance the exact binding's).
    std::string fallback;
};

/// One registration of the noise-level sweep (noise_selection: plateau).
struct NoiseSweepPoint {
    double noise_level = 0.0;   ///< sigma (m)
    double force_sum = 0.0;     ///< sum_i |f_i| (N) found with it
    double rms_distance = 0.0;  ///< m
    bool met = false;           ///< its discrepancy was met
};

/// The sweep's levels: sigma_k = base 2^k, k = kFirstSweepPower .. kLastSweepPower.
inline constexpr int kFirstSweepPower = -1;
inline constexpr int kLastSweepPower = 6;

/// The plateau rule over a sweep of noise levels, each double the one before (index k:
/// sigma_k), given what each found. Only the first run of levels whose discrepancy was met
/// counts (a tolerance the passes could not meet says nothing of the forces: leading ones are
/// too tight for them, and after a met level an unmet one ends the run). With P_k = sum_i |f_i| and
/// the slopes s_k = log2(P_k / P_(k+1)) (how much of the force one doubling of the tolerance
/// removes), a knee is a local maximum of s (s_(-1) = 0) of at least kKneeSlope: there the
/// tolerance passes what the data cannot explain (noise, or the model's error) and the forces
/// that explained it go. The level chosen is sigma_k of the first k after a knee j whose slope
/// has fallen below half of s_j: where the forces' plateau starts, the corner of the curve
/// (log sigma, log P), past which a larger tolerance only smooths the forces the data need.
/// Nullopt when no such k exists: no knee (a clean target and a right model, whose forces fall
/// slowly and evenly), or one not yet followed by its plateau. Adding points after a level was
/// chosen does not change the choice, so a sweep can stop there.
std::optional<size_t> choose_plateau(const std::vector<NoiseSweepPoint>& sweep);

/// The smallest knee slope (log2 of the force removed per doubling: 0.05 is 3.4 %).
inline constexpr double kKneeSlope = 0.05;

/// Runs the reweighted, compliant rows from the exact registration `exact` (converged; its first
/// multipliers those of `exact_rows`, the binding its rows were built from), the rows' control
/// points bound by `rows` (covered rows, target to mesh), holding its held nodes
/// (RowBuilder::set_holding) from the first pass. Returns the last solve (its lambda in the order
/// of report.rows); `report` says what was found. Throws bcid::Error without control points.
solver::StaticResult identify_regularised(const fem::CorotationalModel& model, const VecX& gravity, RowBuilder& rows,
                                          const solver::StaticResult& exact, const std::vector<BindingRow>& exact_rows,
                                          const RegularisedOptions& options,
                                          const solver::StaticOptions& solver, const Logger& logger,
                                          RegularisedReport& report);

/// The regularised identification with its tolerance chosen by the forces' plateau
/// (noise_selection: plateau): levels options.noise_level 2^k, k = kFirstSweepPower ..
/// kLastSweepPower, each by identify_regularised from `exact` with p = 1 (the tolerance is the
/// data's; below 1 the passes can oscillate at a level without meeting it), until choose_plateau
/// chooses or a level after a met one is not met. The level chosen (none: options.noise_level)
/// is then the result, solved again with options.prior_exponent when that is below 1.
struct PlateauResult {
    solver::StaticResult solve;
    RegularisedReport report;
    std::vector<NoiseSweepPoint> sweep;  ///< in the order of the levels
    std::optional<size_t> chosen;        ///< index into sweep; nullopt: no plateau
};
PlateauResult identify_regularised_plateau(const fem::CorotationalModel& model, const VecX& gravity, RowBuilder& rows,
                                           const solver::StaticResult& exact, const std::vector<BindingRow>& exact_rows,
                                           const RegularisedOptions& options,
                                           const solver::StaticOptions& solver, const Logger& logger);

/// Noise level (m) of a target estimated from its points (#P x 3, m) and unit normals (#P x 3):
/// each point's distance to the quadric (a height over their tangent plane) fitted through those
/// of its k nearest neighbours whose normals lie within 30 degrees of its own (one side of any
/// crease), scaled for the fit's six degrees of freedom; sigma = median / 0.6745 (a Gaussian's
/// median absolute value).
double estimate_noise_level(const MatX3& points, const MatX3& normals, Index neighbours = 20);

/// The same against a noise-free surface of the same sampling: `reference` (#P x 3, m) and its
/// unit normals, each point's counterpart on it (the registration's: each control point's
/// binding carried to the FE surface at rest). What is fitted is then the displacement from the
/// reference to the points, a quadratic over the reference's tangent plane per component: the
/// deformation is smooth where a coarse surface is not, and its facets and curvature, which the
/// reference shares, cancel; each point's residual is taken along its normal. A point whose
/// reference is NaN takes no part; empty reference: the plain estimate.
double estimate_noise_level(const MatX3& points, const MatX3& normals, const MatX3& reference,
                            const MatX3& reference_normals, Index neighbours = 20);

}  // namespace bcid::registration

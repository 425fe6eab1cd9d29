// bcid evaluate: metrics of a registration against the truth (docs/metrics.md); the figures are
// the report's (--report) and, as static images, python/bcid/figures.py's.
#include "commands/commands.hpp"
#include "commands/common.hpp"
#include "commands/output_folder.hpp"
#include "commands/report.hpp"

#include <bcid/config.hpp>
#include <bcid/core/error.hpp>
#include <bcid/core/units.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/mesh/io/read_arrays.hpp>
#include <bcid/mesh/io/read_target.hpp>
#include <bcid/metrics/displacement_error.hpp>
#include <bcid/metrics/force_comparison.hpp>
#include <bcid/metrics/force_recovery.hpp>
#include <bcid/metrics/surface_distance.hpp>
#include <bcid/metrics/von_mises_error.hpp>

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>

namespace bcid::app {

namespace {

namespace fs = std::filesystem;
using mesh::io::MeshWithArrays;

// Runs `compute`; a bcid::Error it throws gets `context` (the file) in front.
template <typename F>
auto with_context(const std::string& context, F&& compute) {
    try {
        return compute();
    } catch (const Error& e) {
        fail("{}: {}", context, e.what());
    }
}

void check_same_nodes(const MeshWithArrays& truth, const MeshWithArrays& registered) {
    if (truth.mesh.num_nodes() != registered.mesh.num_nodes())
        fail("{} has {} nodes but {} has {}: the meshes must share their nodes", registered.source,
             registered.mesh.num_nodes(), truth.source, truth.mesh.num_nodes());
    if (truth.mesh.tets != registered.mesh.tets)
        fail(
            "{} and {} have different tetrahedra ({} and {}): the meshes must share their "
            "connectivity",
            registered.source, truth.source, registered.mesh.num_tets(), truth.mesh.num_tets());
}

// Von Mises stress is >= 0; the truth's may not vanish everywhere (errors relative to it).
void check_von_mises(const MeshWithArrays& data, const VecX& s, bool is_truth) {
    for (Index i = 0; i < s.size(); ++i)
        if (s[i] < 0.0)
            fail("{}: point array 'von_mises' is negative at node {} ({} Pa)", data.source, i,
                 s[i]);
    if (is_truth && (s.array() == 0.0).all())
        fail(
            "{}: point array 'von_mises' is zero at every node ({} nodes): the relative stress "
            "error is undefined",
            data.source, s.size());
}

// The truth's point array 'constraint_kind' (1 fixed, 2 contact) if it has one, else empty.
VecXi constraint_kinds(const MeshWithArrays& truth) {
    if (!mesh::io::has_point_array(truth, "constraint_kind")) return {};
    const MatX& k = mesh::io::point_array(truth, "constraint_kind", 1);
    VecXi out(k.rows());
    for (Index i = 0; i < k.rows(); ++i) {
        const double v = k(i, 0);
        if (!(v >= 0.0 && v <= std::numeric_limits<int>::max() && v == std::round(v)))
            fail("{}: point array 'constraint_kind' is not a non-negative integer at node {} ({})",
                 truth.source, i, v);
        out[i] = static_cast<int>(v);
    }
    return out;
}

// The data of --data as a surface (0 faces: a point cloud); none without --data.
std::optional<mesh::SurfaceMesh> read_data(const EvaluateOptions& options) {
    if (!options.data) return std::nullopt;
    mesh::io::TargetInput input =
        mesh::io::read_target(*options.data, parse_length_unit(options.data_length_unit));
    return mesh::SurfaceMesh{std::move(input.positions), std::move(input.faces)};
}

const char* kind_name(int kind) {
    switch (kind) {
        case 1: return "fixed";
        case 2: return "contact";
        default: return "unspecified";
    }
}

nlohmann::json summary_json(const metrics::VonMisesError& e) {
    const auto& s = e.summary;
    return {{"n", s.n},
            {"mean", s.mean},
            {"median", s.median},
            {"min", s.min},
            {"max", s.max},
            {"q1", s.q1},
            {"q3", s.q3},
            {"iqr", s.q3 - s.q1},
            {"outlier_threshold", s.outlier_threshold},
            {"outliers", s.outliers},
            {"lower_fence", s.lower_fence},
            {"outliers_below", s.outliers_below},
            {"whisker_low", s.whisker_low},
            {"whisker_high", s.whisker_high},
            {"zero_truth_nodes", e.zero_truth_nodes}};
}

nlohmann::json forces_json(const metrics::ForceComparison& c,
                           const metrics::ForceComparisonOptions& o) {
    const auto& l = c.localisation;
    const auto& d = c.direction;
    return {{"centre_m", vec_json(c.centre)},
            {"truth_resultant_N", vec_json(c.truth.force)},
            {"identified_resultant_N", vec_json(c.identified.force)},
            {"resultant_rel_error", c.resultant_rel_error},
            {"truth_moment_Nm", vec_json(c.truth.moment)},
            {"identified_moment_Nm", vec_json(c.identified.moment)},
            {"moment_rel_error", c.moment_rel_error},
            {"moment_error_scaled", c.moment_error_scaled},
            {"threshold_fraction", o.threshold_fraction},
            {"truth_threshold_N", c.truth_threshold},
            {"identified_threshold_N", c.identified_threshold},
            {"localisation",
             {{"match_distance_m", o.match_distance},
              {"truth_nodes", l.truth_nodes},
              {"identified_nodes", l.identified_nodes},
              {"matched", l.matched},
              {"recalled", l.recalled},
              {"precision", l.precision},
              {"recall", l.recall},
              {"f1", l.f1}}},
            {"direction",
             {{"spread_radius_m", o.spread_radius},
              {"compared_nodes", d.nodes.size()},
              {"mean_angle_deg", d.mean_angle_deg},
              {"median_angle_deg", d.median_angle_deg}}}};
}

// The force recovery keys of metrics.json "forces" (docs/metrics.md, "Force recovery").
void add_recovery_json(nlohmann::json& forces, const metrics::ForceRecovery& r,
                       const EvaluateOptions& options) {
    const auto& n = r.near;
    forces["near_truth"] = {{"size_m", r.size},
                            {"near_fraction", options.near_fraction},
                            {"distance_m", r.near_distance},
                            {"truth_nodes", n.truth_nodes},
                            {"loaded_nodes", n.loaded_nodes},
                            {"near_nodes", n.near_nodes},
                            {"identified_force_N", n.total_force},
                            {"near_force_N", n.near_force},
                            {"force_fraction", n.fraction}};
    nlohmann::json regions = nlohmann::json::array();
    for (const metrics::RegionBalance& b : r.regions.regions)
        regions.push_back({{"kind", kind_name(b.region.kind)},
                           {"kind_code", b.region.kind},
                           {"nodes", b.region.nodes.size()},
                           {"centroid_m", vec_json(b.centroid)},
                           {"truth_resultant_N", vec_json(b.truth_resultant)},
                           {"identified_resultant_N", vec_json(b.identified_resultant)},
                           {"identified_nodes", b.identified_nodes},
                           {"share", b.share},
                           {"rel_error", b.rel_error}});
    const auto& rb = r.regions;
    forces["truth_regions"] = {{"distance_m", rb.distance},
                               {"significant_share", rb.significant_share},
                               {"count", rb.regions.size()},
                               {"significant", rb.significant_regions},
                               {"worst_rel_error", rb.worst_rel_error},
                               {"worst_region", rb.worst_region},
                               {"unassigned_force_N", rb.unassigned_force},
                               {"regions", regions}};
    forces["global_balance"] = {{"truth_resultant_N", vec_json(r.global.truth_resultant)},
                                {"identified_resultant_N", vec_json(r.global.identified_resultant)},
                                {"truth_magnitude_N", r.global.truth_magnitude},
                                {"rel_error", r.global.rel_error}};
    forces["under_data"] = {
        {"data", options.data ? nlohmann::json(*options.data) : nlohmann::json(nullptr)},
        {"length_unit", options.data_length_unit},
        {"tolerance_fraction", options.data_tolerance},
        {"tolerance_m", r.under_data ? nlohmann::json(r.data_tolerance) : nlohmann::json(nullptr)},
        {"truth_nodes", r.truth_nodes},
        {"kept_truth_nodes", r.kept_truth_nodes}};
}

}  // namespace

namespace {

// The evaluation into `out`; throws on any error (the caller clears the folder).
void evaluate_into(const EvaluateOptions& options, OutputFolder& out,
                   std::chrono::steady_clock::time_point start) {
    const Logger logger = make_stderr_logger(options.quiet);
    const MeshWithArrays truth = mesh::io::read_arrays(options.truth);
    const MeshWithArrays registered = mesh::io::read_arrays(options.registered);
    check_same_nodes(truth, registered);
    const MatX3& xt = truth.mesh.rest_positions;  // the files' points: deformed positions
    const MatX3& xr = registered.mesh.rest_positions;
    const VecX st = mesh::io::point_array(truth, "von_mises", 1).col(0);
    const VecX sr = mesh::io::point_array(registered, "von_mises", 1).col(0);
    const MatX3 ft = mesh::io::point_array(truth, "constraint_force", 3);
    const MatX3 fr = mesh::io::point_array(registered, "constraint_force", 3);
    const VecXi kinds = constraint_kinds(truth);
    const std::optional<mesh::SurfaceMesh> data = read_data(options);
    check_von_mises(truth, st, true);
    check_von_mises(registered, sr, false);
    const std::string pair = fmt::format("{} vs {}", options.registered, options.truth);

    const auto vm = with_context(pair, [&] { return metrics::von_mises_error(st, sr); });
    const auto disp = metrics::displacement_error(xt, xr);
    const mesh::BoundarySurface boundary = with_context(
        options.truth, [&] { return mesh::extract_boundary(truth.mesh.tets, xt.rows()); });
    const mesh::SurfaceMesh surface_t = boundary.compact(xt);
    const mesh::SurfaceMesh surface_r = boundary.compact(xr);
    const auto dist =
        with_context(pair, [&] { return metrics::surface_distance(surface_t, surface_r); });
    metrics::ForceComparisonOptions fo;
    fo.threshold_fraction = options.force_threshold;
    fo.match_distance = options.match_distance;
    fo.spread_radius = options.spread_radius;
    const auto forces = with_context(
        pair, [&] { return metrics::compare_forces(xt, boundary.faces, ft, xr, fr, fo); });
    logger.info("von Mises error: median {:.3g} %, {} outliers; position error: mean {:.3g} m",
                100 * vm.summary.median, vm.summary.outliers, disp.mean);
    metrics::ForceRecoveryOptions ro;
    ro.near_fraction = options.near_fraction;
    ro.data_tolerance_fraction = options.data_tolerance;
    const auto recovery = with_context(pair, [&] {
        return metrics::force_recovery(xt, truth.mesh.tets, ft, kinds, fr, ro, data);
    });
    logger.info(
        "identified force near the truth: {:.3g} % within {:.3g} m; {} truth regions, worst "
        "resultant error {:.3g} %; global balance error {:.3g} %",
        100 * recovery.near.fraction, recovery.near_distance, recovery.regions.regions.size(),
        100 * recovery.regions.worst_rel_error, 100 * recovery.global.rel_error);

    out.begin();
    nlohmann::json j;
    j["bcid_version"] = config::kVersion;
    j["run"] = run_json();
    j["truth"] = options.truth;
    j["registered"] = options.registered;
    j["nodes"] = xt.rows();
    j["elements"] = truth.mesh.num_tets();
    j["surface_vertices"] = boundary.nodes.size();
    j["von_mises_rel_error"] = summary_json(vm);
    j["displacement_error_m"] = {{"n", disp.distance.size()},
                                 {"mean", disp.mean},
                                 {"rms", disp.rms},
                                 {"max", disp.max},
                                 {"max_node", disp.max_node}};
    j["surface_distance_m"] = {
        {"mean", dist.mean},
        {"max", dist.hausdorff},
        {"truth_to_registered",
         {{"mean", dist.truth_to_registered.mean}, {"max", dist.truth_to_registered.max}}},
        {"registered_to_truth",
         {{"mean", dist.registered_to_truth.mean}, {"max", dist.registered_to_truth.max}}}};
    j["forces"] = forces_json(forces, fo);
    add_recovery_json(j["forces"], recovery, options);
    write_json(out.path("metrics.json"), j);
    // The run's summary, as every command writes one: the headline figures of metrics.json.
    nlohmann::json summary;
    summary["bcid_version"] = config::kVersion;
    summary["run"] = run_json();
    summary["command"] = "evaluate";
    summary["truth"] = options.truth;
    summary["registered"] = options.registered;
    summary["nodes"] = xt.rows();
    summary["von_mises_rel_error_mean"] = vm.summary.mean;
    summary["von_mises_rel_error_median"] = vm.summary.median;
    summary["von_mises_rel_error_max"] = vm.summary.max;
    summary["von_mises_outliers"] = vm.summary.outliers;
    summary["displacement_error_max_m"] = disp.max;
    summary["hausdorff_distance_m"] = dist.hausdorff;
    summary["resultant_rel_error"] = j["forces"]["resultant_rel_error"];
    summary["localisation_precision"] = j["forces"]["localisation"]["precision"];
    summary["localisation_recall"] = j["forces"]["localisation"]["recall"];
    summary["force_fraction_near_truth"] = j["forces"]["near_truth"]["force_fraction"];
    summary["near_truth_distance_m"] = recovery.near_distance;
    summary["truth_regions"] = recovery.regions.regions.size();
    summary["region_balance_worst_rel_error"] = j["forces"]["truth_regions"]["worst_rel_error"];
    summary["global_balance_rel_error"] = recovery.global.rel_error;
    summary["truth_constraint_nodes"] = recovery.truth_nodes;
    summary["truth_constraint_nodes_kept"] = recovery.kept_truth_nodes;
    summary["outputs"] = {"metrics.json"};
    summary["threads"] = thread_count();
    summary["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (options.report) {
        // The registration's folder is where registered.vtu lies.
        fs::path registration = fs::path(options.registered).parent_path();
        if (registration.empty()) registration = ".";
        write_report(registration, out.path("report.html"), out.dir());
        summary["outputs"].push_back("report.html");
    }
    write_json(out.path("summary.json"), summary);
    logger.info("wrote {}/metrics.json, {}summary.json", out.dir().string(),
                options.report ? "report.html, " : "");
}

OutputFolder evaluation_folder(const EvaluateOptions& options) {
    std::vector<std::string> files{"metrics.json", "summary.json"};
    if (options.report) files.insert(files.end() - 1, "report.html");
    OutputFolder out(options.out, files);
    for (const auto& input : {options.truth, options.registered}) out.protect(input);
    if (options.data) out.protect(*options.data);
    return out;
}

}  // namespace

int run_evaluate(const EvaluateOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    OutputFolder out = evaluation_folder(options);
    try {
        evaluate_into(options, out, start);
        return kExitOk;
    } catch (const std::exception& e) {
        out.clear_after_failure();
        return exit_after_error(e);
    }
}

void evaluate_or_throw(const EvaluateOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    OutputFolder out = evaluation_folder(options);
    try {
        evaluate_into(options, out, start);
    } catch (...) {
        out.clear_after_failure();
        throw;
    }
}

}  // namespace bcid::app

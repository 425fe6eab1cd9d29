// bcid register: constraint-based registration and identification of boundary conditions.
#include "commands/commands.hpp"
#include "commands/common.hpp"
#include "commands/configurations.hpp"
#include "commands/output_folder.hpp"
#include "commands/outputs.hpp"
#include "commands/report.hpp"
#include "config/parse_registration.hpp"

#include <bcid/config.hpp>
#include <bcid/core/error.hpp>
#include <bcid/mesh/io/write_mesh.hpp>
#include <bcid/mesh/io/write_surface.hpp>

#include <chrono>

namespace bcid::app {

namespace {

nlohmann::json regions_json(const registration::RegistrationResult& r,
                            const registration::RegistrationOptions& o) {
    nlohmann::json j;
    j["threshold"] = {{"relative_to_max_force_density", o.regions.relative_threshold},
                      {"absolute_Pa", o.regions.absolute_threshold},
                      {"kind_fraction", o.regions.kind_fraction}};
    j["resultant_N"] = vec_json(r.resultant);
    nlohmann::json regions = nlohmann::json::array();
    for (const auto& g : r.regions)
        regions.push_back({{"nodes", g.nodes.size()}, {"area_m2", g.area}, {"centroid_m", vec_json(g.centroid)},
                           {"resultant_N", vec_json(g.resultant)}, {"mean_pressure_Pa", g.mean_pressure},
                           {"kind", g.kind}, {"node_ids", g.nodes}});
    j["regions"] = regions;
    return j;
}

// The rigid alignment: x_source = rotation x_target + translation, its axis-angle form, the
// fit before and after, the search and the warning rule.
nlohmann::json alignment_json(const registration::AlignmentResult& a, const registration::AlignmentOptions& o) {
    nlohmann::json rotation = nlohmann::json::array();
    for (int i = 0; i < 3; ++i) rotation.push_back(vec_json(a.transform.rotation.row(i).transpose()));
    return {{"rotation", rotation},
            {"translation_m", vec_json(a.transform.translation)},
            {"axis", vec_json(a.axis)},
            {"angle_deg", a.angle_deg},
            {"rms_before_m", a.initial_rms_distance},
            {"rms_after_m", a.rms_distance},
            {"source_size_m", a.size},
            {"starts", a.starts},
            {"chosen_start", a.start},
            {"tied_poses", a.tied_poses},
            {"iterations", a.iterations},
            {"converged", a.converged},
            {"warn_rms_fraction", o.warn_rms_fraction},
            {"far", a.far},
            {"deformed", a.deformed},
            {"deformed_keep_fraction", o.deformed_keep_fraction},
            {"least_squares_trimmed_rms_m", a.least_squares_trimmed_rms},
            {"deformed_trimmed_rms_m", a.deformed_trimmed_rms},
            {"warning", a.far || !a.converged}};
}

// The scene files' names of the tangents (parse_static_options).
const char* tangent_name(fem::Tangent t) {
    switch (t) {
        case fem::Tangent::Consistent: return "consistent";
        case fem::Tangent::RotatedLinear: return "rkr";
        case fem::Tangent::Projected: return "projected";
    }
    return "?";
}

// Every option of the registration as it ran (the config's and the flags' values with the
// defaults filled in), so that a summary says how its result was made.
nlohmann::json options_json(const registration::RegistrationOptions& o) {
    const auto& s = o.solver;
    return {{"method", o.method == registration::RegistrationMethod::Penalty ? "penalty" : "constraint"},
            {"identification", o.identification == registration::Identification::Regularised ? "regularised" : "exact"},
            {"noise_level_m", o.noise_level >= 0.0 ? nlohmann::json(o.noise_level) : nlohmann::json("estimated")},
            {"noise_selection", o.noise_selection == registration::NoiseSelection::Plateau ? "plateau" : "discrepancy"},
            {"hold_unmoved_m", o.hold_unmoved},
            {"prior_exponent", o.prior_exponent},
            {"penalty_stiffness_N_per_m", o.penalty_stiffness},
            {"constraint", o.constraint == registration::ConstraintMode::Bilateral ? "bilateral" : "unilateral"},
            {"surface", o.surface == geometry::SurfaceKind::Pn ? "pn" : "flat"},
            {"sharp_features", {{"rule", registration::to_string(o.sharp.rule)}, {"angle_deg", o.sharp.angle_deg}}},
            {"control_stride", o.control_stride},
            {"compliance_m_per_N", o.compliance},
            {"align", o.align},
            {"tied_poses_by_energy", o.tied_poses_by_energy},
            {"normal_compatibility_deg", o.normal_compatibility_deg},
            {"adapt_to_dense_targets", o.adapt_to_dense_targets},
            {"max_correction_m", o.max_correction},
            {"fill_uncovered_nodes", o.fill_uncovered_nodes},
            {"rigid_start", o.rigid_start},
            {"stiffness_decades", o.stiffness_decades},
            {"line_search", o.line_search},
            {"normal_neighbours", o.normal_neighbours},
            {"regions", {{"relative_threshold", o.regions.relative_threshold},
                         {"absolute_threshold_pa", o.regions.absolute_threshold},
                         {"kind_fraction", o.regions.kind_fraction}}},
            {"solver", {{"max_iterations", s.max_iterations},
                        {"relative_tolerance", s.relative_tolerance},
                        {"violation_tolerance_m", s.violation_tolerance},
                        {"tangent", tangent_name(s.tangent)},
                        {"fallback_tangent", tangent_name(s.fallback_tangent)},
                        {"linear_solver", linalg::to_string(s.backend)}}}};
}

nlohmann::json summary_json(const ParsedRegistration& p, const registration::RegistrationResult& r,
                            double wall) {
    const auto& s = r.solve;
    nlohmann::json j;
    j["bcid_version"] = config::kVersion;
    j["run"] = run_json();
    j["threads"] = thread_count();
    j["source"] = p.source_path.string();
    j["target"] = p.target_path.string();
    j["source_length_unit"] = p.source_length_unit;
    j["target_length_unit"] = p.target_length_unit;
    j["material"] = material_json(p.problem.material);
    j["gravity_m_s2"] = vec_json(p.problem.gravity);
    j["gravity_source_m_s2"] = vec_json(p.problem.gravity_source);
    // What loads the source: the change of gravity (the source is the reference configuration).
    j["load_gravity_m_s2"] = vec_json(p.problem.load_gravity());
    j["method"] = p.options.method == registration::RegistrationMethod::Penalty ? "penalty" : "constraint";
    if (p.options.method == registration::RegistrationMethod::Penalty) j["penalty_stiffness_N_per_m"] = r.penalty_stiffness;
    j["constraint"] = p.options.constraint == registration::ConstraintMode::Bilateral ? "bilateral" : "unilateral";
    j["surface"] = r.surface == geometry::SurfaceKind::Pn ? "pn" : "flat";
    j["dense_target"] = r.dense_target;
    j["row_compliance_m_per_N"] = r.compliance;
    j["sharp_rule"] = registration::to_string(p.options.sharp.rule);
    j["sharp_angle_deg"] = p.options.sharp.angle_deg;
    j["nodes"] = p.problem.source.num_nodes();
    j["elements"] = p.problem.source.num_tets();
    j["control_points"] = r.control_points.positions.rows();
    j["sharp_control_points"] = r.sharp_points;
    j["constraint_rows"] = r.binding.rows.size() + 3 * static_cast<Index>(r.held_nodes.size()) + r.uncovered_node_rows;
    j["held_unmoved_nodes"] = r.held_nodes.size();
    j["held_dropped_control_points"] = r.held_dropped_points;
    j["uncovered_fe_nodes"] = r.uncovered_nodes;
    j["uncovered_node_rows"] = r.uncovered_node_rows;
    j["converged"] = s.converged;
    if (!s.converged) j["message"] = s.message;
    j["iterations"] = s.iterations;
    j["equilibrium_residual_N"] = s.residual;
    j["load_scale_N"] = s.load;
    j["load_scale_source"] = solver::to_string(s.load_source);
    j["relative_residual"] = s.load > 0 ? s.residual / s.load : 0.0;
    j["exact_load_ramped"] = r.exact_load_ramped;
    j["exact_damped"] = r.exact_damped;
    j["approach"] = {{"iterations", r.approach_iterations}, {"stages", r.approach_stages},
                     {"settled", r.approach_settled}, {"stiffness_factor", r.approach_stiffness_factor},
                     {"budget", r.approach_budget},
                     {"line_search", p.options.line_search}, {"attempts", r.attempts},
                     {"kept_from_inverting", r.kept_from_inverting},
                     {"start", r.rigid_start   ? "rigid"
                               : r.from_unheld ? "unheld registration"
                               : r.given_start ? "given"
                                               : "rest"}};
    if (r.rigid_start) {
        const auto& t = *r.rigid_start;
        j["rigid_start"] = {{"rotation", {vec_json(t.rotation.row(0).transpose()), vec_json(t.rotation.row(1).transpose()),
                                          vec_json(t.rotation.row(2).transpose())}},
                            {"translation_m", vec_json(t.translation)}};
    }
    j["target_points"] = r.target_points;
    j["target_point_cloud"] = r.point_cloud;
    j["target_rim_points"] = r.rim_points;
    nlohmann::json warnings = nlohmann::json::array();
    for (const auto& w : p.notes) warnings.push_back(w);
    for (const auto& w : r.warnings) warnings.push_back(w);
    j["warnings"] = warnings;
    j["inverted_elements"] = r.inverted_elements;
    j["max_constraint_violation_m"] = s.violation;
    j["mean_control_point_distance_m"] = r.mean_distance;
    j["max_control_point_distance_m"] = r.max_distance;
    j["identified_resultant_N"] = vec_json(r.resultant);
    j["total_weight_N"] = r.weight;
    j["strain_energy_J"] = r.strain_energy;
    j["potential_energy_J"] = r.potential_energy;
    j["regions"] = r.regions.size();
    j["identification"] = p.options.identification == registration::Identification::Regularised ? "regularised" : "exact";
    if (r.regularised) {
        const auto& g = *r.regularised;
        j["regularised"] = {{"noise_level_m", g.noise_level}, {"noise_level_given", p.options.noise_level >= 0.0},
                            {"alpha_m", g.alpha}, {"rms_distance_m", g.rms_distance}, {"passes", g.passes},
                            {"discrepancy_met", g.met}, {"force_sum_N", g.force_sum},
                            {"below_noise", g.below_noise}, {"exact_rows_held", r.exact_rows_held}};
        if (!r.noise_sweep.empty()) {
            nlohmann::json sweep = nlohmann::json::array();
            for (const registration::NoiseSweepPoint& point : r.noise_sweep)
                sweep.push_back({{"noise_level_m", point.noise_level}, {"force_sum_N", point.force_sum},
                                 {"rms_distance_m", point.rms_distance}, {"discrepancy_met", point.met}});
            j["regularised"]["noise_sweep"] = sweep;
            j["regularised"]["noise_sweep_plateau"] =
                r.noise_sweep_chosen >= 0 ? nlohmann::json(r.noise_sweep_chosen) : nlohmann::json(nullptr);
        }
    }
    if (r.alignment) {
        j["alignment"] = alignment_json(*r.alignment, p.options.alignment);
        if (!r.tied_poses.empty()) {
            nlohmann::json poses = nlohmann::json::array();
            for (const auto& t : r.tied_poses)
                poses.push_back({{"angle_deg", t.angle_deg}, {"rms_m", t.rms}, {"converged", t.converged},
                                 {"potential_energy_J", t.potential_energy}});
            j["alignment"]["tied_pose_registrations"] = poses;
            j["alignment"]["chosen_tied_pose"] = r.chosen_pose;
        }
    }
    j["options"] = options_json(p.options);
    nlohmann::json history = nlohmann::json::array();  // the exact rows' Newton solve
    for (const auto& h : s.history)
        history.push_back({{"iteration", h.iteration}, {"residual_N", h.residual},
                           {"violation_m", h.violation}, {"step_m", h.step}});
    j["history"] = history;
    j["wall_time_s"] = wall;
    return j;
}

}  // namespace

int run_register(const RegisterOptions& options) {
    try {
        nlohmann::json config;
        if (has_configurations(options, config)) return run_register_configurations(options, config);
    } catch (const std::exception& e) {
        return exit_after_error(e);
    }
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::string> files{"registered.vtu", "control_points.vtu", "boundary_conditions.json", "summary.json"};
    if (options.report) files.insert(files.end() - 1, "report.html");
    OutputFolder out(options.out, files);
    for (const auto& input : {options.flags.config, options.flags.source, options.flags.target})
        if (!input.empty()) out.protect(input);
    try {
        const ParsedRegistration parsed = parse_registration(options.flags);
        out.protect(parsed.source_path);
        out.protect(parsed.target_path);
        const Logger logger = make_stderr_logger(options.quiet);
        for (const auto& note : parsed.notes) logger.warn("{}", note);
        out.begin();
        const registration::RegistrationResult r =
            registration::register_mesh(parsed.problem, parsed.options, logger);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        write_registration_outputs(out, parsed, r, wall);
        if (r.solve.converged && options.report) write_report(out.dir(), out.path("report.html"));
        if (!r.solve.converged) {
            print_error(fmt::format("registration did not converge: {}", r.solve.message));
            return kExitNotConverged;
        }
        logger.info("wrote {}/registered.vtu, control_points.vtu, boundary_conditions.json, summary.json ({:.3f} s)",
                    out.dir().string(), wall);
        return kExitOk;
    } catch (const std::exception& e) {
        out.clear_after_failure();
        return exit_after_error(e);
    }
}

nlohmann::json registration_summary(const ParsedRegistration& parsed,
                                    const registration::RegistrationResult& r, double wall_time_s) {
    return summary_json(parsed, r, wall_time_s);
}

nlohmann::json boundary_conditions_json(const registration::RegistrationResult& r,
                                        const registration::RegistrationOptions& options) {
    return regions_json(r, options);
}

nlohmann::json write_registration_outputs(const OutputFolder& out, const ParsedRegistration& parsed,
                                          const registration::RegistrationResult& r, double wall) {
    {
        if (r.solve.converged) {
            mesh::io::MeshArrays a;
            a.point_arrays.push_back({"displacement", MatX(r.displacement), false});
            a.point_arrays.push_back({"von_mises", MatX(r.von_mises.nodal), false});
            a.point_arrays.push_back({"constraint_force", MatX(r.forces.force), false});
            a.point_arrays.push_back({"force_density", MatX(r.forces.force_density), false});
            a.cell_arrays.push_back({"von_mises", MatX(r.von_mises.element), false});
            mesh::io::write_mesh(out.path("registered.vtu"), r.solve.positions, parsed.problem.source.tets, a);
            const Index nc = r.control_points.positions.rows();
            VecX rows(nc);
            for (Index i = 0; i < nc; ++i) {
                const auto& d = r.control_points.directions[static_cast<size_t>(i)];
                rows[i] = d.empty() ? 1.0 : static_cast<double>(d.size());
            }
            mesh::io::write_point_cloud(out.path("control_points.vtu"), r.control_points.positions,
                                        {{"lambda", MatX(r.point_lambda), false},
                                         {"normal", MatX(r.point_normal), false},
                                         {"force", MatX(r.point_force), false},
                                         {"distance", MatX(r.point_distance), false},
                                         {"rows", MatX(rows), true}});
            write_json(out.path("boundary_conditions.json"), regions_json(r, parsed.options));
        }
        nlohmann::json summary = summary_json(parsed, r, wall);
        summary["outputs"] = r.solve.converged
                                 ? std::vector<std::string>{"registered.vtu", "control_points.vtu",
                                                            "boundary_conditions.json"}
                                 : std::vector<std::string>{};
        write_json(out.path("summary.json"), summary);
        return summary;
    }
}

}  // namespace bcid::app

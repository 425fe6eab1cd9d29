// bcid register CONFIG.json with "configurations": several targets of one source, each with its
// gravity; the change of loads onto each, or (loads: absolute) the rest shape and each
// configuration's absolute boundary forces (README, Several configurations).
#include "commands/configurations.hpp"

#include "commands/common.hpp"
#include "commands/output_folder.hpp"
#include "commands/outputs.hpp"
#include "commands/report.hpp"
#include "config/json_reader.hpp"

#include <bcid/configurations/absolute_loads.hpp>
#include <bcid/core/error.hpp>
#include <bcid/mesh/io/write_mesh.hpp>
#include <bcid/mesh/repair_surface.hpp>
#include <bcid/mesh/tet_mesh.hpp>

#include <fmt/format.h>

#include <set>

namespace bcid::app {

namespace fs = std::filesystem;

namespace {

/// Volumes of the source and of closed targets may differ by this fraction at most.
constexpr double kMaxVolumeChange = 0.2;

struct Configuration {
    std::string name;
    ParsedRegistration parsed;
};

double mesh_volume(const mesh::TetMesh& m) {
    double v = 0.0;
    for (Index t = 0; t < m.num_tets(); ++t) v += mesh::signed_volume(m.rest_positions, m.tets, t);
    return v;
}

// The same organ: a closed target encloses the source's volume within kMaxVolumeChange.
void check_same_organ(const Configuration& c) {
    const auto& p = c.parsed.problem;
    if (p.target.faces.rows() == 0) return;  // a point cloud encloses nothing
    const mesh::SurfaceRepair repair = mesh::repair_surface(p.target);
    if (!repair.report.closed) return;
    const double target = mesh::enclosed_volume(repair.surface), source = mesh_volume(p.source);
    if (std::abs(target / source - 1.0) > kMaxVolumeChange)
        fail("configuration '{}': {} encloses {:.4g} m^3, the source {} {:.4g} m^3 ({:+.0f} %): not the same organ "
             "(volumes may differ by {:.0f} % at most)",
             c.name, c.parsed.target_path.string(), target, c.parsed.source_path.string(), source,
             100.0 * (target / source - 1.0), 100.0 * kMaxVolumeChange);
}

std::vector<Configuration> parse_configurations(const nlohmann::json& config, const std::string& name,
                                                const fs::path& base, const RegisterOptions& options,
                                                std::string& loads, size_t& source_index,
                                                configurations::AbsoluteOptions& absolute) {
    const JsonReader r(config, name);
    for (const char* key : {"target", "gravity", "gravity_source", "target_length_unit"})
        if (r.has(key))
            fail("{}: '{}' is given per configuration (in 'configurations'), not at the top", name, key);
    if (!options.flags.target.empty() || options.flags.gravity || options.flags.gravity_source)
        fail("{}: --target, --gravity and --gravity-source are given per configuration in the config file", name);
    loads = r.string("loads", "change");
    if (loads != "change" && loads != "absolute") fail("{}: 'loads' must be change or absolute, got '{}'", name, loads);
    if (r.has("absolute")) {
        const JsonReader a = r.object("absolute");
        absolute.held_fraction = a.number("held_fraction", absolute.held_fraction);
        absolute.support_fraction = a.number("support_fraction", absolute.support_fraction);
        absolute.zero_fraction = a.number("zero_fraction", absolute.zero_fraction);
        absolute.max_passes = static_cast<int>(a.integer("max_passes", absolute.max_passes));
        absolute.max_rest_iterations = static_cast<int>(a.integer("max_rest_iterations", absolute.max_rest_iterations));
        absolute.rest_tolerance = a.number("rest_tolerance", absolute.rest_tolerance);
        absolute.hold_support = a.boolean("hold_support", absolute.hold_support);
        a.reject_unknown_keys();
        if (!(absolute.held_fraction >= 0.0 && absolute.held_fraction < 1.0))
            fail("{}: absolute.held_fraction must be in [0, 1), got {}", name, absolute.held_fraction);
        if (!(absolute.support_fraction > 0.0 && absolute.support_fraction < 1.0))
            fail("{}: absolute.support_fraction must be in (0, 1), got {}", name, absolute.support_fraction);
        if (absolute.max_passes < 1 || absolute.max_rest_iterations < 1 || !(absolute.rest_tolerance > 0.0))
            fail("{}: absolute.max_passes and max_rest_iterations must be at least 1, rest_tolerance positive", name);
    }
    const nlohmann::json& list = r.array("configurations");
    if (list.empty()) fail("{}: 'configurations' is empty", name);
    if (loads == "absolute" && list.size() < 2)
        fail("{}: absolute loads need at least two configurations, got {}: one configuration gives only the change of "
             "loads (loads: change)",
             name, list.size());
    std::vector<Configuration> out;
    std::vector<Vec3> gravity;
    std::set<std::string> names;
    for (size_t i = 0; i < list.size(); ++i) {
        const std::string where = fmt::format("{}: configurations[{}]", name, i);
        const JsonReader c(list[i], where);
        Configuration conf;
        conf.name = c.string("name", fmt::format("configuration-{}", i + 1));
        if (conf.name.empty() || conf.name.find_first_of("/\\") != std::string::npos || conf.name == "." ||
            conf.name == ".." || conf.name.front() == '.')
            fail("{}: name '{}' must be a plain folder name", where, conf.name);
        if (!names.insert(conf.name).second) fail("{}: the name '{}' is used twice", where, conf.name);
        if (!c.has("gravity"))
            fail("{}: 'gravity' is missing: every configuration needs its gravity vector (the scanner's patient "
                 "orientation gives it)",
                 where);
        nlohmann::json one = config;
        for (const char* key : {"configurations", "loads", "source_configuration", "absolute"}) one.erase(key);
        one["target"] = c.string("target");
        one["gravity"] = list[i]["gravity"];
        gravity.push_back(c.vec3("gravity"));
        if (c.has("target_length_unit")) one["target_length_unit"] = c.string("target_length_unit");
        c.reject_unknown_keys();
        conf.parsed = parse_registration_json(&one, where, base, options.flags);
        out.push_back(std::move(conf));
    }
    const std::string source = r.string("source_configuration", out.front().name);
    source_index = out.size();
    for (size_t i = 0; i < out.size(); ++i)
        if (out[i].name == source) source_index = i;
    if (source_index == out.size())
        fail("{}: source_configuration '{}' is not the name of a configuration", name, source);
    // The source is the organ in the source configuration: in the change of loads every other
    // configuration is reached from it by the change of gravity.
    for (auto& c : out) c.parsed.problem.gravity_source = gravity[source_index];
    for (const auto& c : out) check_same_organ(c);
    return out;
}

// |sum F + M g| / |M g|: how well the identified forces carry the weight that loads the source.
double balance_error(const registration::RegistrationResult& r, const Vec3& load_gravity) {
    if (!(r.weight > 0.0) || !(load_gravity.norm() > 0.0)) return 0.0;
    return (r.resultant + r.weight * load_gravity.normalized()).norm() / r.weight;
}

nlohmann::json configuration_json(const Configuration& c, const registration::RegistrationResult& r) {
    const double weight = r.weight;
    return {{"name", c.name},
            {"folder", c.name},
            {"target", c.parsed.target_path.string()},
            {"gravity_m_s2", vec_json(c.parsed.problem.gravity)},
            {"load_gravity_m_s2", vec_json(c.parsed.problem.load_gravity())},
            {"converged", r.solve.converged},
            {"iterations", r.solve.iterations},
            {"identified_resultant_N", vec_json(r.resultant)},
            {"total_weight_N", weight},
            {"balance_rel_error", balance_error(r, c.parsed.problem.load_gravity())},
            {"regions", r.regions.size()},
            {"mean_control_point_distance_m", r.mean_distance}};
}

}  // namespace

bool has_configurations(const RegisterOptions& options, nlohmann::json& config) {
    if (options.flags.config.empty()) return false;
    config = read_json_file(options.flags.config);
    return config.is_object() && config.contains("configurations");
}

int run_register_configurations(const RegisterOptions& options, const nlohmann::json& config) {
    try {
        const nlohmann::json summary = register_configurations(options, config, options.flags.config,
                                                               fs::path(options.flags.config).parent_path());
        if (!summary.value("converged", false)) {
            print_error(summary.contains("message")
                            ? fmt::format("absolute loads: {}", summary["message"].get<std::string>())
                            : std::string("a configuration did not converge (summary.json says which)"));
            return kExitNotConverged;
        }
        return kExitOk;
    } catch (const std::exception& e) {
        return exit_after_error(e);
    }
}

nlohmann::json register_configurations(const RegisterOptions& options, const nlohmann::json& config,
                                       const std::string& name, const fs::path& base) {
    const auto start = Clock::now();
    std::vector<std::string> files{"rest.vtu", "summary.json"};
    OutputFolder out(options.out, files);
    if (!options.flags.config.empty()) out.protect(options.flags.config);
    std::vector<OutputFolder> folders;
    try {
        std::string loads;
        size_t source_index = 0;
        configurations::AbsoluteOptions absolute;
        std::vector<Configuration> configurations =
            parse_configurations(config, name, base, options, loads, source_index, absolute);
        const Logger logger = make_stderr_logger(options.quiet);
        for (const auto& c : configurations) {
            for (const auto& note : c.parsed.notes) logger.warn("{}: {}", c.name, note);
            out.protect(c.parsed.source_path);
            out.protect(c.parsed.target_path);
        }
        out.begin();
        std::vector<std::string> each{"registered.vtu", "control_points.vtu", "boundary_conditions.json", "summary.json"};
        if (options.report) each.insert(each.end() - 1, "report.html");
        for (const auto& c : configurations) {
            folders.emplace_back(out.dir() / c.name, each);
            folders.back().protect(c.parsed.source_path);
            folders.back().protect(c.parsed.target_path);
            folders.back().begin();
        }
        nlohmann::json summary = command_summary("register");
        summary["loads"] = loads;
        summary["source_configuration"] = configurations[source_index].name;
        summary["source"] = configurations[source_index].parsed.source_path.string();
        summary["material"] = material_json(configurations[source_index].parsed.problem.material);
        nlohmann::json list = nlohmann::json::array();
        bool converged = true;
        std::vector<std::string> outputs;
        if (loads == "change") {
            if (configurations.size() == 1) {
                summary["note"] = "one configuration: absolute loads cannot be separated from it; the forces are the "
                                  "change of loads from the source's configuration";
                logger.warn("{}", summary["note"].get<std::string>());
            }
            for (size_t i = 0; i < configurations.size(); ++i) {
                const auto& c = configurations[i];
                logger.info("configuration '{}' ({} of {}): change of loads from '{}'", c.name, i + 1,
                            configurations.size(), configurations[source_index].name);
                const auto t0 = Clock::now();
                const registration::RegistrationResult r = registration::register_mesh(c.parsed.problem, c.parsed.options, logger);
                write_registration_outputs(folders[i], c.parsed, r, seconds_since(t0));
                if (r.solve.converged && options.report) write_report(folders[i].dir(), folders[i].path("report.html"));
                list.push_back(configuration_json(c, r));
                converged = converged && r.solve.converged;
            }
        } else {
            std::vector<registration::RegistrationProblem> problems;
            for (const auto& c : configurations) problems.push_back(c.parsed.problem);
            const configurations::AbsoluteResult a = configurations::estimate_absolute_loads(
                problems, source_index, configurations[source_index].parsed.options, absolute, logger);
            if (!a.rest_converged) {
                summary["converged"] = false;
                summary["message"] = a.message;
                summary["absolute"] = {{"rest_converged", false}, {"rest_iterations", a.rest_iterations},
                                       {"rest_residual_m", a.rest_residual}, {"passes", a.outer_iterations},
                                       {"held_nodes", a.held.size()}};
                summary["outputs"] = nlohmann::json::array();
                finish_summary(summary, out.path("summary.json").string(), start);
                return summary;
            }
            const mesh::TetMesh& source = configurations[source_index].parsed.problem.source;
            mesh::io::MeshArrays arrays;
            arrays.point_arrays.push_back({"source_displacement", MatX(source.rest_positions - a.rest), false});
            arrays.point_arrays.push_back({"source_absolute_force", MatX(a.source_forces), false});
            MatX held = MatX::Zero(source.num_nodes(), 1);  // 1: the held support (bcid predict holds it)
            for (const Index v : a.held) held(v, 0) = 1.0;
            arrays.point_arrays.push_back({"held", held, true});
            mesh::io::write_mesh(out.path("rest.vtu"), a.rest, source.tets, arrays);
            outputs.push_back("rest.vtu");
            const Vec3 fs = sum_of_rows(a.source_forces);
            summary["absolute"] = {{"rest_converged", a.rest_converged},
                                   {"rest_iterations", a.rest_iterations},
                                   {"rest_residual_m", a.rest_residual},
                                   {"max_rest_to_source_m", (source.rest_positions - a.rest).rowwise().norm().maxCoeff()},
                                   {"irls_passes", a.irls_passes},
                                   {"passes", a.outer_iterations},
                                   {"last_pass_rest_change_m", a.rest_change},
                                   {"held_nodes", a.held.size()},
                                   {"options", {{"held_fraction", absolute.held_fraction},
                                                {"support_fraction", absolute.support_fraction},
                                                {"zero_fraction", absolute.zero_fraction},
                                                {"max_passes", absolute.max_passes},
                                                {"max_rest_iterations", absolute.max_rest_iterations},
                                                {"rest_tolerance", absolute.rest_tolerance},
                                                {"hold_support", absolute.hold_support}}},
                                   {"source_absolute_resultant_N", vec_json(fs)}};
            if (!a.rest_converged) summary["absolute"]["message"] = a.message;
            converged = a.rest_converged;
            for (size_t i = 0; i < configurations.size(); ++i) {
                Configuration c = configurations[i];
                c.parsed.problem.source.rest_positions = a.rest;  // registered from the rest shape
                c.parsed.problem.gravity_source = Vec3::Zero();
                c.parsed.source_path = out.path("rest.vtu");
                c.parsed.source_length_unit = std::string(1, 'm');  // rest.vtu is in metres (not "m": GCC 12 -Wrestrict false positive)
                const registration::RegistrationResult& r = a.absolute[i];
                write_registration_outputs(folders[i], c.parsed, r, seconds_since(start));
                if (r.solve.converged && options.report) write_report(folders[i].dir(), folders[i].path("report.html"));
                nlohmann::json j = configuration_json(c, r);
                const auto& ch = a.changes[i];
                j["change_of_loads"] = {{"converged", ch.solve.converged},
                                        {"identified_resultant_N", vec_json(ch.resultant)},
                                        {"total_weight_N", ch.weight}};
                list.push_back(j);
                converged = converged && r.solve.converged;
            }
        }
        summary["configurations"] = list;
        summary["converged"] = converged;
        for (const auto& c : configurations) outputs.push_back(fmt::format("{}/", c.name));
        summary["outputs"] = outputs;
        finish_summary(summary, out.path("summary.json").string(), start);
        if (converged)
            logger.info("wrote {}/summary.json and a folder per configuration ({:.3f} s)", out.dir().string(),
                        seconds_since(start));
        return summary;
    } catch (...) {
        for (auto& f : folders) f.clear_after_failure();
        out.clear_after_failure();
        throw;
    }
}

}  // namespace bcid::app

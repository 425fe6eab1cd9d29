// Registration config parsing: a JSON file, flags on top.
#include "config/parse_registration.hpp"

#include "config/json_reader.hpp"
#include "config/parse_scene.hpp"

#include <bcid/core/error.hpp>
#include <bcid/mesh/io/read_mesh.hpp>
#include <bcid/mesh/io/read_target.hpp>

#include <bcid/core/units.hpp>

#include <cmath>

namespace bcid::app {

namespace {

registration::Identification parse_identification(const std::string& name, const std::string& where) {
    if (name == "exact") return registration::Identification::Exact;
    if (name == "regularised") return registration::Identification::Regularised;
    fail("{}: identification must be 'exact' or 'regularised', got '{}'", where, name);
}

registration::NoiseSelection parse_noise_selection(const std::string& name, const std::string& where) {
    if (name == "discrepancy") return registration::NoiseSelection::Discrepancy;
    if (name == "plateau") return registration::NoiseSelection::Plateau;
    fail("{}: noise_selection must be 'discrepancy' or 'plateau', got '{}'", where, name);
}

double checked_hold_unmoved(double tolerance, const std::string& where) {
    if (!(tolerance >= 0.0) || !std::isfinite(tolerance))
        fail("{}: hold_unmoved must be a distance >= 0 (m), got {}", where, tolerance);
    return tolerance;
}

double checked_prior_exponent(double p, const std::string& where) {
    if (!(p > 0.0 && p <= 1.0)) fail("{}: prior_exponent must be in (0, 1], got {}", where, p);
    return p;
}

double checked_noise_level(double sigma, const std::string& where) {
    if (!(sigma >= 0.0) || !std::isfinite(sigma)) fail("{}: noise_level must be non-negative (m), got {}", where, sigma);
    return sigma;
}


registration::RegistrationMethod parse_method(const std::string& s) {
    if (s == "constraint") return registration::RegistrationMethod::Constraint;
    if (s == "penalty") return registration::RegistrationMethod::Penalty;
    fail("method must be 'constraint' or 'penalty', got '{}'", s);
}
registration::ConstraintMode parse_mode(const std::string& s) {
    if (s == "bilateral") return registration::ConstraintMode::Bilateral;
    if (s == "unilateral") return registration::ConstraintMode::Unilateral;
    fail("constraint must be 'bilateral' or 'unilateral', got '{}'", s);
}
geometry::SurfaceKind parse_surface(const std::string& s) {
    if (s == "pn") return geometry::SurfaceKind::Pn;
    if (s == "flat") return geometry::SurfaceKind::Flat;
    fail("surface must be 'pn' or 'flat', got '{}'", s);
}

}  // namespace

ParsedRegistration parse_registration(const RegisterFlags& flags) {
    if (flags.config.empty()) return parse_registration_json(nullptr, "register", ".", flags);
    const std::filesystem::path path = flags.config;
    const nlohmann::json json = read_json_file(path.string());
    return parse_registration_json(&json, path.string(), path.parent_path(), flags);
}

ParsedRegistration parse_registration_json(const nlohmann::json* config, const std::string& name,
                                           const std::filesystem::path& base_dir,
                                           const RegisterFlags& flags, const GivenInputs& given) {
    ParsedRegistration out;
    auto& problem = out.problem;
    auto& o = out.options;
    std::string source = flags.source, target = flags.target;
    std::string source_unit = "m", target_unit = "m";
    bool have_material = false;
    if (config != nullptr) {
        const nlohmann::json& json = *config;
        // `path` names the config in messages (a file, or the Python API's dict).
        const std::filesystem::path path = name;
        const JsonReader r(json, name);
        const auto resolve = [&](const std::string& file) {
            const std::filesystem::path p = file;
            return (p.is_absolute() ? p : base_dir / p).string();
        };
        if (r.has("source")) source = resolve(r.string("source"));
        if (r.has("target")) target = resolve(r.string("target"));
        source_unit = target_unit = r.string("length_unit", "m");
        source_unit = r.string("source_length_unit", source_unit);
        target_unit = r.string("target_length_unit", target_unit);
        if (r.has("material")) {
            const JsonReader m = r.object("material");
            problem.material.young_modulus = m.number("young_modulus");
            problem.material.poisson_ratio = m.number("poisson_ratio");
            problem.material.density = m.number("density");
            problem.material.law = fem::parse_material_law(m.string("law", "corotational"), path.string() + ": material");
            m.reject_unknown_keys();
            have_material = true;
        }
        problem.gravity = r.vec3("gravity", Vec3::Zero());
        problem.gravity_source = r.vec3("gravity_source", Vec3::Zero());
        o.method = parse_method(r.string("method", "constraint"));
        o.identification = parse_identification(r.string("identification", "exact"), path.string());
        if (r.has("noise_level")) o.noise_level = checked_noise_level(r.number("noise_level"), path.string());
        if (r.has("noise_selection"))
            o.noise_selection = parse_noise_selection(r.string("noise_selection"), path.string());
        if (r.has("hold_unmoved")) o.hold_unmoved = checked_hold_unmoved(r.number("hold_unmoved"), path.string());
        if (r.has("prior_exponent"))
            o.prior_exponent = checked_prior_exponent(r.number("prior_exponent"), path.string());
        o.penalty_stiffness = r.number("penalty_stiffness", o.penalty_stiffness);
        o.constraint = parse_mode(r.string("constraint", "bilateral"));
        o.surface = parse_surface(r.string("surface", "pn"));
        o.compliance = r.number("compliance", o.compliance);
        o.align = r.boolean("align", o.align);
        if (r.has("alignment")) {
            const JsonReader a = r.object("alignment");
            o.alignment.max_iterations = a.integer("max_iterations", o.alignment.max_iterations);
            o.alignment.warn_rms_fraction = a.number("warn_rms_fraction", o.alignment.warn_rms_fraction);
            o.alignment.keep_fraction = a.number("keep_fraction", o.alignment.keep_fraction);
            o.alignment.deformed_keep_fraction = a.number("deformed_keep_fraction", o.alignment.deformed_keep_fraction);
            o.tied_poses_by_energy = a.boolean("tied_poses_by_energy", o.tied_poses_by_energy);
            a.reject_unknown_keys();
        }
        o.max_correction = r.number("max_correction", o.max_correction);
        o.adapt_to_dense_targets = r.boolean("adapt_to_dense_targets", o.adapt_to_dense_targets);
        o.fill_uncovered_nodes = r.boolean("fill_uncovered_nodes", o.fill_uncovered_nodes);
        o.rigid_start = r.boolean("rigid_start", o.rigid_start);
        o.stiffness_decades = r.number("stiffness_decades", o.stiffness_decades);
        if (!(o.stiffness_decades >= 0.0)) fail("{}: stiffness_decades must be non-negative", path.string());
        o.line_search = r.boolean("line_search", o.line_search);
        o.normal_neighbours = r.integer("normal_neighbours", o.normal_neighbours);
        if (o.normal_neighbours < 3) fail("{}: normal_neighbours must be at least 3", path.string());
        const std::string direction = r.string("binding", "target_to_mesh");
        if (direction == "target_to_mesh") o.direction = registration::BindingDirection::TargetToMesh;
        else if (direction == "mesh_to_target") o.direction = registration::BindingDirection::MeshToTarget;
        else fail("{}: binding must be 'target_to_mesh' or 'mesh_to_target', got '{}'", path.string(), direction);
        o.normal_compatibility_deg = r.number("normal_compatibility_deg", o.normal_compatibility_deg);
        if (r.has("sharp_features")) {
            const JsonReader s = r.object("sharp_features");
            o.sharp.rule = registration::parse_sharp_rule(s.string("rule", "face_normals"));
            o.sharp.angle_deg = s.number("angle_deg", o.sharp.angle_deg);
            s.reject_unknown_keys();
        }
        if (r.has("control_points")) {
            const JsonReader c = r.object("control_points");
            o.control_stride = c.integer("stride", o.control_stride);
            c.reject_unknown_keys();
        }
        if (r.has("regions")) {
            const JsonReader g = r.object("regions");
            o.regions.relative_threshold = g.number("relative_threshold", o.regions.relative_threshold);
            o.regions.absolute_threshold = g.number("absolute_threshold_pa", o.regions.absolute_threshold);
            o.regions.kind_fraction = g.number("kind_fraction", o.regions.kind_fraction);
            g.reject_unknown_keys();
        }
        if (r.has("solver")) parse_static_options(r.object("solver"), o.solver);
        r.reject_unknown_keys();
    }
    if (!flags.source.empty()) source = flags.source;
    if (!flags.target.empty()) target = flags.target;
    if (flags.length_unit) source_unit = target_unit = *flags.length_unit;
    if (flags.source_length_unit) source_unit = *flags.source_length_unit;
    if (flags.target_length_unit) target_unit = *flags.target_length_unit;
    if (flags.young_modulus) problem.material.young_modulus = *flags.young_modulus;
    if (flags.poisson_ratio) problem.material.poisson_ratio = *flags.poisson_ratio;
    if (flags.density) problem.material.density = *flags.density;
    if (flags.law) problem.material.law = fem::parse_material_law(*flags.law, "--law");
    if (flags.identification) o.identification = parse_identification(*flags.identification, "--identification");
    if (flags.noise_level) o.noise_level = checked_noise_level(*flags.noise_level, "--noise-level");
    if (flags.noise_selection) o.noise_selection = parse_noise_selection(*flags.noise_selection, "--noise-selection");
    if (flags.hold_unmoved) o.hold_unmoved = checked_hold_unmoved(*flags.hold_unmoved, "--hold-unmoved");
    if (flags.prior_exponent) o.prior_exponent = checked_prior_exponent(*flags.prior_exponent, "--prior-exponent");
    have_material = have_material || (flags.young_modulus && flags.poisson_ratio && flags.density);
    if (flags.gravity) {
        if (flags.gravity->size() != 3) fail("--gravity takes three numbers");
        problem.gravity = Vec3((*flags.gravity)[0], (*flags.gravity)[1], (*flags.gravity)[2]);
    }
    if (flags.gravity_source) {
        if (flags.gravity_source->size() != 3) fail("--gravity-source takes three numbers");
        problem.gravity_source =
            Vec3((*flags.gravity_source)[0], (*flags.gravity_source)[1], (*flags.gravity_source)[2]);
    }
    if (flags.method) o.method = parse_method(*flags.method);
    if (flags.constraint) o.constraint = parse_mode(*flags.constraint);
    if (flags.surface) o.surface = parse_surface(*flags.surface);
    if (flags.sharp_rule) o.sharp.rule = registration::parse_sharp_rule(*flags.sharp_rule);
    if (flags.sharp_angle_deg) o.sharp.angle_deg = *flags.sharp_angle_deg;
    if (flags.penalty_stiffness) o.penalty_stiffness = *flags.penalty_stiffness;
    if (flags.compliance) o.compliance = *flags.compliance;
    if (flags.control_stride) o.control_stride = *flags.control_stride;
    if (flags.max_iterations) o.solver.max_iterations = *flags.max_iterations;
    if (flags.align) o.align = true;

    if (given.source != nullptr && !source.empty())
        fail("{}: a source mesh was given and 'source' names a file too: give one of them", name);
    if (given.target != nullptr && !target.empty())
        fail("{}: a target was given and 'target' names a file too: give one of them", name);
    if (source.empty() && given.source == nullptr) fail("register: no source mesh (config 'source' or --source)");
    if (target.empty() && given.target == nullptr) fail("register: no target surface (config 'target' or --target)");
    if (!have_material)
        fail("register: the material is needed (config 'material' or --young-modulus, "
             "--poisson-ratio and --density)");
    fem::check_material(problem.material, config != nullptr ? name : std::string("register"));
    if (o.control_stride < 1) fail("register: control point stride must be at least 1");
    if (o.compliance < 0.0) fail("register: compliance must be non-negative");
    if (o.alignment.max_iterations < 1) fail("register: alignment.max_iterations must be at least 1");
    if (!(o.alignment.warn_rms_fraction > 0.0))
        fail("register: alignment.warn_rms_fraction must be positive, got {}", o.alignment.warn_rms_fraction);
    if (!(o.alignment.keep_fraction > 0.0 && o.alignment.keep_fraction <= 1.0))
        fail("register: alignment.keep_fraction must be in (0, 1], got {}", o.alignment.keep_fraction);
    out.source_length_unit = source_unit;
    out.target_length_unit = target_unit;
    out.source_path = given.source != nullptr ? std::string(given.source_name) : source;
    out.target_path = given.target != nullptr ? std::string(given.target_name) : target;
    if (given.source != nullptr) {
        problem.source = *given.source;  // in source_length_unit, as a file's would be
        problem.source.rest_positions *= metres_per(parse_length_unit(source_unit));
        mesh::check_for_simulation(problem.source, given.source_name);
        problem.source_name = given.source_name;
    } else {
        problem.source = mesh::io::read_mesh(source, parse_length_unit(source_unit));
        problem.source_name = source;
    }
    mesh::io::TargetInput input;
    if (given.target != nullptr) {
        input = *given.target;
        const double unit = metres_per(parse_length_unit(target_unit));
        input.positions *= unit;
        mesh::io::check_given_target(input, given.target_name);
        problem.target_name = given.target_name;
    } else {
        input = mesh::io::read_target(target, parse_length_unit(target_unit));
        problem.target_name = target;
    }
    problem.target = mesh::SurfaceMesh{input.positions, input.faces};
    problem.target_normals = input.normals;
    if (!input.ignored_columns.empty())
        out.notes.push_back(fmt::format("{}: its columns {} are neither coordinates nor normals: left out", target,
                                        fmt::join(input.ignored_columns, ", ")));
    if (input.zero_normals > 0)
        out.notes.push_back(fmt::format("{}: {} zero normals in the file: its normals are ignored and estimated",
                                        target, input.zero_normals));
    return out;
}

}  // namespace bcid::app

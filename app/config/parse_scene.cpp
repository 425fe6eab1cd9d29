// Scene parsing: strict keys, SI values, lengths in the scene's unit.
#include "config/parse_scene.hpp"

#include "config/json_reader.hpp"

#include <bcid/core/error.hpp>
#include <bcid/mesh/io/read_mesh.hpp>

namespace bcid::app {

void parse_static_options(const JsonReader& r, simulation::StaticOptions& o) {
    o.max_iterations = r.integer("max_iterations", o.max_iterations);
    if (o.max_iterations < 1) fail("{}: max_iterations must be at least 1", r.where());
    o.relative_tolerance = r.number("relative_tolerance", o.relative_tolerance);
    if (!(o.relative_tolerance > 0.0)) fail("{}: relative_tolerance must be positive", r.where());
    o.violation_tolerance = r.number("violation_tolerance", o.violation_tolerance);
    const std::string tangent = r.string("tangent", "consistent");
    if (tangent == "consistent") o.tangent = fem::Tangent::Consistent;
    else if (tangent == "rkr") o.tangent = fem::Tangent::RotatedLinear;
    else fail("{}: tangent must be 'consistent' or 'rkr', got '{}'", r.where(), tangent);
    o.backend = linalg::parse_sparse_backend(r.string("linear_solver", linalg::to_string(o.backend)));
    o.constraints.augmentation = r.number("augmentation", o.constraints.augmentation);
    o.constraints.gauss_seidel.max_iterations =
        r.integer("constraint_max_iterations", o.constraints.gauss_seidel.max_iterations);
    o.constraints.gauss_seidel.relative_tolerance =
        r.number("constraint_relative_tolerance", o.constraints.gauss_seidel.relative_tolerance);
    r.reject_unknown_keys();
}

namespace {

simulation::NodeSelector parse_selector(const nlohmann::json& j, const std::string& where,
                                        double unit) {
    const JsonReader r(j, where);
    int kinds = 0;
    simulation::NodeSelector out;
    if (r.has("box")) {
        const JsonReader box = r.object("box");
        simulation::BoxSelector b{box.vec3("min") * unit, box.vec3("max") * unit};
        box.reject_unknown_keys();
        if ((b.min.array() > b.max.array()).any()) fail("{}: box min must not exceed max", where);
        out = b;
        ++kinds;
    }
    if (r.has("half_space")) {
        const JsonReader half = r.object("half_space");
        simulation::HalfSpaceSelector h{half.vec3("point") * unit, half.vec3("normal")};
        half.reject_unknown_keys();
        if (!(h.normal.norm() > 0.0)) fail("{}: half_space normal must be non-zero", where);
        out = h;
        ++kinds;
    }
    if (r.has("nodes")) {
        out = simulation::NodeIdSelector{r.indices("nodes")};
        ++kinds;
    }
    r.reject_unknown_keys();
    if (kinds != 1) fail("{}: a selector has exactly one of 'box', 'half_space', 'nodes'", where);
    return out;
}

}  // namespace

ParsedScene parse_scene(const std::filesystem::path& scene_path,
                        const std::optional<LengthUnit>& unit_override) {
    const nlohmann::json json = read_json_file(scene_path.string());
    const std::string name = scene_path.string();
    const JsonReader r(json, name);
    ParsedScene out;
    out.scene_path = scene_path;
    out.length_unit = parse_length_unit(r.string("length_unit", "m"));
    if (unit_override) out.length_unit = *unit_override;
    const double unit = metres_per(out.length_unit);
    const std::filesystem::path mesh = r.string("mesh");
    out.mesh_path = mesh.is_absolute() ? mesh : scene_path.parent_path() / mesh;

    simulation::SimulationScene& s = out.scene;
    const JsonReader material = r.object("material");
    s.material.young_modulus = material.number("young_modulus");
    s.material.poisson_ratio = material.number("poisson_ratio");
    s.material.density = material.number("density");
    material.reject_unknown_keys();
    fem::check_material(s.material, name + ": material");
    s.gravity = r.vec3("gravity", Vec3::Zero());
    if (r.has("fixed")) {
        const auto& fixed = r.array("fixed");
        for (size_t i = 0; i < fixed.size(); ++i)
            s.fixed.push_back(parse_selector(fixed[i], fmt::format("{}: fixed[{}]", name, i), unit));
    }
    s.selection_tolerance = r.number("selection_tolerance", 0.0) * unit;
    if (r.has("solver")) parse_static_options(r.object("solver"), s.solver);
    r.reject_unknown_keys();

    s.mesh = mesh::io::read_mesh(out.mesh_path, out.length_unit);
    s.mesh_source = out.mesh_path.string();
    return out;
}

}  // namespace bcid::app

// Scene parsing: strict keys, SI values, lengths in the scene's unit.
#include "config/parse_scene.hpp"

#include "config/json_reader.hpp"

#include <bcid/core/error.hpp>
#include <bcid/mesh/io/read_mesh.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace bcid::app {

void parse_static_options(const JsonReader& r, solver::StaticOptions& o) {
    o.max_iterations = r.integer("max_iterations", o.max_iterations);
    if (o.max_iterations < 1) fail("{}: max_iterations must be at least 1", r.where());
    o.relative_tolerance = r.number("relative_tolerance", o.relative_tolerance);
    if (!(o.relative_tolerance > 0.0)) fail("{}: relative_tolerance must be positive", r.where());
    o.violation_tolerance = r.number("violation_tolerance", o.violation_tolerance);
    o.halve_reversing_steps = r.boolean("halve_reversing_steps", o.halve_reversing_steps);
    o.extend_while_converging = r.boolean("extend_while_converging", o.extend_while_converging);
    o.curvature_passes = static_cast<int>(r.integer("curvature_passes", o.curvature_passes));
    if (o.curvature_passes < 0) fail("{}: curvature_passes must be 0 or more", r.where());
    const std::string tangent = r.string("tangent", "consistent");
    if (tangent == "consistent") o.tangent = fem::Tangent::Consistent;
    else if (tangent == "rkr") o.tangent = fem::Tangent::RotatedLinear;
    else fail("{}: tangent must be 'consistent' or 'rkr', got '{}'", r.where(), tangent);
    const std::string fallback = r.string("fallback_tangent", "rkr");
    if (fallback == "rkr") o.fallback_tangent = fem::Tangent::RotatedLinear;
    else if (fallback == "projected") o.fallback_tangent = fem::Tangent::Projected;
    else fail("{}: fallback_tangent must be 'rkr' or 'projected', got '{}'", r.where(), fallback);
    o.backend = linalg::parse_sparse_backend(r.string("linear_solver", linalg::to_string(o.backend)));
    o.constraints.augmentation = r.number("augmentation", o.constraints.augmentation);
    o.constraints.unilateral_augmentation =
        r.number("unilateral_augmentation", o.constraints.unilateral_augmentation);
    o.constraints.gauss_seidel.polish_after =
        r.integer("polish_after", o.constraints.gauss_seidel.polish_after);
    if (o.constraints.augmentation < 0.0 || o.constraints.unilateral_augmentation < 0.0)
        fail("{}: augmentation factors must be non-negative", r.where());
    o.constraints.gauss_seidel.max_iterations =
        r.integer("constraint_max_iterations", o.constraints.gauss_seidel.max_iterations);
    o.constraints.gauss_seidel.relative_tolerance =
        r.number("constraint_relative_tolerance", o.constraints.gauss_seidel.relative_tolerance);
    r.reject_unknown_keys();
}

namespace {

// "motion": {"translation": [x, y, z], "rotation": {"axis": [...], "angle_deg": a, "center": [...]}},
// lengths in the scene's unit; reached at the end of the load path.
simulation::PrescribedMotion parse_motion(const JsonReader& r, double unit) {
    simulation::PrescribedMotion m;
    m.translation = r.vec3("translation", Vec3::Zero()) * unit;
    if (r.has("rotation")) {
        const JsonReader rot = r.object("rotation");
        m.axis = rot.vec3("axis");
        m.angle_deg = rot.number("angle_deg");
        m.center = rot.vec3("center", Vec3::Zero()) * unit;
        rot.reject_unknown_keys();
        if (!(m.axis.norm() > 0.0)) fail("{}: the rotation axis must be non-zero", rot.where());
        m.axis.normalize();
    }
    r.reject_unknown_keys();
    simulation::check_motion(m, r.where());
    return m;
}

simulation::NodeSelector parse_selector(const nlohmann::json& j, const std::string& where,
                                        double unit, simulation::PrescribedMotion& motion, MatX3& positions) {
    const JsonReader r(j, where);
    if (r.has("motion")) motion = parse_motion(r.object("motion"), unit);
    if (r.has("positions")) {
        if (!r.has("nodes")) fail("{}: 'positions' (where the nodes end) needs the nodes by 'nodes'", where);
        positions = r.vec3_rows("positions") * unit;
        if (positions.rows() != static_cast<Index>(r.indices("nodes").size()))
            fail("{}: {} positions for {} nodes", where, positions.rows(), r.indices("nodes").size());
    }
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

Mat3 parse_rotation(const JsonReader& r) {
    if (!r.has("rotation")) return Mat3::Identity();
    const nlohmann::json& j = r.array("rotation");
    if (j.size() != 3) fail("{}: rotation must be a 3x3 matrix (rows) or use axis_angle_deg", r.where());
    Mat3 R;
    for (int i = 0; i < 3; ++i) {
        if (!j[static_cast<size_t>(i)].is_array() || j[static_cast<size_t>(i)].size() != 3)
            fail("{}: rotation must be a 3x3 matrix given as three rows", r.where());
        for (int k = 0; k < 3; ++k) {
            const auto& v = j[static_cast<size_t>(i)][static_cast<size_t>(k)];
            if (!v.is_number()) fail("{}: rotation entries must be numbers, got {}", r.where(), v.dump());
            R(i, k) = v.get<double>();
        }
    }
    return R;
}

// A box: centre, size (full edge lengths), and a rotation given as a matrix or an axis and an
// angle in degrees.
simulation::BoxObstacle parse_box(const JsonReader& r, double unit) {
    simulation::BoxObstacle box;
    box.center = r.vec3("center") * unit;
    box.half_extents = 0.5 * r.vec3("size") * unit;
    box.rotation = parse_rotation(r);
    if (r.has("axis_angle_deg")) {
        const JsonReader aa = r.object("axis_angle_deg");
        const Vec3 axis = aa.vec3("axis");
        const double angle = aa.number("angle");
        aa.reject_unknown_keys();
        if (!(axis.norm() > 0.0)) fail("{}: axis_angle_deg axis must be non-zero", r.where());
        box.rotation = Eigen::AngleAxisd(angle * 3.14159265358979323846 / 180.0, axis.normalized())
                           .toRotationMatrix() * box.rotation;
    }
    r.reject_unknown_keys();
    return box;
}

double parse_friction(const JsonReader& r, const std::string& where) {
    const double mu = r.number("friction", 0.0);
    if (!(mu >= 0.0) || !std::isfinite(mu))
        fail("{}: friction (the Coulomb coefficient) must be finite and non-negative, got {}", where, mu);
    return mu;
}

simulation::Obstacle parse_obstacle(const nlohmann::json& j, const std::string& where, double unit,
                                    double& friction, simulation::PrescribedMotion& motion) {
    const JsonReader r(j, where);
    friction = parse_friction(r, where);
    if (r.has("motion")) motion = parse_motion(r.object("motion"), unit);
    int kinds = 0;
    simulation::Obstacle out;
    if (r.has("plane")) {
        const JsonReader p = r.object("plane");
        const Vec3 normal = p.vec3("normal");
        if (!(normal.norm() > 0.0)) fail("{}: plane normal must be non-zero", where);
        out = simulation::PlaneObstacle{p.vec3("point") * unit, normal.normalized()};
        p.reject_unknown_keys();
        ++kinds;
    }
    if (r.has("box")) {
        out = parse_box(r.object("box"), unit);
        ++kinds;
    }
    if (r.has("sphere")) {
        const JsonReader sp = r.object("sphere");
        out = simulation::SphereObstacle{sp.vec3("center") * unit, sp.number("radius") * unit};
        sp.reject_unknown_keys();
        ++kinds;
    }
    r.reject_unknown_keys();
    if (kinds != 1) fail("{}: an obstacle has exactly one of 'plane', 'box', 'sphere'", where);
    simulation::check_obstacle(out, where);
    return out;
}

simulation::RigidBox parse_rigid_body(const nlohmann::json& j, const std::string& where, double unit) {
    const JsonReader r(j, where);
    simulation::RigidBox body;
    body.name = r.string("name", "body");
    body.shape = parse_box(r.object("box"), unit);
    body.mass = r.number("mass");
    body.friction = parse_friction(r, where);
    if (!(body.mass > 0.0)) fail("{}: mass must be positive (kg), got {}", where, body.mass);
    if (r.has("free_axes")) {
        body.free_axes = {false, false, false};
        for (const auto& axis : r.array("free_axes")) {
            const std::string a = axis.is_string() ? axis.get<std::string>() : "";
            if (a == "x") body.free_axes[0] = true;
            else if (a == "y") body.free_axes[1] = true;
            else if (a == "z") body.free_axes[2] = true;
            else fail("{}: free_axes holds \"x\", \"y\" or \"z\", got {}", where, axis.dump());
        }
    }
    r.reject_unknown_keys();
    simulation::check_obstacle(body.shape, where);
    return body;
}

}  // namespace

ParsedScene parse_scene(const std::filesystem::path& scene_path,
                        const std::optional<LengthUnit>& unit_override) {
    const nlohmann::json json = read_json_file(scene_path.string());
    ParsedScene out = parse_scene_json(json, scene_path.string(), scene_path.parent_path(), unit_override);
    out.scene_path = scene_path;
    return out;
}

ParsedScene parse_scene_json(const nlohmann::json& json, const std::string& name,
                             const std::filesystem::path& base_dir,
                             const std::optional<LengthUnit>& unit_override,
                             const mesh::TetMesh* given_mesh) {
    const JsonReader r(json, name);
    ParsedScene out;
    out.scene_path = name;
    out.length_unit = parse_length_unit(r.string("length_unit", "m"));
    (void)r.string("notes", "");  // free text for the reader (bcid export says what it wrote)
    if (unit_override) out.length_unit = *unit_override;
    const double unit = metres_per(out.length_unit);
    if (given_mesh != nullptr && r.has("mesh"))
        fail("{}: 'mesh' names a file but a mesh was given too: give one of them", name);
    if (given_mesh == nullptr) {
        const std::filesystem::path mesh = r.string("mesh");
        out.mesh_path = mesh.is_absolute() ? mesh : base_dir / mesh;
    }

    simulation::SimulationScene& s = out.scene;
    std::vector<Index> nodal_force_ids;
    MatX3 nodal_force_values(0, 3);
    std::filesystem::path start_path;
    if (r.has("start")) {
        const std::filesystem::path start = r.string("start");
        start_path = start.is_absolute() ? start : base_dir / start;
    }
    const JsonReader material = r.object("material");
    s.material.young_modulus = material.number("young_modulus");
    s.material.poisson_ratio = material.number("poisson_ratio");
    s.material.density = material.number("density");
    s.material.law = fem::parse_material_law(material.string("law", "corotational"), name + ": material");
    material.reject_unknown_keys();
    fem::check_material(s.material, name + ": material");
    s.gravity = r.vec3("gravity", Vec3::Zero());
    if (r.has("fixed")) {
        const auto& fixed = r.array("fixed");
        for (size_t i = 0; i < fixed.size(); ++i) {
            simulation::PrescribedMotion motion;
            MatX3 positions(0, 3);
            s.fixed.push_back(parse_selector(fixed[i], fmt::format("{}: fixed[{}]", name, i), unit, motion, positions));
            s.fixed_motion.push_back(motion);
            s.fixed_positions.push_back(positions);
        }
        if (std::all_of(s.fixed_positions.begin(), s.fixed_positions.end(), [](const MatX3& p) { return p.rows() == 0; }))
            s.fixed_positions.clear();
        if (std::all_of(s.fixed_motion.begin(), s.fixed_motion.end(), [](const auto& m) { return m.is_identity(); }))
            s.fixed_motion.clear();
    }
    if (r.has("nodal_forces")) {
        // {"nodes": [i, ...], "forces": [[fx, fy, fz], ...]} in newtons, added to gravity's load.
        const JsonReader f = r.object("nodal_forces");
        nodal_force_ids = f.indices("nodes");
        nodal_force_values = f.vec3_rows("forces");
        f.reject_unknown_keys();
        if (nodal_force_values.rows() != static_cast<Index>(nodal_force_ids.size()))
            fail("{}: nodal_forces: {} forces for {} nodes", name, nodal_force_values.rows(), nodal_force_ids.size());
    }
    s.selection_tolerance = r.number("selection_tolerance", 0.0) * unit;
    if (r.has("obstacles")) {
        const auto& obstacles = r.array("obstacles");
        for (size_t i = 0; i < obstacles.size(); ++i) {
            double mu = 0.0;
            simulation::PrescribedMotion motion;
            s.obstacles.push_back(parse_obstacle(obstacles[i], fmt::format("{}: obstacles[{}]", name, i), unit, mu, motion));
            s.obstacle_friction.push_back(mu);
            s.obstacle_motion.push_back(motion);
        }
        if (std::all_of(s.obstacle_motion.begin(), s.obstacle_motion.end(), [](const auto& m) { return m.is_identity(); }))
            s.obstacle_motion.clear();
        if (std::all_of(s.obstacle_friction.begin(), s.obstacle_friction.end(), [](double mu) { return mu == 0.0; }))
            s.obstacle_friction.clear();
    }
    if (r.has("rigid_bodies")) {
        const auto& bodies = r.array("rigid_bodies");
        for (size_t i = 0; i < bodies.size(); ++i)
            s.rigid_bodies.push_back(parse_rigid_body(bodies[i], fmt::format("{}: rigid_bodies[{}]", name, i), unit));
    }
    s.contact_margin = r.number("contact_margin", 0.0) * unit;
    s.body_proximal_stiffness = r.number("body_proximal_stiffness", 0.0);
    s.load_steps = r.integer("load_steps", s.load_steps);
    if (s.load_steps < 0) fail("{}: load_steps must be 0 (automatic) or positive", name);
    s.max_step_halvings = r.integer("max_step_halvings", s.max_step_halvings);
    if (s.max_step_halvings < 0) fail("{}: max_step_halvings must be non-negative", name);
    if (r.has("solver")) parse_static_options(r.object("solver"), s.solver);
    r.reject_unknown_keys();

    if (given_mesh != nullptr) {
        s.mesh = *given_mesh;
        s.mesh.rest_positions *= unit;  // in the scene's length unit, as a file's would be
        s.mesh_source = name + ": the given mesh";
        mesh::check_for_simulation(s.mesh, s.mesh_source);
    } else {
        s.mesh = mesh::io::read_mesh(out.mesh_path, out.length_unit);
        s.mesh_source = out.mesh_path.string();
    }
    if (!start_path.empty()) {
        // "start": a mesh with the same nodes and tets whose points are where Newton starts.
        const mesh::TetMesh start = mesh::io::read_mesh(start_path, out.length_unit);
        if (start.num_nodes() != s.mesh.num_nodes() || start.num_tets() != s.mesh.num_tets() || start.tets != s.mesh.tets)
            fail("{}: start: {} is not the mesh of {} in another configuration ({} nodes, {} tets; the mesh has {}, {})",
                 name, start_path.string(), s.mesh_source, start.num_nodes(), start.num_tets(), s.mesh.num_nodes(),
                 s.mesh.num_tets());
        s.start_positions = start.rest_positions;
    }
    if (!nodal_force_ids.empty()) {
        s.nodal_forces = MatX3::Zero(s.mesh.num_nodes(), 3);
        for (size_t k = 0; k < nodal_force_ids.size(); ++k) {
            const Index v = nodal_force_ids[k];
            if (v < 0 || v >= s.mesh.num_nodes())
                fail("{}: nodal_forces: node {} is not a node of {} ({} nodes)", name, v, s.mesh_source, s.mesh.num_nodes());
            s.nodal_forces.row(v) += nodal_force_values.row(static_cast<Index>(k));
        }
    }
    return out;
}

}  // namespace bcid::app

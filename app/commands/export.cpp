// bcid export: a registration's identified boundary conditions as a bcid scene, a SOFA scene, an
// FEBio model or a CSV table (README, Export). What every format holds: the source mesh at rest,
// the material, the load's gravity, the identified nodal forces and three nodes held where the
// registration put them, which hold the rigid modes (their reactions vanish at equilibrium).
#include "commands/commands.hpp"
#include "commands/common.hpp"
#include "config/json_reader.hpp"

#include <bcid/config.hpp>
#include <bcid/configurations/absolute_loads.hpp>
#include <bcid/core/atomic_file.hpp>
#include <bcid/core/error.hpp>
#include <bcid/mesh/io/read_arrays.hpp>
#include <bcid/mesh/io/write_mesh.hpp>
#include <bcid/registration/rigid_transform.hpp>

#include <fmt/format.h>

#include <map>
#include <numeric>
#include <sstream>

namespace bcid::app {

namespace fs = std::filesystem;

namespace {

// What a registration folder says about its identified boundary conditions.
struct Identified {
    fs::path dir;
    mesh::TetMesh source;   ///< the source mesh at rest (m)
    MatX3 registered;       ///< (#V x 3) where the registration put the nodes (m)
    MatX3 force;            ///< (#V x 3) identified constraint force on each node (N)
    fem::Material material;
    Vec3 gravity = Vec3::Zero();  ///< the gravity that loads the source (the change, m/s^2)
    VecXi region;           ///< (#V) index of the identified region, -1 for none
    std::vector<std::string> region_kind;
    std::array<Index, 3> held{};  ///< the nodes that hold the rigid modes
};

fem::Material material_of(const nlohmann::json& summary, const std::string& where) {
    const JsonReader r(summary, where);
    const JsonReader m = r.object("material");
    fem::Material out;
    out.young_modulus = m.number("young_modulus_Pa");
    out.poisson_ratio = m.number("poisson_ratio");
    out.density = m.number("density_kg_m3");
    out.law = fem::parse_material_law(m.string("law", "corotational"), where + ": material");
    fem::check_material(out, where + ": material");
    return out;
}

Identified read_identified(const fs::path& dir) {
    Identified id;
    id.dir = dir;
    const fs::path summary_path = dir / "summary.json";
    const nlohmann::json summary = read_json_file(summary_path.string());
    if (!summary.value("converged", false))
        fail("{}: the registration did not converge: it identified no boundary conditions to export",
             summary_path.string());
    id.material = material_of(summary, summary_path.string());
    const JsonReader s(summary, summary_path.string());
    id.gravity = s.vec3(summary.contains("load_gravity_m_s2") ? "load_gravity_m_s2" : "gravity_m_s2");

    const mesh::io::MeshWithArrays reg = mesh::io::read_arrays(dir / "registered.vtu");
    id.registered = reg.mesh.rest_positions;
    id.source = reg.mesh;
    id.source.rest_positions = id.registered - MatX3(mesh::io::point_array(reg, "displacement", 3));
    id.force = mesh::io::point_array(reg, "constraint_force", 3);
    if (id.source.num_nodes() < 4) fail("{}: no mesh to export", reg.source);

    id.region = VecXi::Constant(id.source.num_nodes(), -1);
    const fs::path bc_path = dir / "boundary_conditions.json";
    const nlohmann::json bc = read_json_file(bc_path.string());
    const JsonReader b(bc, bc_path.string());
    const nlohmann::json& regions = b.array("regions");
    for (size_t g = 0; g < regions.size(); ++g) {
        const JsonReader rg(regions[g], fmt::format("{}: regions[{}]", bc_path.string(), g));
        id.region_kind.push_back(rg.string("kind", "region"));
        for (const Index v : rg.indices("node_ids")) {
            if (v < 0 || v >= id.source.num_nodes())
                fail("{}: regions[{}] names node {} of a mesh of {} nodes", bc_path.string(), g, v, id.source.num_nodes());
            id.region[v] = static_cast<int>(g);
        }
    }
    id.held = configurations::far_apart_nodes(id.registered);
    return id;
}

// The rigid motion that best carries the rest nodes onto the registered ones (least squares),
// as a prescribed motion about the rest centroid.
nlohmann::json rigid_motion_json(const MatX3& rest, const MatX3& moved) {
    const registration::RigidTransform t = registration::best_fit(rest, moved);
    const Vec3 c = rest.colwise().mean().transpose();
    const Vec3 translation = t.apply(c) - c;  // about c: x -> c + R (x - c) + translation
    nlohmann::json j = {{"translation", {translation.x(), translation.y(), translation.z()}}};
    if (t.angle_deg() > 0.0)
        j["rotation"] = {{"axis", {t.axis().x(), t.axis().y(), t.axis().z()}},
                         {"angle_deg", t.angle_deg()},
                         {"center", {c.x(), c.y(), c.z()}}};
    return j;
}

std::vector<Index> loaded_nodes(const Identified& id) {
    std::vector<Index> out;
    for (Index i = 0; i < id.force.rows(); ++i)
        if (id.force.row(i).squaredNorm() > 0.0) out.push_back(i);
    return out;
}

nlohmann::json row_json(const MatX3& m, Index i) { return {m(i, 0), m(i, 1), m(i, 2)}; }

// The bcid scene, with the source mesh written beside it as FILE's stem + ".mesh.vtu" and the
// registered configuration, where Newton starts, as ".start.vtu": dead forces that hold a body
// have other equilibria than the registered one, which a load path from rest can end on.
void export_scene(const Identified& id, const fs::path& file) {
    const fs::path mesh_file = file.parent_path() / (file.stem().string() + ".mesh.vtu");
    const fs::path start_file = file.parent_path() / (file.stem().string() + ".start.vtu");
    nlohmann::json scene;
    scene["notes"] = fmt::format(
        "bcid {} export of {}: the source at rest, the gravity that loaded it, the identified nodal "
        "forces, and nodes {} {} {} held where the registration put them (they hold the rigid modes; "
        "their reactions vanish at equilibrium)",
        config::kVersion, fs::absolute(id.dir).string(), id.held[0], id.held[1], id.held[2]);
    scene["mesh"] = mesh_file.filename().string();
    scene["start"] = start_file.filename().string();
    scene["length_unit"] = "m";
    scene["material"] = {{"young_modulus", id.material.young_modulus},
                         {"poisson_ratio", id.material.poisson_ratio},
                         {"density", id.material.density},
                         {"law", fem::to_string(id.material.law)}};
    scene["gravity"] = {id.gravity.x(), id.gravity.y(), id.gravity.z()};
    nlohmann::json held = {{"nodes", {id.held[0], id.held[1], id.held[2]}},
                           {"motion", rigid_motion_json(id.source.rest_positions, id.registered)}};
    for (const Index v : id.held) held["positions"].push_back(row_json(id.registered, v));
    scene["fixed"] = nlohmann::json::array({held});
    nlohmann::json forces = {{"nodes", nlohmann::json::array()}, {"forces", nlohmann::json::array()}};
    for (const Index v : loaded_nodes(id)) {
        forces["nodes"].push_back(v);
        forces["forces"].push_back(row_json(id.force, v));
    }
    scene["nodal_forces"] = forces;
    mesh::io::write_mesh(mesh_file, id.source.rest_positions, id.source.tets, {});
    mesh::io::write_mesh(start_file, id.registered, id.source.tets, {});
    write_json(file, scene);
}

std::string join_rows(const MatX3& m, const std::vector<Index>& rows, const char* sep) {
    std::string out;
    for (const Index v : rows) {
        if (!out.empty()) out += sep;
        out += fmt::format("{:.17g} {:.17g} {:.17g}", m(v, 0), m(v, 1), m(v, 2));
    }
    return out;
}

std::vector<Index> all_nodes(Index n) {
    std::vector<Index> v(static_cast<size_t>(n));
    std::iota(v.begin(), v.end(), Index{0});
    return v;
}

std::string join_indices(const std::vector<Index>& v, const char* sep, Index base) {
    std::string out;
    for (const Index i : v) {
        if (!out.empty()) out += sep;
        out += std::to_string(i + base);
    }
    return out;
}

// A SOFA scene (v23.06 component names): every node and tet inline, the rest shape as the
// mechanical object's rest_position and the registered configuration as its position, held nodes
// fixed where they are, the identified forces as a ConstantForceField.
void export_sofa(const Identified& id, const fs::path& file) {
    const Index n = id.source.num_nodes();
    std::vector<Index> tets;
    for (Index t = 0; t < id.source.num_tets(); ++t)
        for (int k = 0; k < 4; ++k) tets.push_back(id.source.tets(t, k));
    const std::vector<Index> loaded = loaded_nodes(id);
    const double e = id.material.young_modulus, nu = id.material.poisson_ratio;
    std::ostringstream s;
    s << "<?xml version=\"1.0\"?>\n"
      << fmt::format("<!-- bcid {} export of {}: static equilibrium of the source under gravity and the identified\n"
                     "     nodal forces (N); nodes {} {} {} hold the rigid modes. SI units. For SOFA v23.06. -->\n",
                     config::kVersion, fs::absolute(id.dir).string(), id.held[0], id.held[1], id.held[2])
      << fmt::format("<Node name=\"root\" gravity=\"{:.17g} {:.17g} {:.17g}\" dt=\"1\">\n", id.gravity.x(), id.gravity.y(),
                     id.gravity.z());
    for (const char* plugin :
         {"Sofa.Component.ODESolver.Backward", "Sofa.Component.LinearSolver.Direct", "Sofa.Component.StateContainer",
          "Sofa.Component.Topology.Container.Dynamic", "Sofa.Component.Mass", "Sofa.Component.SolidMechanics.FEM.Elastic",
          "Sofa.Component.SolidMechanics.FEM.HyperElastic", "Sofa.Component.Constraint.Projective",
          "Sofa.Component.MechanicalLoad"})
        s << "  <RequiredPlugin name=\"" << plugin << "\"/>\n";
    s << "  <DefaultAnimationLoop/>\n"
      << "  <Node name=\"organ\">\n"
      << "    <StaticSolver newton_iterations=\"50\" absolute_residual_tolerance_threshold=\"1e-12\"/>\n"
      << "    <SparseLDLSolver template=\"CompressedRowSparseMatrixMat3x3d\"/>\n"
      << "    <TetrahedronSetTopologyContainer name=\"topology\" tetrahedra=\"" << join_indices(tets, " ", 0) << "\"/>\n"
      << "    <MechanicalObject name=\"dofs\" template=\"Vec3d\" rest_position=\""
      << join_rows(id.source.rest_positions, all_nodes(n), "  ") << "\" position=\""
      << join_rows(id.registered, all_nodes(n), "  ") << "\"/>\n"
      << fmt::format("    <MeshMatrixMass massDensity=\"{:.17g}\" lumping=\"true\"/>\n", id.material.density);
    if (id.material.law == fem::MaterialLaw::Corotational) {
        s << fmt::format("    <TetrahedronFEMForceField name=\"fem\" method=\"large\" youngModulus=\"{:.17g}\" "
                         "poissonRatio=\"{:.17g}\"/>\n",
                         e, nu);
    } else {
        const double mu = e / (2.0 * (1.0 + nu)), lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
        s << fmt::format("    <TetrahedronHyperelasticityFEMForceField name=\"fem\" materialName=\"{}\" "
                         "ParameterSet=\"{:.17g} {:.17g}\"/>\n",
                         id.material.law == fem::MaterialLaw::NeoHookean ? "NeoHookean" : "StVenantKirchhoff", mu, lambda);
    }
    s << "    <FixedConstraint name=\"held\" indices=\"" << join_indices({id.held.begin(), id.held.end()}, " ", 0)
      << "\"/>\n";
    if (!loaded.empty())
        s << "    <ConstantForceField name=\"identified\" indices=\"" << join_indices(loaded, " ", 0) << "\" forces=\""
          << join_rows(id.force, loaded, "  ") << "\"/>\n";
    s << "  </Node>\n</Node>\n";
    write_file_atomically(file, s.str());
}

// An FEBio model (febio_spec 4.0): a static solid analysis in one step, the identified forces as a
// nodal_force load through a vec3 node data map, the held nodes' displacements prescribed.
void export_febio(const Identified& id, const fs::path& file) {
    const Index n = id.source.num_nodes();
    const std::vector<Index> loaded = loaded_nodes(id);
    std::ostringstream s;
    s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << fmt::format("<!-- bcid {} export of {}: static equilibrium of the source under gravity and the identified\n"
                     "     nodal forces (N); nodes {} {} {} (1-based {} {} {}) moved where the registration put them. SI units. -->\n",
                     config::kVersion, fs::absolute(id.dir).string(), id.held[0], id.held[1], id.held[2], id.held[0] + 1,
                     id.held[1] + 1, id.held[2] + 1)
      << "<febio_spec version=\"4.0\">\n"
      << "  <Module type=\"solid\"/>\n"
      << "  <Control>\n    <analysis>STATIC</analysis>\n    <time_steps>10</time_steps>\n"
      << "    <step_size>0.1</step_size>\n    <solver type=\"solid\"/>\n  </Control>\n"
      << "  <Material>\n";
    // FEBio has no co-rotational linear material: the nearest at small strain is St Venant-Kirchhoff.
    const char* type = id.material.law == fem::MaterialLaw::NeoHookean ? "neo-Hookean" : "isotropic elastic";
    s << fmt::format("    <material id=\"1\" name=\"organ\" type=\"{}\">\n      <density>{:.17g}</density>\n"
                     "      <E>{:.17g}</E>\n      <v>{:.17g}</v>\n    </material>\n  </Material>\n",
                     type, id.material.density, id.material.young_modulus, id.material.poisson_ratio)
      << "  <Mesh>\n    <Nodes name=\"organ\">\n";
    for (Index i = 0; i < n; ++i)
        s << fmt::format("      <node id=\"{}\">{:.17g},{:.17g},{:.17g}</node>\n", i + 1, id.source.rest_positions(i, 0),
                         id.source.rest_positions(i, 1), id.source.rest_positions(i, 2));
    s << "    </Nodes>\n    <Elements type=\"tet4\" name=\"organ\">\n";
    for (Index t = 0; t < id.source.num_tets(); ++t)
        s << fmt::format("      <elem id=\"{}\">{},{},{},{}</elem>\n", t + 1, id.source.tets(t, 0) + 1,
                         id.source.tets(t, 1) + 1, id.source.tets(t, 2) + 1, id.source.tets(t, 3) + 1);
    s << "    </Elements>\n";
    for (int k = 0; k < 3; ++k) s << fmt::format("    <NodeSet name=\"held{}\">{}</NodeSet>\n", k, id.held[static_cast<size_t>(k)] + 1);
    if (!loaded.empty()) s << "    <NodeSet name=\"loaded\">" << join_indices(loaded, ",", 1) << "</NodeSet>\n";
    s << "  </Mesh>\n  <MeshDomains>\n    <SolidDomain name=\"organ\" mat=\"organ\"/>\n  </MeshDomains>\n";
    if (!loaded.empty()) {
        s << "  <MeshData>\n    <NodeData name=\"identified_force\" node_set=\"loaded\" data_type=\"vec3\">\n";
        for (size_t k = 0; k < loaded.size(); ++k)
            s << fmt::format("      <node lid=\"{}\">{:.17g},{:.17g},{:.17g}</node>\n", k + 1, id.force(loaded[k], 0),
                             id.force(loaded[k], 1), id.force(loaded[k], 2));
        s << "    </NodeData>\n  </MeshData>\n";
    }
    s << "  <Boundary>\n";
    for (int k = 0; k < 3; ++k) {
        const Index v = id.held[static_cast<size_t>(k)];
        for (int a = 0; a < 3; ++a)
            s << fmt::format("    <bc name=\"held{}_{}\" type=\"prescribed displacement\" node_set=\"held{}\">\n"
                             "      <dof>{}</dof>\n      <value lc=\"1\">{:.17g}</value>\n      <relative>0</relative>\n    </bc>\n",
                             k, "xyz"[a], k, "xyz"[a], id.registered(v, a) - id.source.rest_positions(v, a));
    }
    s << "  </Boundary>\n  <Loads>\n";
    // FEBio adds -density * force: the body force is minus the gravity.
    s << fmt::format("    <body_load name=\"gravity\" type=\"body force\">\n      <force lc=\"1\">{:.17g},{:.17g},{:.17g}</force>\n"
                     "    </body_load>\n",
                     -id.gravity.x(), -id.gravity.y(), -id.gravity.z());
    if (!loaded.empty())
        s << "    <nodal_load name=\"identified\" type=\"nodal_force\" node_set=\"loaded\">\n"
          << "      <value lc=\"1\" type=\"map\">identified_force</value>\n    </nodal_load>\n";
    s << "  </Loads>\n  <LoadData>\n    <load_controller id=\"1\" name=\"ramp\" type=\"loadcurve\">\n"
      << "      <interpolate>LINEAR</interpolate>\n      <points>\n        <pt>0,0</pt>\n        <pt>1,1</pt>\n"
      << "      </points>\n    </load_controller>\n  </LoadData>\n"
      << "  <Output>\n    <plotfile type=\"febio\">\n      <var type=\"displacement\"/>\n      <var type=\"stress\"/>\n"
      << "      <var type=\"reaction forces\"/>\n    </plotfile>\n  </Output>\n</febio_spec>\n";
    write_file_atomically(file, s.str());
}

// One row per node that carries an identified force: for pandas.read_csv.
void export_csv(const Identified& id, const fs::path& file) {
    std::string s = "node,x_m,y_m,z_m,force_x_N,force_y_N,force_z_N,region,region_kind\n";
    for (const Index v : loaded_nodes(id)) {
        const int g = id.region[v];
        s += fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{},{}\n", v, id.registered(v, 0),
                         id.registered(v, 1), id.registered(v, 2), id.force(v, 0), id.force(v, 1), id.force(v, 2), g,
                         g < 0 ? "none" : id.region_kind[static_cast<size_t>(g)]);
    }
    write_file_atomically(file, s);
}

}  // namespace

int run_export(const ExportOptions& options) {
    const auto start = Clock::now();
    try {
        const Logger logger = make_stderr_logger(options.quiet);
        const std::map<std::string, void (*)(const Identified&, const fs::path&)> writers{
            {"scene", export_scene}, {"sofa", export_sofa}, {"febio", export_febio}, {"csv", export_csv}};
        const auto writer = writers.find(options.format);
        if (writer == writers.end()) fail("--format must be scene, sofa, febio or csv, got '{}'", options.format);
        const Identified id = read_identified(options.dir);
        const fs::path file = options.output;
        writer->second(id, file);
        nlohmann::json j = command_summary("export");
        j["registration"] = options.dir;
        j["format"] = options.format;
        j["output"] = options.output;
        j["nodes"] = id.source.num_nodes();
        j["loaded_nodes"] = loaded_nodes(id).size();
        j["held_nodes"] = {id.held[0], id.held[1], id.held[2]};
        const Vec3 total = sum_of_rows(id.force);
        j["identified_resultant_N"] = {total.x(), total.y(), total.z()};
        j["gravity_m_s2"] = {id.gravity.x(), id.gravity.y(), id.gravity.z()};
        finish_summary(j, options.summary, start);
        logger.info("wrote {} ({}: {} loaded nodes, nodes {} {} {} held)", file.string(), options.format,
                    loaded_nodes(id).size(), id.held[0], id.held[1], id.held[2]);
        return kExitOk;
    } catch (const std::exception& e) {
        return exit_after_error(e);
    }
}

}  // namespace bcid::app

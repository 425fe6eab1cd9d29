// The bcid Python module (_bcid, wrapped by the package bcid): meshes and results as numpy
// arrays, the scene and registration configs as the CLI's JSON (dicts on the Python side), the
// solves without the GIL, bcid::Error as bcid.Error with the same messages.
#include "commands/commands.hpp"
#include "commands/common.hpp"
#include "commands/configurations.hpp"
#include "commands/output_folder.hpp"
#include "commands/outputs.hpp"
#include "config/parse_registration.hpp"
#include "config/parse_scene.hpp"

#include <bcid/config.hpp>
#include <bcid/core/build_info.hpp>
#include <bcid/core/error.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/mesh/io/read_mesh.hpp>
#include <bcid/mesh/io/read_target.hpp>
#include <bcid/registration/registration.hpp>
#include <bcid/simulation/direct_simulation.hpp>

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>

namespace py = pybind11;
using namespace bcid;

namespace {

// JSON text crosses the boundary; the Python side turns it into dicts (json.loads).
std::string dump(const nlohmann::json& j) {
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

nlohmann::json parse_config(const std::string& text, const std::string& name) {
    try {
        return nlohmann::json::parse(text, nullptr, true, true);
    } catch (const nlohmann::json::exception& e) {
        fail("{}: invalid JSON: {}", name, e.what());
    }
}

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Where output goes: an OutputFolder run as the CLI runs it (earlier outputs removed first,
// cleared when the run fails).
template <typename Write>
void write_outputs(const std::optional<std::filesystem::path>& out, std::vector<std::string> files,
                   const std::vector<std::filesystem::path>& inputs, const Write& write) {
    if (!out) return;
    app::OutputFolder folder(*out, std::move(files));
    for (const auto& input : inputs)
        if (!input.empty()) folder.protect(input);
    try {
        folder.begin();
        write(folder);
    } catch (...) {
        folder.clear_after_failure();
        throw;
    }
}

struct SimulationRun {
    mesh::TetMesh mesh;
    simulation::SimulationResult result;
    std::string summary;
};

struct RegistrationRun {
    mesh::TetMesh source;
    registration::RegistrationResult result;
    std::string summary;
    std::string boundary_conditions;
};

SimulationRun simulate(const std::string& scene_json, const std::string& name,
                       const std::filesystem::path& base_dir, const std::optional<mesh::TetMesh>& mesh,
                       const std::optional<std::filesystem::path>& out, bool quiet) {
    const auto start = std::chrono::steady_clock::now();
    const nlohmann::json json = parse_config(scene_json, name);
    const app::ParsedScene parsed =
        app::parse_scene_json(json, name, base_dir, std::nullopt, mesh ? &*mesh : nullptr);
    SimulationRun run;
    {
        py::gil_scoped_release release;
        run.result = simulation::run_simulation(parsed.scene, app::make_stderr_logger(quiet));
    }
    const double wall = seconds_since(start);
    nlohmann::json summary = app::simulation_summary(parsed, run.result, wall);
    write_outputs(out, {"deformed.vtu", "surface.stl", "surface.vtu", "summary.json"},
                  {parsed.mesh_path}, [&](const app::OutputFolder& folder) {
                      summary = app::write_simulation_outputs(folder, parsed, run.result, wall);
                  });
    run.mesh = parsed.scene.mesh;
    run.summary = dump(summary);
    return run;
}

RegistrationRun register_(const std::string& config_json, const std::string& name,
                          const std::filesystem::path& base_dir,
                          const std::optional<mesh::TetMesh>& source,
                          const std::optional<mesh::io::TargetInput>& target,
                          const std::optional<std::filesystem::path>& out, bool quiet) {
    const auto start = std::chrono::steady_clock::now();
    const nlohmann::json json = parse_config(config_json, name);
    app::GivenInputs given;
    if (source) given.source = &*source;
    if (target) given.target = &*target;
    const app::ParsedRegistration parsed =
        app::parse_registration_json(&json, name, base_dir, app::RegisterFlags{}, given);
    const Logger logger = app::make_stderr_logger(quiet);
    for (const auto& note : parsed.notes) logger.warn("{}", note);
    RegistrationRun run;
    {
        py::gil_scoped_release release;
        run.result = registration::register_mesh(parsed.problem, parsed.options, logger);
    }
    const double wall = seconds_since(start);
    nlohmann::json summary = app::registration_summary(parsed, run.result, wall);
    write_outputs(out, {"registered.vtu", "control_points.vtu", "boundary_conditions.json", "summary.json"},
                  {source ? std::filesystem::path() : parsed.source_path,
                   target ? std::filesystem::path() : parsed.target_path},
                  [&](const app::OutputFolder& folder) {
                      summary = app::write_registration_outputs(folder, parsed, run.result, wall);
                  });
    run.source = parsed.problem.source;
    run.summary = dump(summary);
    run.boundary_conditions = dump(app::boundary_conditions_json(run.result, parsed.options));
    return run;
}

}  // namespace

PYBIND11_MODULE(_bcid, m) {
    m.doc() = "bcid: model-based identification of anatomical boundary conditions (C++ core)";
    m.attr("__version__") = config::kVersion;
    m.attr("licence") = config::kLicence;
    py::register_exception<Error>(m, "Error", PyExc_RuntimeError);
    m.def("build_info", [] { return build_info_text(); }, "What bcid --version prints");
    m.def(
        "set_command_line",
        [](const std::vector<std::string>& args) {
            std::vector<const char*> argv;
            for (const auto& a : args) argv.push_back(a.c_str());
            app::set_command_line(static_cast<int>(argv.size()), argv.data());
        },
        "What summary.json records as the command line (the package sets sys.argv)");

    py::class_<mesh::TetMesh>(m, "TetMesh", "A linear tetrahedral mesh: points (n, 3) in m, tets (m, 4)")
        .def(py::init<>())
        .def(py::init([](const MatX3& points, const MatX4i& tets) { return mesh::TetMesh{points, tets}; }),
             py::arg("points"), py::arg("tets"))
        .def_readwrite("points", &mesh::TetMesh::rest_positions)
        .def_readwrite("tets", &mesh::TetMesh::tets)
        .def("__repr__", [](const mesh::TetMesh& t) {
            return fmt::format("<bcid.TetMesh: {} nodes, {} tetrahedra>", t.num_nodes(), t.num_tets());
        });

    py::class_<mesh::io::TargetInput>(m, "Target",
                                      "A target: points (n, 3) in m, faces (f, 3) (0 rows: a point "
                                      "cloud), normals (n, 3) or 0 rows")
        .def(py::init<>())
        .def(py::init([](const MatX3& points, const MatX3i& faces, const MatX3& normals) {
                 mesh::io::TargetInput t;
                 t.positions = points;
                 t.faces = faces;
                 t.normals = normals;
                 return t;
             }),
             py::arg("points"), py::arg("faces"), py::arg("normals"))
        .def_readwrite("points", &mesh::io::TargetInput::positions)
        .def_readwrite("faces", &mesh::io::TargetInput::faces)
        .def_readwrite("normals", &mesh::io::TargetInput::normals)
        .def_readonly("ignored_columns", &mesh::io::TargetInput::ignored_columns,
                      "Columns of a point table that its header named and that are neither x y z nor normals "
                      "(colours, intensity): left out")
        .def("__repr__", [](const mesh::io::TargetInput& t) {
            return fmt::format("<bcid.Target: {} points, {} faces>", t.positions.rows(), t.faces.rows());
        });

    m.def("read_mesh",
          [](const std::filesystem::path& path, const std::string& unit) {
              return mesh::io::read_mesh(path, parse_length_unit(unit));
          },
          py::arg("path"), py::arg("length_unit") = "m",
          "Reads a tetrahedral mesh (.vtu, .vtk, .msh), coordinates scaled to metres");
    m.def("read_target",
          [](const std::filesystem::path& path, const std::string& unit) {
              return mesh::io::read_target(path, parse_length_unit(unit));
          },
          py::arg("path"), py::arg("length_unit") = "m",
          "Reads a registration target (a surface or a point cloud), coordinates scaled to metres");

    py::class_<SimulationRun>(m, "SimulationRun")
        .def_property_readonly("mesh", [](const SimulationRun& r) { return r.mesh; })
        .def_property_readonly("converged", [](const SimulationRun& r) { return r.result.solve.converged; })
        .def_property_readonly("message", [](const SimulationRun& r) { return r.result.solve.message; })
        .def_property_readonly("positions", [](const SimulationRun& r) { return r.result.solve.positions; })
        .def_property_readonly("displacement", [](const SimulationRun& r) { return r.result.displacement; })
        .def_property_readonly("constraint_force", [](const SimulationRun& r) { return r.result.constraint_force; })
        .def_property_readonly("constraint_kind", [](const SimulationRun& r) { return r.result.constraint_kind; })
        .def_property_readonly("von_mises", [](const SimulationRun& r) { return r.result.von_mises.nodal; })
        .def_property_readonly("von_mises_element", [](const SimulationRun& r) { return r.result.von_mises.element; })
        .def_property_readonly("inverted_elements", [](const SimulationRun& r) { return r.result.inverted_elements; })
        .def_property_readonly("warnings", [](const SimulationRun& r) { return r.result.warnings; })
        .def_property_readonly("summary_json", [](const SimulationRun& r) { return r.summary; });

    py::class_<RegistrationRun>(m, "RegistrationRun")
        .def_property_readonly("source", [](const RegistrationRun& r) { return r.source; })
        .def_property_readonly("converged", [](const RegistrationRun& r) { return r.result.solve.converged; })
        .def_property_readonly("message", [](const RegistrationRun& r) { return r.result.solve.message; })
        .def_property_readonly("positions", [](const RegistrationRun& r) { return r.result.solve.positions; })
        .def_property_readonly("displacement", [](const RegistrationRun& r) { return r.result.displacement; })
        .def_property_readonly("constraint_force", [](const RegistrationRun& r) { return r.result.forces.force; })
        .def_property_readonly("force_density", [](const RegistrationRun& r) { return r.result.forces.force_density; })
        .def_property_readonly("von_mises", [](const RegistrationRun& r) { return r.result.von_mises.nodal; })
        .def_property_readonly("control_points", [](const RegistrationRun& r) { return r.result.control_points.positions; })
        .def_property_readonly("control_point_force", [](const RegistrationRun& r) { return r.result.point_force; })
        .def_property_readonly("resultant", [](const RegistrationRun& r) { return r.result.resultant; })
        .def_property_readonly("warnings", [](const RegistrationRun& r) { return r.result.warnings; })
        .def_property_readonly("inverted_elements", [](const RegistrationRun& r) { return r.result.inverted_elements; })
        .def_property_readonly("summary_json", [](const RegistrationRun& r) { return r.summary; })
        .def_property_readonly("boundary_conditions_json",
                               [](const RegistrationRun& r) { return r.boundary_conditions; });

    m.def("simulate", &simulate, py::arg("scene_json"), py::arg("name"), py::arg("base_dir"),
          py::arg("mesh"), py::arg("out"), py::arg("quiet"));
    m.def("register", &register_, py::arg("config_json"), py::arg("name"), py::arg("base_dir"),
          py::arg("source"), py::arg("target"), py::arg("out"), py::arg("quiet"));
    m.def(
        "lists_configurations",
        [](const std::string& config_json, const std::string& name) {
            const nlohmann::json config = parse_config(config_json, name);
            return config.is_object() && config.contains("configurations");
        },
        py::arg("config_json"), py::arg("name"), "True for a config with \"configurations\"");
    m.def(
        "register_configurations",
        [](const std::string& config_json, const std::string& name, const std::filesystem::path& base_dir,
           const std::string& out, bool quiet, bool report) {
            const nlohmann::json config = parse_config(config_json, name);
            app::RegisterOptions o;
            o.out = out;
            o.quiet = quiet;
            o.report = report;
            py::gil_scoped_release release;
            return dump(app::register_configurations(o, config, name, base_dir));
        },
        py::arg("config_json"), py::arg("name"), py::arg("base_dir"), py::arg("out"), py::arg("quiet"),
        py::arg("report"), "bcid register with \"configurations\": the joint summary.json's text");
    m.def(
        "evaluate",
        [](const std::string& truth, const std::string& registered, const std::string& out,
           double force_threshold, double match_distance, double spread_radius, double near_fraction,
           const std::optional<std::string>& data, const std::string& data_length_unit,
           double data_tolerance, bool quiet) {
            app::EvaluateOptions o;
            o.truth = truth;
            o.registered = registered;
            o.out = out;
            o.force_threshold = force_threshold;
            o.match_distance = match_distance;
            o.spread_radius = spread_radius;
            o.near_fraction = near_fraction;
            o.data = data;
            o.data_length_unit = data_length_unit;
            o.data_tolerance = data_tolerance;
            o.quiet = quiet;
            py::gil_scoped_release release;
            app::evaluate_or_throw(o);
        },
        py::arg("truth"), py::arg("registered"), py::arg("out"), py::arg("force_threshold"),
        py::arg("match_distance"), py::arg("spread_radius"), py::arg("near_fraction"), py::arg("data"),
        py::arg("data_length_unit"), py::arg("data_tolerance"), py::arg("quiet"));
}

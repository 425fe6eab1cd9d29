// bcid predict: a new configuration from identified boundary conditions (README, Prediction):
// the estimated rest shape of bcid register's absolute loads, held on the identified held
// support, under a new gravity.
#include "commands/commands.hpp"
#include "commands/common.hpp"
#include "commands/output_folder.hpp"
#include "commands/outputs.hpp"

#include <bcid/core/error.hpp>
#include <bcid/mesh/io/read_arrays.hpp>

#include <fmt/format.h>

namespace bcid::app {

namespace fs = std::filesystem;

int run_predict(const PredictOptions& options) {
    const auto start = Clock::now();
    OutputFolder out(options.out, {"deformed.vtu", "surface.stl", "surface.vtu", "summary.json"});
    const fs::path rest_path = fs::path(options.identified) / "rest.vtu";
    out.protect(rest_path);
    try {
        if (options.gravity.size() != 3) fail("--gravity takes three numbers");
        const nlohmann::json identified = read_json_file((fs::path(options.identified) / "summary.json").string());
        if (identified.value("loads", std::string()) != "absolute")
            fail("{}: not a run of bcid register with loads: absolute (no rest shape): a prediction needs the rest shape "
                 "and the held support that several configurations give",
                 options.identified);
        if (!identified.value("converged", false))
            fail("{}: the absolute loads did not converge: nothing to predict from", options.identified);
        const mesh::io::MeshWithArrays rest = mesh::io::read_arrays(rest_path);
        const MatX& held_flag = mesh::io::point_array(rest, "held", 1);
        std::vector<Index> held;
        for (Index v = 0; v < held_flag.rows(); ++v)
            if (held_flag(v, 0) > 0.5) held.push_back(v);
        if (held.size() < 3)
            fail("{}: {} held nodes: the identified boundary conditions hold nothing a prediction can keep", rest_path.string(),
                 held.size());
        const JsonReader summary(identified, options.identified + "/summary.json");
        const JsonReader m = summary.object("material");
        ParsedScene parsed;
        parsed.mesh_path = rest_path;
        parsed.scene_path = options.identified;
        auto& s = parsed.scene;
        s.mesh = rest.mesh;
        s.mesh_source = rest_path.string();
        s.material.young_modulus = m.number("young_modulus_Pa");
        s.material.poisson_ratio = m.number("poisson_ratio");
        s.material.density = m.number("density_kg_m3");
        s.material.law = fem::parse_material_law(m.string("law", "corotational"), options.identified + ": material");
        s.gravity = Vec3(options.gravity[0], options.gravity[1], options.gravity[2]);
        if (!s.gravity.allFinite()) fail("--gravity: the values must be finite");
        s.fixed.push_back(simulation::NodeIdSelector{held});
        const Logger logger = make_stderr_logger(options.quiet);
        out.begin();
        logger.info("{}: rest shape of {} nodes, {} held, gravity [{} {} {}] m/s^2", options.identified, s.mesh.num_nodes(),
                    held.size(), s.gravity.x(), s.gravity.y(), s.gravity.z());
        const simulation::SimulationResult r = simulation::run_simulation(s, logger);
        nlohmann::json j = write_simulation_outputs(out, parsed, r, seconds_since(start));
        if (!r.solve.converged) {
            print_error(fmt::format("the prediction did not converge: {}", r.solve.message));
            return kExitNotConverged;
        }
        logger.info("wrote {}/deformed.vtu, surface.stl, surface.vtu, summary.json", out.dir().string());
        return kExitOk;
    } catch (const std::exception& e) {
        out.clear_after_failure();
        return exit_after_error(e);
    }
}

}  // namespace bcid::app

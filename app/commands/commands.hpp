// The bcid subcommands: each reads its inputs, calls the library, writes its outputs and returns
// an exit code (see ExitCode in common.hpp).
#pragma once

#include "config/parse_registration.hpp"

#include <array>
#include <optional>
#include <string>

namespace bcid::app {

/// Options of `bcid info MESH`.
struct InfoOptions {
    std::string mesh;
    std::string length_unit = "m";
    bool json = false;
};
int run_info(const InfoOptions& options);

/// Options of `bcid mesh beam`.
struct BeamOptions {
    std::array<int, 3> nodes{6, 6, 30};
    std::array<double, 3> size{0.01, 0.01, 0.06};
    std::string length_unit = "m";  ///< unit of --size
    std::string output;
    double msh_version = 4.1;
    bool binary = false;
};
int run_mesh_beam(const BeamOptions& options);

/// Options of `bcid simulate SCENE.json`.
struct SimulateOptions {
    std::string scene;
    std::string out;
    std::optional<std::string> length_unit;  ///< overrides the scene's length_unit
    bool quiet = false;
};
int run_simulate(const SimulateOptions& options);

/// Options of `bcid register [CONFIG.json]`.
struct RegisterOptions {
    RegisterFlags flags;
    std::string out;
    bool quiet = false;
    bool report = false;  ///< also report.html in the output folder
};
int run_register(const RegisterOptions& options);

/// Options of `bcid evaluate --truth TRUTH.vtu --registered REGISTERED.vtu --out DIR`.
struct EvaluateOptions {
    std::string truth;              ///< deformed.vtu of bcid simulate (or any mesh with the arrays)
    std::string registered;         ///< registered.vtu of bcid register, same nodes
    std::string out;                ///< output directory
    double force_threshold = 0.05;  ///< significant: >= this fraction of the field's largest force
    double match_distance = 0.002;  ///< m: a significant node counts as found within this distance
    double spread_radius = 0.002;   ///< m: Gaussian spreading before comparing force directions
    double near_fraction = 0.05;    ///< near a true constraint node: this fraction of the size
    std::optional<std::string> data;     ///< a partial target: only true nodes under it count
    std::string data_length_unit = "m";  ///< unit of `data`
    double data_tolerance = 0.02;   ///< under the data: within this fraction of the size
    bool quiet = false;
    bool report = false;            ///< also report.html (registration and evaluation) in `out`
};
int run_evaluate(const EvaluateOptions& options);
/// The same, for the Python API: throws the error instead of printing it (the folder cleared).
void evaluate_or_throw(const EvaluateOptions& options);

/// Options of `bcid report DIR -o report.html`.
struct ReportOptions {
    std::string dir;                        ///< a registration's output folder
    std::string output;                     ///< the HTML file
    std::optional<std::string> evaluation;  ///< an evaluation's output folder (metrics.json)
    bool quiet = false;
};
int run_report(const ReportOptions& options);

}  // namespace bcid::app

// The bcid subcommands: each reads its inputs, calls the library, writes its outputs and returns
// an exit code (see ExitCode in common.hpp).
#pragma once

#include "config/parse_registration.hpp"

#include <array>
#include <optional>
#include <string>
#include <vector>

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

/// Options of `bcid predict --identified DIR --gravity GX GY GZ --out OUT`.
struct PredictOptions {
    std::string identified;       ///< an output folder of bcid register with loads: absolute
    std::vector<double> gravity;  ///< the new configuration's gravity (m/s^2)
    std::string out;
    bool quiet = false;
};
int run_predict(const PredictOptions& options);

/// Options of `bcid export DIR --format F -o FILE`.
struct ExportOptions {
    std::string dir;                     ///< a registration's output folder
    std::string format = "scene";        ///< scene, sofa, febio or csv
    std::string output;                  ///< the file written
    std::optional<std::string> summary;  ///< a summary.json to write
    bool quiet = false;
};
int run_export(const ExportOptions& options);

/// Options of `bcid report DIR -o report.html`.
struct ReportOptions {
    std::string dir;                        ///< a registration's output folder
    std::string output;                     ///< the HTML file
    std::optional<std::string> evaluation;  ///< an evaluation's output folder (metrics.json)
    bool quiet = false;
};
int run_report(const ReportOptions& options);

/// Size and quality options of `bcid mesh image` and `bcid mesh surface` (lengths in
/// `length_unit`; 0 = chosen by the mesher, see imaging::MeshingOptions).
struct MeshSizeOptions {
    double cell_size = 0.0;
    double facet_size = 0.0;
    double facet_distance = 0.0;
    double facet_angle = 25.0;       ///< degrees
    double radius_edge_ratio = 3.0;
    long target_elements = 0;
    bool no_optimise = false;
    std::string length_unit = "m";  ///< unit of the lengths above
};

/// Options of `bcid surface LABELS --label L -o SURFACE`.
struct SurfaceFromLabelsOptions {
    std::string labels;
    int label = 1;
    std::string output;
    int smoothing_iterations = 20;
    double pass_band = 0.05;
    long target_triangles = 0;
    std::string output_unit = "m";  ///< unit of the written coordinates (mm overlays in 3D Slicer)
    std::optional<std::string> summary;  ///< a summary.json to write
    bool quiet = false;
};
int run_surface(const SurfaceFromLabelsOptions& options);

/// Options of `bcid mesh image LABELS --label L -o MESH` and `bcid mesh surface SURFACE -o MESH`.
struct MeshFromInputOptions {
    std::string input;
    int label = 1;                        ///< mesh image only
    std::string input_length_unit = "m";  ///< mesh surface only: unit of the surface
    std::string output;
    MeshSizeOptions size;
    std::optional<std::string> summary;
    bool quiet = false;
};
int run_mesh_image(const MeshFromInputOptions& options);
int run_mesh_surface(const MeshFromInputOptions& options);

/// Options of `bcid voxelize MESH --like IMAGE -o LABELS`.
struct VoxelizeOptions {
    std::string mesh;
    std::string like;
    std::string output;
    double value = 1.0;
    std::string length_unit = "m";  ///< of the mesh
    std::optional<std::string> summary;
    bool quiet = false;
};
int run_voxelize(const VoxelizeOptions& options);

/// Options of `bcid warp --source-mesh S --registered R --image IMG --reference REF -o OUT`.
struct WarpCommandOptions {
    std::string source_mesh;
    std::string registered;
    std::string image;
    std::string reference;
    std::string output;
    bool labels = false;            ///< nearest-neighbour sampling, 16-bit labels written
    double outside = 0.0;           ///< value where the pulled-back point leaves the image
    std::string length_unit = "m";  ///< of the source mesh (registered.vtu is in m)
    std::string registered_length_unit = "m";  ///< of the registered mesh
    std::optional<std::string> summary;
    bool quiet = false;
};
int run_warp(const WarpCommandOptions& options);

/// Options of `bcid dice A B [--label L]`.
struct DiceOptions {
    std::string a;
    std::string b;
    std::optional<int> label;
    bool json = false;  ///< the figures as JSON on stdout
    std::optional<std::string> summary;
};
int run_dice(const DiceOptions& options);

}  // namespace bcid::app

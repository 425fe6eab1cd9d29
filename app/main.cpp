// bcid command-line tool: subcommand dispatch only.
#include "commands/commands.hpp"
#include "commands/common.hpp"

#include <bcid/config.hpp>
#include <bcid/core/build_info.hpp>

#include <CLI/CLI.hpp>
#include <tbb/global_control.h>

#include <memory>

int main(int argc, char** argv) {
    using namespace bcid::app;
    CLI::App app{"bcid: model-based identification of anatomical boundary conditions"};
    app.set_version_flag("--version", [] {
        std::string text = bcid::build_info_text();
        if (!text.empty() && text.back() == '\n') text.pop_back();  // CLI11 adds its own
        return text;
    }, "Version, back-ends and the licence of this build");
    app.require_subcommand(1);
    app.fallthrough();  // --threads may follow the subcommand
    int threads = 0;
    app.add_option("--threads", threads,
                   "Threads of the parallel loops (default: all cores; outputs are bit-identical "
                   "for any count)")
        ->check(CLI::Range(1, 1024));
    std::string progress = "text";
    app.add_option("--progress", progress,
                   "Progress on stderr: text (elapsed time, level, message) or json (one JSON "
                   "object per line: messages, and each Newton iteration with its cap)")
        ->check(CLI::IsMember({"text", "json"}));
    const auto units = CLI::IsMember({"m", "cm", "mm"});

    InfoOptions info;
    auto* info_cmd = app.add_subcommand("info", "Statistics of a tetrahedral mesh");
    info_cmd->add_option("mesh", info.mesh, "Mesh file (.msh, .vtk, .vtu)")->required();
    info_cmd->add_option("--length-unit", info.length_unit, "Unit of the mesh coordinates")->check(units);
    info_cmd->add_flag("--json", info.json, "Print JSON instead of text");

    BeamOptions beam;
    auto* mesh_cmd = app.add_subcommand("mesh", "Generate meshes");
    mesh_cmd->require_subcommand(1);
    auto* beam_cmd = mesh_cmd->add_subcommand("beam", "Structured beam of hexahedra split into 6 tets");
    beam_cmd->add_option("--nodes", beam.nodes, "Nodes along x, y, z")->capture_default_str();
    beam_cmd->add_option("--size", beam.size, "Extent along x, y, z (in --length-unit)")->capture_default_str();
    beam_cmd->add_option("--length-unit", beam.length_unit, "Unit of --size")->check(units);
    beam_cmd->add_option("-o,--output", beam.output, "Output mesh (.vtu, .vtk, .msh)")->required();
    beam_cmd->add_option("--msh-version", beam.msh_version, "Version of a .msh output (1, 2.2, 4.1)");
    beam_cmd->add_flag("--binary", beam.binary, "Binary .msh output");

    SimulateOptions simulate;
    auto* sim_cmd = app.add_subcommand("simulate", "Direct simulation of a scene to static equilibrium");
    sim_cmd->add_option("scene", simulate.scene, "Scene JSON file")->required();
    sim_cmd->add_option("--out", simulate.out, "Output directory")->required();
    sim_cmd->add_option("--length-unit", simulate.length_unit, "Override the scene's length_unit")->check(units);
    sim_cmd->add_flag("-q,--quiet", simulate.quiet, "No progress on stderr");

    RegisterOptions reg;
    RegisterFlags& rf = reg.flags;
    auto* reg_cmd = app.add_subcommand("register", "Register a tet mesh onto a target surface and identify its boundary conditions");
    reg_cmd->add_option("config", rf.config, "Registration JSON file (flags override it)");
    reg_cmd->add_option("--out", reg.out, "Output directory")->required();
    reg_cmd->add_option("--source", rf.source, "Source tetrahedral mesh");
    reg_cmd->add_option("--target", rf.target, "Target surface");
    reg_cmd->add_option("--length-unit", rf.length_unit, "Unit of both files")->check(units);
    reg_cmd->add_option("--source-length-unit", rf.source_length_unit, "Unit of the source")->check(units);
    reg_cmd->add_option("--target-length-unit", rf.target_length_unit, "Unit of the target")->check(units);
    reg_cmd->add_option("--young-modulus", rf.young_modulus, "E (Pa)");
    reg_cmd->add_option("--law", rf.law, "Material law: corotational (default), stvk or neo_hookean");
    reg_cmd->add_option("--identification", rf.identification, "exact (default) or regularised")
        ->check(CLI::IsMember({"exact", "regularised"}));
    reg_cmd->add_option("--noise-level", rf.noise_level, "Target noise (m) for regularised; default: estimated");
    reg_cmd->add_option("--noise-selection", rf.noise_selection,
                        "discrepancy (default: the noise level is the tolerance) or plateau (a sweep of tolerances "
                        "from it; the start of the forces' plateau)")
        ->check(CLI::IsMember({"discrepancy", "plateau"}));
    reg_cmd->add_option("--prior-exponent", rf.prior_exponent,
                        "p of regularised's force prior sum |f|^p, in (0, 1]; default 1 (group L1)");
    reg_cmd->add_option("--hold-unmoved", rf.hold_unmoved,
                        "Hold the source's surface nodes that lie within this distance (m) of the target (did not move)");
    reg_cmd->add_option("--poisson-ratio", rf.poisson_ratio, "nu");
    reg_cmd->add_option("--density", rf.density, "rho (kg/m^3)");
    reg_cmd->add_option("--gravity", rf.gravity, "Gravity GX GY GZ (m/s^2) of the target's configuration")->expected(3);
    reg_cmd->add_option("--gravity-source", rf.gravity_source,
                        "Gravity of the source's configuration (a loaded source: the forces identified are the change of loads)")
        ->expected(3);
    reg_cmd->add_option("--method", rf.method, "constraint (default) or penalty")->check(CLI::IsMember({"constraint", "penalty"}));
    reg_cmd->add_option("--penalty-stiffness", rf.penalty_stiffness, "Penalty stiffness per row (N/m)");
    reg_cmd->add_option("--constraint", rf.constraint, "bilateral (default) or unilateral")->check(CLI::IsMember({"bilateral", "unilateral"}));
    reg_cmd->add_option("--surface", rf.surface, "pn (default) or flat")->check(CLI::IsMember({"pn", "flat"}));
    reg_cmd->add_option("--sharp-rule", rf.sharp_rule, "face_normals (default), vertex_normal or hold")
        ->check(CLI::IsMember({"face_normals", "vertex_normal", "hold"}));
    reg_cmd->add_option("--sharp-angle", rf.sharp_angle_deg, "Sharp-feature angle (degrees, default 45)");
    reg_cmd->add_option("--control-stride", rf.control_stride, "Use every n-th target vertex");
    reg_cmd->add_option("--compliance", rf.compliance, "Compliance of each row (m/N, default 0)");
    reg_cmd->add_option("--max-iterations", rf.max_iterations, "Newton iteration cap");
    reg_cmd->add_flag("--align", rf.align, "Rigid ICP pre-alignment of the target");
    reg_cmd->add_flag("-q,--quiet", reg.quiet, "No progress on stderr");
    reg_cmd->add_flag("--report", reg.report, "Also report.html: the registration in one HTML file that opens offline");

    EvaluateOptions evaluate;
    auto* eval_cmd = app.add_subcommand("evaluate", "Compare a registration with the truth: metrics.json and figures");
    eval_cmd->add_option("--truth", evaluate.truth, "Truth mesh with point arrays (deformed.vtu of bcid simulate)")->required();
    eval_cmd->add_option("--registered", evaluate.registered, "Registered mesh with the same nodes (registered.vtu of bcid register)")->required();
    eval_cmd->add_option("--out", evaluate.out, "Output directory")->required();
    eval_cmd->add_option("--force-threshold", evaluate.force_threshold, "Significant nodal force: fraction of the largest of its field")
        ->capture_default_str()->check(CLI::Range(0.0, 1.0));
    eval_cmd->add_option("--match-distance", evaluate.match_distance, "Distance (m) within which a significant node counts as found")
        ->capture_default_str()->check(CLI::NonNegativeNumber);
    eval_cmd->add_option("--spread-radius", evaluate.spread_radius, "Radius (m) of the force spreading before comparing directions")
        ->capture_default_str()->check(CLI::NonNegativeNumber);
    eval_cmd->add_option("--near-fraction", evaluate.near_fraction, "Near a true constraint node: within this fraction of the organ's size")
        ->capture_default_str()->check(CLI::NonNegativeNumber);
    eval_cmd->add_option("--data", evaluate.data, "Target data (surface or point cloud): only true constraint nodes under it count");
    eval_cmd->add_option("--data-length-unit", evaluate.data_length_unit, "Unit of --data")->capture_default_str()->check(units);
    eval_cmd->add_option("--data-tolerance", evaluate.data_tolerance, "Under the data: within this fraction of the organ's size")
        ->capture_default_str()->check(CLI::NonNegativeNumber);
    eval_cmd->add_flag("-q,--quiet", evaluate.quiet, "No progress on stderr");
    eval_cmd->add_flag("--report", evaluate.report, "Also report.html: the registration and this evaluation in one HTML file");

    // The image path (src/bcid/imaging; README, The image path).
    auto add_sizes = [&](CLI::App* cmd, MeshSizeOptions& s) {
        cmd->add_option("--cell-size", s.cell_size, "Largest tet circumradius (in --length-unit; 0: chosen)");
        cmd->add_option("--facet-size", s.facet_size, "Largest boundary facet size (0: the cell size)");
        cmd->add_option("--facet-distance", s.facet_distance, "Largest facet distance to the surface (0: chosen)");
        cmd->add_option("--facet-angle", s.facet_angle, "Smallest boundary facet angle (degrees)")->capture_default_str();
        cmd->add_option("--radius-edge-ratio", s.radius_edge_ratio, "Largest tet circumradius over shortest edge")
            ->capture_default_str();
        cmd->add_option("--target-elements", s.target_elements, "About this many tetrahedra (sizes scaled to reach it)");
        cmd->add_flag("--no-optimise", s.no_optimise, "Skip the sliver perturbation and exudation");
        cmd->add_option("--length-unit", s.length_unit, "Unit of the size options")->capture_default_str()->check(units);
    };
    SurfaceFromLabelsOptions surface;
    auto* surface_cmd = app.add_subcommand("surface", "A label's boundary in a label image as a closed, smooth surface");
    surface_cmd->add_option("labels", surface.labels, "Label image (.nii, .nii.gz, .nrrd, .mha, .mhd)")->required();
    surface_cmd->add_option("--label", surface.label, "The label's value")->required();
    surface_cmd->add_option("-o,--output", surface.output, "Output surface (.stl, .vtu, .vtp, .ply, .obj)")->required();
    surface_cmd->add_option("--smoothing-iterations", surface.smoothing_iterations, "Windowed-sinc iterations")
        ->capture_default_str();
    surface_cmd->add_option("--pass-band", surface.pass_band, "Windowed-sinc pass band (0, 2)")->capture_default_str();
    surface_cmd->add_option("--target-triangles", surface.target_triangles, "Decimate to about this many triangles");
    surface_cmd->add_option("--output-unit", surface.output_unit, "Unit of the written coordinates (mm for 3D Slicer)")
        ->capture_default_str()->check(units);
    surface_cmd->add_option("--summary", surface.summary, "Also write this summary JSON");
    surface_cmd->add_flag("-q,--quiet", surface.quiet, "No progress on stderr");

    MeshFromInputOptions mesh_image;
    auto* mesh_image_cmd = mesh_cmd->add_subcommand("image", "Tetrahedral mesh of a label in a label image (CGAL Mesh_3)");
    mesh_image_cmd->add_option("labels", mesh_image.input, "Label image (.nii, .nii.gz, .nrrd, .mha, .mhd)")->required();
    mesh_image_cmd->add_option("--label", mesh_image.label, "The label's value")->required();
    mesh_image_cmd->add_option("-o,--output", mesh_image.output, "Output mesh (.vtu, .vtk, .msh)")->required();
    add_sizes(mesh_image_cmd, mesh_image.size);
    mesh_image_cmd->add_option("--summary", mesh_image.summary, "Also write this summary JSON");
    mesh_image_cmd->add_flag("-q,--quiet", mesh_image.quiet, "No progress on stderr");

    MeshFromInputOptions mesh_surface;
    auto* mesh_surface_cmd = mesh_cmd->add_subcommand("surface", "Tetrahedral mesh of the inside of a closed surface (CGAL Mesh_3)");
    mesh_surface_cmd->add_option("surface", mesh_surface.input, "Closed surface (.stl, .obj, .ply, .vtp, .vtu, .vtk)")->required();
    mesh_surface_cmd->add_option("--surface-length-unit", mesh_surface.input_length_unit, "Unit of the surface")
        ->capture_default_str()->check(units);
    mesh_surface_cmd->add_option("-o,--output", mesh_surface.output, "Output mesh (.vtu, .vtk, .msh)")->required();
    add_sizes(mesh_surface_cmd, mesh_surface.size);
    mesh_surface_cmd->add_option("--summary", mesh_surface.summary, "Also write this summary JSON");
    mesh_surface_cmd->add_flag("-q,--quiet", mesh_surface.quiet, "No progress on stderr");

    VoxelizeOptions voxelize;
    auto* voxelize_cmd = app.add_subcommand("voxelize", "Rasterise a tetrahedral mesh onto an image's grid");
    voxelize_cmd->add_option("mesh", voxelize.mesh, "Tetrahedral mesh (.vtu, .vtk, .msh)")->required();
    voxelize_cmd->add_option("--like", voxelize.like, "Image whose grid the labels take")->required();
    voxelize_cmd->add_option("-o,--output", voxelize.output, "Output label image")->required();
    voxelize_cmd->add_option("--value", voxelize.value, "Label of voxels inside the mesh")->capture_default_str();
    voxelize_cmd->add_option("--length-unit", voxelize.length_unit, "Unit of the mesh")->capture_default_str()->check(units);
    voxelize_cmd->add_option("--summary", voxelize.summary, "Also write this summary JSON");
    voxelize_cmd->add_flag("-q,--quiet", voxelize.quiet, "No progress on stderr");

    WarpCommandOptions warp;
    auto* warp_cmd = app.add_subcommand("warp", "Resample an image through the deformation of a registration");
    warp_cmd->add_option("--source-mesh", warp.source_mesh, "The registration's source mesh")->required();
    warp_cmd->add_option("--registered", warp.registered, "registered.vtu of bcid register")->required();
    warp_cmd->add_option("--image", warp.image, "Image on the source side")->required();
    warp_cmd->add_option("--reference", warp.reference, "Image whose grid the output takes (the target side)")->required();
    warp_cmd->add_option("-o,--output", warp.output, "Output image")->required();
    warp_cmd->add_flag("--labels", warp.labels, "A label image: nearest-neighbour sampling, integer labels written");
    warp_cmd->add_option("--outside", warp.outside, "Value where the pulled-back point leaves the image")->capture_default_str();
    warp_cmd->add_option("--length-unit", warp.length_unit, "Unit of the source mesh")->capture_default_str()->check(units);
    warp_cmd->add_option("--registered-length-unit", warp.registered_length_unit,
                         "Unit of the registered mesh (bcid register writes metres)")
        ->capture_default_str()
        ->check(units);
    warp_cmd->add_option("--summary", warp.summary, "Also write this summary JSON");
    warp_cmd->add_flag("-q,--quiet", warp.quiet, "No progress on stderr");

    DiceOptions dice;
    auto* dice_cmd = app.add_subcommand("dice", "Dice overlap of two label images on the same grid");
    dice_cmd->add_option("a", dice.a, "Label image A")->required();
    dice_cmd->add_option("b", dice.b, "Label image B")->required();
    dice_cmd->add_option("--label", dice.label, "Count this label only (default: every non-zero voxel)");
    dice_cmd->add_flag("--json", dice.json, "The figures as JSON on stdout");
    dice_cmd->add_option("--summary", dice.summary, "Also write the figures as a summary JSON");

    ReportOptions report;
    auto* report_cmd = app.add_subcommand("report", "One self-contained HTML file of a registration (and its evaluation)");
    report_cmd->add_option("dir", report.dir, "The registration's output folder (registered.vtu, summary.json, ...)")->required();
    report_cmd->add_option("-o,--output", report.output, "The HTML file")->required();
    report_cmd->add_option("--evaluation", report.evaluation, "An evaluation's output folder (metrics.json): adds the truth's figures");
    report_cmd->add_flag("-q,--quiet", report.quiet, "No progress on stderr");

    PredictOptions predict;
    auto* predict_cmd = app.add_subcommand("predict", "Simulate a new configuration from identified boundary conditions (a run of register with loads: absolute)");
    predict_cmd->add_option("--identified", predict.identified, "Output folder of bcid register with loads: absolute (rest.vtu, summary.json)")->required();
    predict_cmd->add_option("--gravity", predict.gravity, "Gravity GX GY GZ (m/s^2) of the new configuration")->expected(3)->required();
    predict_cmd->add_option("--out", predict.out, "Output directory")->required();
    predict_cmd->add_flag("-q,--quiet", predict.quiet, "No progress on stderr");

    ExportOptions export_options;
    auto* export_cmd = app.add_subcommand("export", "A registration's identified boundary conditions as a bcid scene, SOFA scene, FEBio model or CSV");
    export_cmd->add_option("dir", export_options.dir, "The registration's output folder (registered.vtu, summary.json, boundary_conditions.json)")->required();
    export_cmd->add_option("--format", export_options.format, "scene (for bcid simulate; the mesh is written beside as NAME.mesh.vtu), sofa, febio (febio_spec 4.0) or csv")
        ->check(CLI::IsMember({"scene", "sofa", "febio", "csv"}));
    export_cmd->add_option("-o,--output", export_options.output, "The file to write")->required();
    export_cmd->add_option("--summary", export_options.summary, "Also write a summary JSON here");
    export_cmd->add_flag("-q,--quiet", export_options.quiet, "No progress on stderr");

    set_command_line(argc, argv);
    set_progress_format(ProgressFormat::Text);  // starts the elapsed-time clock
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
        print_error(fmt::format("{} (bcid --help lists the commands and options)", e.what()));
        return kExitError;  // bad arguments are bad input: exit 1, like every other
    }
    set_progress_format(progress == "json" ? ProgressFormat::Json : ProgressFormat::Text);
    std::unique_ptr<tbb::global_control> thread_limit;
    if (threads > 0)
        thread_limit = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
    if (reg_cmd->parsed()) return run_register(reg);
    if (info_cmd->parsed()) return run_info(info);
    if (beam_cmd->parsed()) return run_mesh_beam(beam);
    if (sim_cmd->parsed()) return run_simulate(simulate);
    if (eval_cmd->parsed()) return run_evaluate(evaluate);
    if (report_cmd->parsed()) return run_report(report);
    if (export_cmd->parsed()) return run_export(export_options);
    if (predict_cmd->parsed()) return run_predict(predict);
    if (surface_cmd->parsed()) return run_surface(surface);
    if (mesh_image_cmd->parsed()) return run_mesh_image(mesh_image);
    if (mesh_surface_cmd->parsed()) return run_mesh_surface(mesh_surface);
    if (voxelize_cmd->parsed()) return run_voxelize(voxelize);
    if (warp_cmd->parsed()) return run_warp(warp);
    if (dice_cmd->parsed()) return run_dice(dice);
    return 1;
}

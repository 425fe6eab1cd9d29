// The image path: bcid surface, bcid mesh image, bcid mesh surface, bcid voxelize, bcid warp and
// bcid dice (docs in the README, The image path; library in src/bcid/imaging).
#include "commands/commands.hpp"
#include "commands/common.hpp"

#include <bcid/config.hpp>
#include <bcid/core/atomic_file.hpp>
#include <bcid/core/error.hpp>
#include <bcid/core/units.hpp>

#if BCID_WITH_IMAGING
#include <bcid/imaging/dice.hpp>
#include <bcid/imaging/image_io.hpp>
#include <bcid/imaging/mesh_from_labels.hpp>
#include <bcid/imaging/surface_from_labels.hpp>
#include <bcid/imaging/voxelize.hpp>
#include <bcid/imaging/warp_image.hpp>
#include <bcid/mesh/io/read_mesh.hpp>
#include <bcid/mesh/io/read_surface.hpp>
#include <bcid/mesh/io/write_mesh.hpp>
#include <bcid/mesh/io/write_surface.hpp>
#include <bcid/mesh/repair_surface.hpp>
#endif

#include <chrono>
#include <iostream>

namespace bcid::app {

namespace {
// Sizes (m, across) beyond which a surface to mesh is taken to be in another unit than the one
// given: no organ is 3 m or 1 mm across.
constexpr double kLargestOrgan = 3.0;
constexpr double kSmallestOrgan = 1e-3;

// A registered mesh this many times larger or smaller than its source is in another unit.
constexpr double kWarpUnitRatio = 10.0;

// Every file a command will write, checked before it reads or computes anything.
[[maybe_unused]] void check_destinations(const std::string& output, const std::optional<std::string>& summary) {
    check_destination(output);
    if (summary) check_destination(*summary);
}
}  // namespace

namespace {

#if !BCID_WITH_IMAGING
[[noreturn]] void no_imaging(const char* command) {
    fail("bcid {}: this build has no image path (configured with BCID_WITH_IMAGING=OFF; it needs "
         "ITK, Debian libinsighttoolkit5-dev)",
         command);
}
#endif

#if BCID_WITH_IMAGING

nlohmann::json grid_json(const imaging::Image3& image) {
    nlohmann::json direction = nlohmann::json::array();
    for (int r = 0; r < 3; ++r)
        direction.push_back({image.direction(r, 0), image.direction(r, 1), image.direction(r, 2)});
    return {{"size", {image.size[0], image.size[1], image.size[2]}},
            {"spacing_m", {image.spacing.x(), image.spacing.y(), image.spacing.z()}},
            {"origin_m", {image.origin.x(), image.origin.y(), image.origin.z()}},
            {"direction", direction},
            {"frame", "LPS"}};
}

#if BCID_WITH_CGAL
imaging::MeshingOptions meshing_options(const MeshSizeOptions& s) {
    const double unit = metres_per(parse_length_unit(s.length_unit));
    imaging::MeshingOptions o;
    o.cell_size = s.cell_size * unit;
    o.facet_size = s.facet_size * unit;
    o.facet_distance = s.facet_distance * unit;
    o.facet_angle_deg = s.facet_angle;
    o.radius_edge_ratio = s.radius_edge_ratio;
    o.target_elements = s.target_elements;
    o.optimise = !s.no_optimise;
    return o;
}

nlohmann::json meshing_json(const imaging::MeshingReport& r) {
    return {{"nodes", r.nodes},         {"tetrahedra", r.tets},
            {"volume_m3", r.volume},    {"min_dihedral_deg", r.min_dihedral_deg},
            {"cell_size_m", r.cell_size}, {"attempts", r.attempts}};
}
#endif

#endif

}  // namespace

int run_surface(const SurfaceFromLabelsOptions& options) {
    try {
#if BCID_WITH_IMAGING
        const auto start = Clock::now();
        const Logger logger = make_stderr_logger(options.quiet);
        const double out_unit = metres_per(parse_length_unit(options.output_unit));
        check_destinations(options.output, options.summary);
        const imaging::Image3 labels = imaging::read_image(options.labels);
        logger.info("read {}: {} x {} x {} voxels", options.labels, labels.size[0], labels.size[1],
                    labels.size[2]);
        imaging::LabelSurfaceOptions so;
        so.smoothing_iterations = options.smoothing_iterations;
        so.pass_band = options.pass_band;
        so.target_triangles = options.target_triangles;
        imaging::LabelSurfaceReport report;
        mesh::SurfaceMesh surface =
            imaging::surface_from_labels(labels, options.label, so, options.labels, &report);
        surface.positions /= out_unit;
        mesh::io::write_surface(options.output, surface);
        logger.info("wrote {}: {} triangles, {} components, enclosing {:.4g} m^3 (label {}: {} voxels, {:.4g} m^3)",
                    options.output, report.triangles, report.components, report.volume,
                    options.label, report.label_voxels,
                    static_cast<double>(report.label_voxels) * labels.voxel_volume());
        nlohmann::json j = command_summary("surface");
        j["labels"] = options.labels;
        j["label"] = options.label;
        j["grid"] = grid_json(labels);
        j["label_voxels"] = report.label_voxels;
        j["label_volume_m3"] = static_cast<double>(report.label_voxels) * labels.voxel_volume();
        j["surface"] = {{"path", options.output},        {"triangles", report.triangles},
                        {"vertices", report.vertices},   {"components", report.components},
                        {"volume_m3", report.volume},    {"length_unit", options.output_unit}};
        j["options"] = {{"smoothing_iterations", so.smoothing_iterations},
                        {"pass_band", so.pass_band},
                        {"target_triangles", so.target_triangles}};
        finish_summary(j, options.summary, start);
        return kExitOk;
#else
        (void)options;
        no_imaging("surface");
#endif
    } catch (const std::exception& e) {
        return exit_after_error(e);
    }
}

#if BCID_WITH_IMAGING && BCID_WITH_CGAL

namespace {

// bcid mesh image and bcid mesh surface: `mesh` reads the input, records it in the summary and
// meshes it; the rest (the mesh written, its figures logged and recorded) is shared.
template <typename Mesher>
int run_mesher(const char* command, const MeshFromInputOptions& options, Mesher&& mesh) {
    try {
        const auto start = Clock::now();
        const Logger logger = make_stderr_logger(options.quiet);
        check_destinations(options.output, options.summary);
        nlohmann::json j = command_summary(command);
        imaging::MeshingReport report;
        const mesh::TetMesh m = mesh(meshing_options(options.size), logger, j, &report);
        mesh::io::write_mesh(options.output, m);
        logger.info("wrote {}: {} nodes, {} tetrahedra, {:.4g} m^3, smallest dihedral angle {:.3g} deg",
                    options.output, report.nodes, report.tets, report.volume, report.min_dihedral_deg);
        if (report.target_missed) {
            const Index target = options.size.target_elements;
            const std::string message = fmt::format(
                "{} tetrahedra for a target of {} after {} attempts: {}", report.tets, target, report.attempts,
                report.tets > target ? "the surface criteria (facet distance and facet size) keep more; a larger "
                                       "--facet-distance or --facet-size lets the count go lower"
                                     : "the cell size alone gives no more; a smaller --facet-size may");
            logger.warn("{}: {}", options.input, message);
            j["warnings"].push_back(message);
        }
        j["mesh"] = meshing_json(report);
        j["mesh"]["path"] = options.output;
        finish_summary(j, options.summary, start);
        return kExitOk;
    } catch (const std::exception& e) {
        return exit_after_error(e);
    }
}

}  // namespace

int run_mesh_image(const MeshFromInputOptions& options) {
    return run_mesher("mesh image", options, [&](const imaging::MeshingOptions& meshing, const Logger& logger,
                                                 nlohmann::json& j, imaging::MeshingReport* report) {
        const imaging::Image3 labels = imaging::read_image(options.input);
        logger.info("read {}: {} x {} x {} voxels; meshing label {}", options.input, labels.size[0],
                    labels.size[1], labels.size[2], options.label);
        j["labels"] = options.input;
        j["label"] = options.label;
        j["grid"] = grid_json(labels);
        return imaging::mesh_from_labels(labels, options.label, meshing, options.input, report);
    });
}

int run_mesh_surface(const MeshFromInputOptions& options) {
    return run_mesher("mesh surface", options, [&](const imaging::MeshingOptions& meshing, const Logger& logger,
                                                   nlohmann::json& j, imaging::MeshingReport* report) {
        const mesh::SurfaceMesh read =
            mesh::io::read_surface(options.input, parse_length_unit(options.input_length_unit));
        const mesh::SurfaceRepair repaired = mesh::repair_surface(read);
        if (!repaired.report.closed)
            fail("{}: the surface is not closed ({}); bcid mesh surface needs a closed surface",
                 options.input, mesh::describe(repaired.report));
        logger.info("read {}: {} triangles", options.input, repaired.surface.num_faces());
        // A surface in millimetres read as metres is an organ of 100 m: meshed without a word, it
        // was caught only by bcid register's size check much later.
        const double across = bounding_box_diagonal(repaired.surface.positions);
        if (across > kLargestOrgan || across < kSmallestOrgan) {
            const std::string message = fmt::format(
                "the surface is {:.3g} m across, read in {}; if its unit is another, give --surface-length-unit", across,
                options.input_length_unit);
            logger.warn("{}: {}", options.input, message);
            j["warnings"].push_back(message);
        }
        j["surface"] = options.input;
        j["surface_volume_m3"] = mesh::enclosed_volume(repaired.surface);
        return imaging::mesh_from_surface(repaired.surface, meshing, options.input, report);
    });
}

#else

namespace {

// A build without the mesher: the command is refused as every bad input is.
int no_mesher(const char* command) {
    try {
#if BCID_WITH_IMAGING
        fail("bcid {}: this build has no tetrahedral mesher (configured with BCID_WITH_CGAL=OFF; "
             "CGAL, Debian libcgal-dev, GPL)",
             command);
#else
        no_imaging(command);
#endif
    } catch (const std::exception& e) {
        return exit_after_error(e);
    }
}

}  // namespace

int run_mesh_image(const MeshFromInputOptions&) { return no_mesher("mesh image"); }
int run_mesh_surface(const MeshFromInputOptions&) { return no_mesher("mesh surface"); }

#endif

int run_voxelize(const VoxelizeOptions& options) {
    try {
#if BCID_WITH_IMAGING
        const auto start = Clock::now();
        const Logger logger = make_stderr_logger(options.quiet);
        check_destinations(options.output, options.summary);
        const mesh::TetMesh m = mesh::io::read_mesh(options.mesh, parse_length_unit(options.length_unit));
        const imaging::Image3 like = imaging::read_image(options.like);
        const imaging::Image3 labels = imaging::voxelize(
            m.rest_positions, m.tets, like, static_cast<float>(options.value),
            fmt::format("{} on the grid of {}", options.mesh, options.like));
        Index inside = 0;
        for (const float v : labels.values) inside += v != 0.0f;
        imaging::write_image(options.output, labels, imaging::PixelKind::Label);
        logger.info("wrote {}: {} voxels of {} labelled {:g} ({:.4g} m^3)", options.output, inside,
                    labels.num_voxels(), options.value,
                    static_cast<double>(inside) * labels.voxel_volume());
        nlohmann::json j = command_summary("voxelize");
        j["mesh"] = options.mesh;
        j["like"] = options.like;
        j["output"] = options.output;
        j["grid"] = grid_json(labels);
        j["value"] = options.value;
        j["labelled_voxels"] = inside;
        j["labelled_volume_m3"] = static_cast<double>(inside) * labels.voxel_volume();
        finish_summary(j, options.summary, start);
        return kExitOk;
#else
        (void)options;
        no_imaging("voxelize");
#endif
    } catch (const std::exception& e) {
        return exit_after_error(e);
    }
}

int run_warp(const WarpCommandOptions& options) {
    try {
#if BCID_WITH_IMAGING
        const auto start = Clock::now();
        const Logger logger = make_stderr_logger(options.quiet);
        check_destinations(options.output, options.summary);
        const mesh::TetMesh source =
            mesh::io::read_mesh(options.source_mesh, parse_length_unit(options.length_unit));
        const mesh::TetMesh registered =
            mesh::io::read_mesh(options.registered, parse_length_unit(options.registered_length_unit));
        if (registered.num_nodes() != source.num_nodes() || registered.tets != source.tets)
            fail("{} and {}: not the same mesh ({} and {} nodes, {} and {} tetrahedra); the "
                 "registered mesh is bcid register's registered.vtu of this source",
                 options.source_mesh, options.registered, source.num_nodes(),
                 registered.num_nodes(), source.num_tets(), registered.num_tets());
        // An organ does not change its size by a factor of ten in a registration: two meshes of
        // such sizes are in different length units (the registered mesh read as metres when it
        // was written in millimetres moved every voxel out of the mesh).
        const double ratio =
            bounding_box_diagonal(registered.rest_positions) / bounding_box_diagonal(source.rest_positions);
        if (!(ratio < kWarpUnitRatio && ratio > 1.0 / kWarpUnitRatio))
            fail("{} and {}: the registered mesh is {:.3g} times the size of the source: are they in different "
                 "length units? (--length-unit for the source, --registered-length-unit for the registered mesh)",
                 options.source_mesh, options.registered, ratio);
        const imaging::Image3 image = imaging::read_image(options.image);
        const imaging::Image3 reference = imaging::read_image(options.reference);
        imaging::WarpOptions wo;
        wo.interpolation = options.labels ? imaging::Interpolation::Nearest : imaging::Interpolation::Linear;
        wo.outside = static_cast<float>(options.outside);
        imaging::WarpReport report;
        logger.info("warping {} onto the grid of {} ({} voxels)", options.image, options.reference,
                    reference.num_voxels());
        const imaging::Image3 out =
            imaging::warp_image(source.rest_positions, registered.rest_positions, source.tets,
                                image, reference, wo, options.image, &report);
        imaging::write_image(options.output, out,
                             options.labels ? imaging::PixelKind::Label : imaging::PixelKind::Intensity);
        logger.info("wrote {}: {} voxels inside the registered mesh, {} moved by the extended displacement",
                    options.output, report.inside_voxels, report.outside_voxels);
        nlohmann::json j = command_summary("warp");
        j["source_mesh"] = options.source_mesh;
        j["registered"] = options.registered;
        j["image"] = options.image;
        j["reference"] = options.reference;
        j["output"] = options.output;
        j["interpolation"] = options.labels ? "nearest" : "linear";
        j["grid"] = grid_json(out);
        j["inside_voxels"] = report.inside_voxels;
        j["outside_voxels"] = report.outside_voxels;
        j["outside_extension"] = {{"method", "inverse-distance weighting (power 2)"},
                                  {"neighbours", wo.neighbours}};
        finish_summary(j, options.summary, start);
        return kExitOk;
#else
        (void)options;
        no_imaging("warp");
#endif
    } catch (const std::exception& e) {
        return exit_after_error(e);
    }
}

int run_dice(const DiceOptions& options) {
    try {
#if BCID_WITH_IMAGING
        const auto start = Clock::now();
        if (options.summary) check_destination(*options.summary);
        const imaging::Image3 a = imaging::read_image(options.a);
        const imaging::Image3 b = imaging::read_image(options.b);
        const imaging::DiceResult r = imaging::dice(a, options.a, b, options.b, options.label);
        nlohmann::json j = command_summary("dice");
        j["a"] = options.a;
        j["b"] = options.b;
        j["label"] = options.label ? nlohmann::json(*options.label) : nlohmann::json(nullptr);
        j["dice"] = r.dice;
        j["voxels_a"] = r.a;
        j["voxels_b"] = r.b;
        j["voxels_both"] = r.both;
        if (options.json)
            std::cout << j.dump(2) << '\n';
        else
            std::cout << fmt::format("dice {:.6f} ({} voxels in A, {} in B, {} in both)\n", r.dice, r.a, r.b,
                                     r.both);
        finish_summary(j, options.summary, start);
        return kExitOk;
#else
        (void)options;
        no_imaging("dice");
#endif
    } catch (const std::exception& e) {
        return exit_after_error(e);
    }
}

}  // namespace bcid::app

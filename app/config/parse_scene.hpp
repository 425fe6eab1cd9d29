// Scene JSON (bcid simulate) to plain structs; the schema is in the README and OPTIONS.md.
#pragma once

#include <bcid/core/units.hpp>
#include <bcid/simulation/direct_simulation.hpp>

#include "config/json_reader.hpp"

#include <filesystem>
#include <optional>
#include <string>

namespace bcid::app {

/// A parsed scene: the library's SimulationScene plus where it came from.
struct ParsedScene {
    simulation::SimulationScene scene;
    std::filesystem::path scene_path;
    std::filesystem::path mesh_path;  ///< resolved against the scene file's directory
    LengthUnit length_unit = LengthUnit::Metre;
};

/// Reads the scene file, loads its mesh (scaled to metres) and converts every length in the
/// scene (selectors) by `length_unit`; throws bcid::Error naming the file and key for a missing
/// or malformed file, an unknown key or an invalid value. `unit_override` (from --length-unit)
/// replaces the scene's length_unit when set.
ParsedScene parse_scene(const std::filesystem::path& scene_path,
                        const std::optional<LengthUnit>& unit_override = std::nullopt);

/// The same from a JSON object already read (the Python API's dict): `name` names it in errors,
/// relative paths resolve against `base_dir`; `mesh`, when given, is the scene's mesh in its
/// length_unit (the "mesh" key must then be absent), checked as a file's would be.
ParsedScene parse_scene_json(const nlohmann::json& json, const std::string& name,
                             const std::filesystem::path& base_dir,
                             const std::optional<LengthUnit>& unit_override = std::nullopt,
                             const mesh::TetMesh* mesh = nullptr);

/// Parses the "solver" object shared by scene and registration configs.
void parse_static_options(const JsonReader& reader, solver::StaticOptions& options);

}  // namespace bcid::app

// Registration config (bcid register CONFIG.json, or flags) to plain structs.
#pragma once

#include <bcid/mesh/io/read_target.hpp>
#include <bcid/registration/registration.hpp>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace bcid::app {

/// Command-line values of `bcid register` that override or replace the config file.
struct RegisterFlags {
    std::string config;
    std::string source, target;
    std::optional<std::string> length_unit;         ///< both files
    std::optional<std::string> source_length_unit;  ///< overrides length_unit for the source
    std::optional<std::string> target_length_unit;
    std::optional<double> young_modulus, poisson_ratio, density;
    std::optional<std::string> law;  ///< material law (fem::parse_material_law's names)
    std::optional<std::string> identification;  ///< exact or regularised
    std::optional<double> noise_level;          ///< m
    std::optional<std::string> noise_selection; ///< discrepancy or plateau
    std::optional<double> prior_exponent;       ///< p of the regularised force prior
    std::optional<double> hold_unmoved;         ///< m
    std::optional<std::vector<double>> gravity;
    std::optional<std::vector<double>> gravity_source;
    std::optional<std::string> method, constraint, surface, sharp_rule;
    std::optional<double> sharp_angle_deg, penalty_stiffness, compliance;
    std::optional<Index> control_stride, max_iterations;
    bool align = false;
};

/// A parsed registration: problem, options and where the files came from.
struct ParsedRegistration {
    registration::RegistrationProblem problem;
    registration::RegistrationOptions options;
    std::filesystem::path source_path, target_path;
    std::string source_length_unit = "m", target_length_unit = "m";  ///< of the files
    std::vector<std::string> notes;  ///< warnings about the inputs, for the user
};

/// Reads the config (if given; paths in it are relative to it) and applies the flags; loads the
/// source mesh and the target surface in their length units. Throws bcid::Error naming the file
/// and key on any invalid input, or if a required value is missing from both.
ParsedRegistration parse_registration(const RegisterFlags& flags);

/// Source and target given as data instead of files (the Python API); each in its config's
/// length unit, checked as a file's would be, and named in messages by its name.
struct GivenInputs {
    const mesh::TetMesh* source = nullptr;
    const mesh::io::TargetInput* target = nullptr;
    const char* source_name = "the given source mesh";
    const char* target_name = "the given target";
};

/// The same from a config already read (`config`, may be null: flags only), named `name` in
/// messages, its relative paths resolved against `base_dir`.
ParsedRegistration parse_registration_json(const nlohmann::json* config, const std::string& name,
                                           const std::filesystem::path& base_dir,
                                           const RegisterFlags& flags, const GivenInputs& given = {});

}  // namespace bcid::app

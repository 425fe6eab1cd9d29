// bcid register with several configurations (a config file with "configurations").
#pragma once

#include "commands/commands.hpp"

#include <nlohmann/json.hpp>

namespace bcid::app {

/// True if `options` names a config file that lists "configurations" (read into `config`);
/// throws bcid::Error for a missing or malformed file.
bool has_configurations(const RegisterOptions& options, nlohmann::json& config);

/// The run of such a config: a folder per configuration in --out, rest.vtu with absolute loads,
/// one joint summary.json; returns the exit code.
int run_register_configurations(const RegisterOptions& options, const nlohmann::json& config);

/// The same run as a library call (the Python API's): `config` named `name` (for messages),
/// its relative paths from `base`; options.flags.config is not read. Returns the joint summary
/// (its "converged" false, and "message" where one applies, when a configuration did not
/// converge); throws bcid::Error for bad input, leaving no output behind.
nlohmann::json register_configurations(const RegisterOptions& options, const nlohmann::json& config,
                                       const std::string& name, const std::filesystem::path& base);

}  // namespace bcid::app

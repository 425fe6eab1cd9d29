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

}  // namespace bcid::app

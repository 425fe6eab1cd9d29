// What bcid simulate and bcid register write, for the commands and for the Python API: the
// summaries as JSON and the result files in an output folder.
#pragma once

#include "commands/output_folder.hpp"
#include "config/parse_registration.hpp"
#include "config/parse_scene.hpp"

#include <bcid/registration/registration.hpp>
#include <bcid/simulation/direct_simulation.hpp>

#include <nlohmann/json.hpp>

namespace bcid::app {

/// summary.json of a simulation (without "outputs").
nlohmann::json simulation_summary(const ParsedScene& parsed, const simulation::SimulationResult& r,
                                  double wall_time_s);

/// Writes a finished simulation into `out` (begun) as bcid simulate does: deformed.vtu,
/// surface.stl and surface.vtu when it converged, summary.json last; returns the summary.
nlohmann::json write_simulation_outputs(const OutputFolder& out, const ParsedScene& parsed,
                                        const simulation::SimulationResult& r, double wall_time_s);

/// summary.json of a registration (without "outputs").
nlohmann::json registration_summary(const ParsedRegistration& parsed,
                                    const registration::RegistrationResult& r, double wall_time_s);

/// boundary_conditions.json: the identified regions, the thresholds used and the resultant.
nlohmann::json boundary_conditions_json(const registration::RegistrationResult& r,
                                        const registration::RegistrationOptions& options);

/// Writes a finished registration into `out` (begun) as bcid register does: registered.vtu,
/// control_points.vtu and boundary_conditions.json when it converged, summary.json last;
/// returns the summary.
nlohmann::json write_registration_outputs(const OutputFolder& out, const ParsedRegistration& parsed,
                                          const registration::RegistrationResult& r, double wall_time_s);

}  // namespace bcid::app

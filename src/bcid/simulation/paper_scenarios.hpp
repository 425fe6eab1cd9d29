// The paper's two validation scenes (Peterlik et al. 2014, section 4.1) on the beam of the
// foundation issue, as the examples/ scenes describe them.
#pragma once

#include <bcid/simulation/direct_simulation.hpp>

#include <array>

namespace bcid::simulation {

/// Scenario 1: beam (nodes, default 6 x 6 x 30) of 0.01 x 0.01 x 0.06 m, both end faces fixed,
/// gravity (0, -9.81, 0), E = 5000 Pa, nu = 0.45, rho = 1000 kg/m^3.
SimulationScene paper_scenario_one(const std::array<int, 3>& nodes = {6, 6, 30});

/// Scenario 2: the same beam fixed at z = 0 only, on the plane y = -0.001, with a rigid cube of
/// side 0.008 m and 0.006 kg over x = 0.005, z = 0.045, starting 0.001 m above, free along y.
SimulationScene paper_scenario_two(const std::array<int, 3>& nodes = {6, 6, 30});

}  // namespace bcid::simulation

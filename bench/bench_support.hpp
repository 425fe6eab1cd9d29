// Shared scenes and counters for the benchmarks.
#pragma once

#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/simulation/direct_simulation.hpp>

#include <benchmark/benchmark.h>

#include <sys/resource.h>

namespace bcid::bench {

/// Peak resident set size of this process so far (bytes).
inline double peak_rss_bytes() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_maxrss) * 1024.0;
}

/// The paper's scenario 1 on a beam of nodes[0] x nodes[1] x nodes[2] nodes (default 6 x 6 x 30).
inline simulation::SimulationScene scenario_one(const std::array<int, 3>& nodes = {6, 6, 30}) {
    simulation::SimulationScene s;
    s.mesh = mesh::make_beam(nodes, Vec3(0.01, 0.01, 0.06));
    s.material = fem::Material{5000.0, 0.45, 1000.0};
    s.gravity = Vec3(0.0, -9.81, 0.0);
    s.fixed.push_back(simulation::BoxSelector{Vec3(-1, -1, 0), Vec3(1, 1, 0)});
    s.fixed.push_back(simulation::BoxSelector{Vec3(-1, -1, 0.06), Vec3(1, 1, 0.06)});
    return s;
}

/// The paper's scenario 2: the beam fixed at z = 0, on the plane y = -0.001, a 0.006 kg cube
/// of side 0.008 m over x = 0.005, z = 0.045 starting 0.001 m above the top face, free along y.
inline simulation::SimulationScene scenario_two() {
    simulation::SimulationScene s = scenario_one();
    s.fixed.pop_back();
    s.obstacles.push_back(simulation::PlaneObstacle{Vec3(0, -0.001, 0), Vec3::UnitY()});
    simulation::RigidBox cube;
    cube.name = "cube";
    cube.mass = 0.006;
    cube.shape.center = Vec3(0.005, 0.015, 0.045);
    cube.shape.half_extents = Vec3::Constant(0.004);
    cube.free_axes = {false, true, false};
    s.rigid_bodies.push_back(cube);
    return s;
}

/// The refined beam of about 100k tets: 16 x 16 x 76 nodes (101250 tets), same size as the paper's.
inline constexpr std::array<int, 3> kBeam100k{16, 16, 76};

}  // namespace bcid::bench

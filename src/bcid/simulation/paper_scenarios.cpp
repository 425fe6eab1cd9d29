// The paper's beam scenes.
#include <bcid/simulation/paper_scenarios.hpp>

#include <bcid/mesh/beam_mesh.hpp>

namespace bcid::simulation {

SimulationScene paper_scenario_one(const std::array<int, 3>& nodes) {
    SimulationScene s;
    s.mesh = mesh::make_beam(nodes, Vec3(0.01, 0.01, 0.06));
    s.mesh_source = "paper beam";
    s.material = fem::Material{5000.0, 0.45, 1000.0};
    s.gravity = Vec3(0.0, -9.81, 0.0);
    s.fixed.push_back(BoxSelector{Vec3(-1, -1, 0), Vec3(1, 1, 0)});
    s.fixed.push_back(BoxSelector{Vec3(-1, -1, 0.06), Vec3(1, 1, 0.06)});
    return s;
}

SimulationScene paper_scenario_two(const std::array<int, 3>& nodes) {
    SimulationScene s = paper_scenario_one(nodes);
    s.fixed.pop_back();
    s.obstacles.push_back(PlaneObstacle{Vec3(0, -0.001, 0), Vec3::UnitY()});
    RigidBox cube;
    cube.name = "cube";
    cube.mass = 0.006;
    cube.shape.center = Vec3(0.005, 0.015, 0.045);
    cube.shape.half_extents = Vec3::Constant(0.004);
    cube.free_axes = {false, true, false};
    s.rigid_bodies.push_back(cube);
    return s;
}

}  // namespace bcid::simulation

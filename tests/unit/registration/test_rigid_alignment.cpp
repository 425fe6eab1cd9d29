#include <bcid/registration/rigid_alignment.hpp>

#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace bcid::registration {
namespace {

TEST(RigidAlignment, RecoversARigidMotion) {
    const mesh::TetMesh m = mesh::make_beam({4, 3, 8}, Vec3(0.02, 0.01, 0.06));
    const mesh::SurfaceMesh source = mesh::extract_boundary(m.tets, m.num_nodes()).compact(m.rest_positions);
    RigidTransform motion;
    motion.rotation = Eigen::AngleAxisd(0.2, Vec3(0.3, 1, 0.2).normalized()).toRotationMatrix();
    motion.translation = Vec3(0.004, -0.003, 0.002);
    mesh::SurfaceMesh target = source;
    target.positions = motion.apply(source.positions);
    const AlignmentResult r = align_rigidly(target, source);
    EXPECT_GT(r.initial_rms_distance, 1e-3);
    EXPECT_LT(r.rms_distance, 1e-9);
    EXPECT_LT((r.transform.apply(target.positions) - source.positions).cwiseAbs().maxCoeff(), 1e-8);
}

}  // namespace
}  // namespace bcid::registration

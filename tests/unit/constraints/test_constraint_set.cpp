#include <bcid/constraints/constraint_set.hpp>

#include <gtest/gtest.h>

namespace bcid::constraints {
namespace {

TEST(ConstraintSet, BuilderConcatenationAndNodalForces) {
    ConstraintSetBuilder a(6);
    a.add_node_row(0, Vec3(1, 0, 0), 0.1, ConstraintKind::Bilateral);
    ConstraintSetBuilder b(6);
    b.add_node_row(1, Vec3(0, 0.6, 0.8), -0.2, ConstraintKind::Unilateral, 0.5);
    const ConstraintSet c = concatenate(a.build(), b.build());
    ASSERT_EQ(c.size(), 2);
    EXPECT_EQ(c.kinds[1], ConstraintKind::Unilateral);
    EXPECT_DOUBLE_EQ(c.compliance_of(1), 0.5);
    EXPECT_DOUBLE_EQ(c.violation[1], -0.2);
    const MatX3 f = nodal_forces(c, (VecX(2) << 2.0, 10.0).finished());
    EXPECT_DOUBLE_EQ(f(0, 0), 2.0);
    EXPECT_DOUBLE_EQ(f(1, 1), 6.0);
    EXPECT_DOUBLE_EQ(f(1, 2), 8.0);
}

}  // namespace
}  // namespace bcid::constraints

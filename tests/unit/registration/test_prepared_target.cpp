// Preparing a point-cloud target: the orientation of estimated normals on a coarse cloud of a
// thin body that has moved (issue 11's targets as they come).
#include <bcid/registration/prepared_target.hpp>

#include <bcid/registration/rigid_transform.hpp>
#include <support/surface_meshes.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>
#include <string>
#include <vector>

namespace bcid::registration {
namespace prepared_target_test {
namespace {

// The source: a thin body 80 x 40 x 4 mm, finely triangulated. The target: its coarse vertices
// alone (about 6 mm apart, more than the thickness), turned by 20 degrees about an oblique axis
// and moved by 5 mm, with their true normals.
struct ThinBodyCloud {
    Vec3 semi{0.04, 0.02, 0.002};
    mesh::SurfaceMesh source;
    mesh::SurfaceMesh coarse;
    mesh::SurfaceMesh cloud;
    MatX3 truth;  ///< the cloud's outward normals
    ThinBodyCloud() {
        source = test::ellipsoid(4, semi).first;
        const auto [c, normals] = test::ellipsoid(2, semi);
        coarse = c;
        RigidTransform motion;
        motion.rotation =
            Eigen::AngleAxisd(20.0 * std::numbers::pi / 180.0, Vec3(1.0, 2.0, 3.0).normalized()).toRotationMatrix();
        motion.translation = Vec3(0.005, 0.0, 0.001);
        truth = normals * motion.rotation.transpose();
        cloud = {motion.apply(coarse.positions), MatX3i(0, 3)};
    }
};

TEST(PreparedTarget, ACoarseCloudOfAThinBodyThatMovedHasOutwardNormalsAndNoRim) {
    // Against the source where it lies, the nearest vertex of a point is often on the other face;
    // the source moved rigidly onto the cloud is not.
    const ThinBodyCloud b;
    const Vec3& semi = b.semi;
    const mesh::SurfaceMesh& source = b.source;
    const mesh::SurfaceMesh& coarse = b.coarse;
    const mesh::SurfaceMesh& cloud = b.cloud;
    const MatX3& truth = b.truth;
    const PreparedTarget t = prepare_target(cloud, MatX3(), "cloud.xyz", source, "source", TargetOptions{}, Logger{});
    ASSERT_TRUE(t.point_cloud);
    ASSERT_TRUE(t.normals_estimated);
    Index inward = 0, inward_off_rim = 0;
    for (Index i = 0; i < truth.rows(); ++i) {
        const bool against = t.normals.row(i).dot(truth.row(i)) < 0.0;
        inward += against;
        inward_off_rim += against && std::abs(coarse.positions(i, 2)) > 0.5 * semi.z();
    }
    EXPECT_EQ(inward_off_rim, 0);
    EXPECT_LE(inward, truth.rows() / 20);
    // A cloud all around the body has no rim: every point is a control point.
    EXPECT_TRUE(t.closed);
    EXPECT_EQ(std::count(t.rim.begin(), t.rim.end(), 1), 0);
}

// Given normals are checked against the source's surface moved rigidly onto the cloud: right
// normals on a cloud coarser than the body is thick give no warning (the orientation their
// neighbours agree on turns at half of them there), a few reversed ones are counted, and a cloud
// reversed as a whole is called inward.
TEST(PreparedTarget, GivenNormalsAreDoubtedWhereTheyPointIntoTheSource) {
    const ThinBodyCloud b;
    const MatX3& right = b.truth;
    const auto warnings = [&](const MatX3& normals) {
        return prepare_target(b.cloud, normals, "cloud.xyz", b.source, "source", TargetOptions{}, Logger{}).warnings;
    };
    const auto mentions = [](const std::vector<std::string>& w, const std::string& text) {
        return std::any_of(w.begin(), w.end(), [&](const std::string& m) { return m.find(text) != std::string::npos; });
    };
    EXPECT_FALSE(mentions(warnings(right), "given normals"));

    MatX3 some = right;
    const Index flipped = 5;
    for (Index k = 0; k < flipped; ++k) some.row(7 * k + 3) *= -1.0;
    const std::vector<std::string> w = warnings(some);
    EXPECT_TRUE(mentions(w, fmt::format("{} of its {} given normals point into the source's surface", flipped,
                                        right.rows())))
        << (w.empty() ? "no warning" : w.front());
    EXPECT_TRUE(mentions(w, "check their signs"));

    EXPECT_TRUE(mentions(warnings(-right), fmt::format("{} of its {} given normals point into", right.rows(), right.rows())));
    EXPECT_TRUE(mentions(warnings(-right), "inward normals?"));
}

}  // namespace
}  // namespace prepared_target_test
}  // namespace bcid::registration

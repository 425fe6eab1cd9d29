#include <bcid/geometry/bvh.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <vector>

namespace bcid::geometry {
namespace bvh_test {
namespace {

constexpr int kPrimitives = 1000;
constexpr int kQueries = 200;

// Random small boxes in the unit cube, each standing for the point at its centre.
std::vector<Aabb> random_boxes(std::mt19937& rng, int count) {
    std::uniform_real_distribution<double> u(0.0, 1.0), size(0.0, 0.02);
    std::vector<Aabb> boxes(static_cast<size_t>(count));
    for (Aabb& b : boxes) {
        const Vec3 c(u(rng), u(rng), u(rng));
        b.expand(c);
        b.expand(c + Vec3(size(rng), size(rng), size(rng)));
    }
    return boxes;
}

// Nearest box by the tree (box distance as the primitive distance) and its number of visits.
std::pair<Index, int> nearest_box(const Bvh& bvh, const std::vector<Aabb>& boxes, const Vec3& q) {
    Index best = -1;
    int visits = 0;
    bvh.nearest(q, [&](Index p, double& best_sq) {
        ++visits;
        const double d = squared_distance(boxes[static_cast<size_t>(p)], q);
        if (d < best_sq) {
            best_sq = d;
            best = p;
        }
    });
    return {best, visits};
}

double brute_force_sq(const std::vector<Aabb>& boxes, const Vec3& q) {
    double best = std::numeric_limits<double>::infinity();
    for (const Aabb& b : boxes) best = std::min(best, squared_distance(b, q));
    return best;
}

TEST(Bvh, NearestMatchesBruteForceAndPrunes) {
    std::mt19937 rng{0};
    const std::vector<Aabb> boxes = random_boxes(rng, kPrimitives);
    const Bvh bvh(boxes);
    EXPECT_EQ(bvh.num_primitives(), kPrimitives);
    std::uniform_real_distribution<double> u(-0.5, 1.5);
    int total_visits = 0;
    for (int i = 0; i < kQueries; ++i) {
        const Vec3 q(u(rng), u(rng), u(rng));
        const auto [best, visits] = nearest_box(bvh, boxes, q);
        ASSERT_GE(best, 0);
        EXPECT_EQ(squared_distance(boxes[static_cast<size_t>(best)], q), brute_force_sq(boxes, q));
        total_visits += visits;
    }
    EXPECT_LT(total_visits, kQueries * kPrimitives / 20);  // the tree prunes most primitives
}

TEST(Bvh, EveryLeafHoldsFewPrimitivesAndEveryBoxContainsItsChildren) {
    std::mt19937 rng{1};
    const std::vector<Aabb> boxes = random_boxes(rng, kPrimitives);
    const Bvh bvh(boxes);
    Index leaves_total = 0;
    const auto& nodes = bvh.nodes();
    for (size_t i = 0; i < nodes.size(); ++i) {
        const auto& n = nodes[i];
        if (n.count > 0) {
            EXPECT_LE(n.count, Bvh::kLeafSize);
            leaves_total += n.count;
            continue;
        }
        for (const size_t c : {i + 1, static_cast<size_t>(n.right)}) {
            EXPECT_TRUE((n.box.lower.array() <= nodes[c].box.lower.array()).all());
            EXPECT_TRUE((n.box.upper.array() >= nodes[c].box.upper.array()).all());
        }
    }
    EXPECT_EQ(leaves_total, kPrimitives);
}

TEST(Bvh, RefitFollowsMovedPrimitives) {
    std::mt19937 rng{2};
    std::vector<Aabb> boxes = random_boxes(rng, kPrimitives);
    Bvh bvh(boxes);
    // Move every box far (a permutation-like scramble): the old tree topology is now poor,
    // but the refitted boxes must still give exact answers.
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (Aabb& b : boxes) {
        const Vec3 shift(u(rng), u(rng), u(rng));
        b.lower += shift;
        b.upper += shift;
    }
    bvh.refit(boxes);
    for (int i = 0; i < kQueries; ++i) {
        const Vec3 q(2 * u(rng), 2 * u(rng), 2 * u(rng));
        const auto [best, visits] = nearest_box(bvh, boxes, q);
        ASSERT_GE(best, 0);
        EXPECT_EQ(squared_distance(boxes[static_cast<size_t>(best)], q), brute_force_sq(boxes, q));
    }
    EXPECT_THROW(bvh.refit(std::vector<Aabb>(3)), Error);
}

TEST(Bvh, HandlesEmptyAndSingleAndCoincidentBoxes) {
    const Bvh empty(std::vector<Aabb>{});
    EXPECT_EQ(empty.nearest(Vec3::Zero(), [](Index, double&) { FAIL(); }),
              std::numeric_limits<double>::infinity());
    Aabb b;
    b.expand(Vec3(1, 1, 1));
    const std::vector<Aabb> same(100, b);  // all centres equal: the split must still halve
    const Bvh bvh(same);
    EXPECT_LT(bvh.nodes().size(), 100u);
    const auto [best, visits] = nearest_box(bvh, same, Vec3::Zero());
    EXPECT_GE(best, 0);
    EXPECT_LE(visits, Bvh::kLeafSize);  // the first leaf's distance prunes every other box
    EXPECT_THROW(Bvh(std::vector<Aabb>(2)), Error);  // empty boxes
}

}  // namespace
}  // namespace bvh_test
}  // namespace bcid::geometry

// Adaptive load stepping: increments halved on failure, grown back after successes, t = 1 hit.
#include <bcid/solver/continuation.hpp>

#include <gtest/gtest.h>

#include <vector>

namespace bcid::solver {
namespace {

constexpr double kExact = 1e-15;

// A problem whose solve converges only for increments up to `reach` from the state it starts
// from; the state is the load factor itself, stored in positions(0, 0).
struct ReachLimited {
    double reach;
    StaticResult operator()(double t, const MatX3& from, const VecX& extra) const {
        StaticResult r;
        r.converged = t - from(0, 0) <= reach + 1e-12;
        r.iterations = 3;
        r.positions = MatX3::Constant(1, 3, r.converged ? t : from(0, 0));
        r.extra = extra;
        if (!r.converged) r.message = "too far";
        return r;
    }
};

TEST(Continuation, OneStepWhenTheFullLoadConverges) {
    const ContinuationResult r = solve_continuation(ReachLimited{1.0}, MatX3::Zero(1, 3), VecX(), {1, 6});
    EXPECT_TRUE(r.converged);
    ASSERT_EQ(r.attempts.size(), 1u);
    EXPECT_EQ(r.attempts[0].load_factor, 1.0);
    EXPECT_EQ(r.total_iterations, 3);
}

TEST(Continuation, HalvesFailedIncrementsAndGrowsThemBack) {
    std::vector<double> accepted;
    const ContinuationResult r = solve_continuation(
        ReachLimited{0.3}, MatX3::Zero(1, 3), VecX(), {1, 6}, {},
        [&](double t, const StaticResult& s) {
            accepted.push_back(t);
            EXPECT_NEAR(s.positions(0, 0), t, kExact);
        });
    ASSERT_TRUE(r.converged) << r.message;
    EXPECT_NEAR(r.load_factor, 1.0, kExact);
    EXPECT_NEAR(r.last.positions(0, 0), 1.0, kExact);
    // 1 fails, 0.5 fails, 0.25 succeeds twice (0.25, 0.5), the increment grows back to 0.5 and
    // fails (to 1), then 0.25 twice.
    const std::vector<double> expected{0.25, 0.5, 0.75, 1.0};
    ASSERT_EQ(accepted.size(), expected.size());
    for (size_t k = 0; k < expected.size(); ++k) EXPECT_NEAR(accepted[k], expected[k], kExact);
    EXPECT_EQ(r.accepted_steps, 4);
    const std::vector<std::pair<double, bool>> attempts{{1.0, false}, {0.5, false}, {0.25, true}, {0.5, true},
                                                        {1.0, false}, {0.75, true}, {1.0, true}};
    ASSERT_EQ(r.attempts.size(), attempts.size());
    for (size_t k = 0; k < attempts.size(); ++k) {
        EXPECT_NEAR(r.attempts[k].load_factor, attempts[k].first, kExact) << k;
        EXPECT_EQ(r.attempts[k].converged, attempts[k].second) << k;
    }
    EXPECT_EQ(r.total_iterations, 3 * static_cast<Index>(attempts.size()));
}

TEST(Continuation, GivesUpAfterTheHalvingsAndKeepsTheLastEquilibrium) {
    const ContinuationResult r = solve_continuation(ReachLimited{0.01}, MatX3::Zero(1, 3), VecX(), {2, 3});
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.accepted_steps, 0);
    EXPECT_EQ(r.load_factor, 0.0);
    ASSERT_EQ(r.attempts.size(), 4u);  // 0.5, 0.25, 0.125, 0.0625
    EXPECT_NEAR(r.attempts.back().load_factor, 0.0625, kExact);
    EXPECT_NE(r.message.find("did not converge after 3 halvings"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("too far"), std::string::npos) << r.message;
}

// Stuck against a limit point: the continuation gives up once its increment is the smallest
// it allows (without the floor it crept on in ever smaller steps, halved after each success,
// without end: the direct simulations of soft organs under gravity that ran for minutes; this
// test did not end either), and the message names the
// factor aimed at and the one accepted with the digits that tell them apart (both read "0.8176"
// when the increment had been halved to 1e-13).
TEST(Continuation, TinyIncrementsAreNamedWithTheirDigits) {
    // Converges up to a wall at t = 0.8176 and never beyond.
    const LoadSolve wall = [](double t, const MatX3& from, const VecX& extra) {
        StaticResult r = ReachLimited{1.0}(t, from, extra);
        r.converged = t <= 0.8176;
        if (!r.converged) r.message = "beyond the wall";
        return r;
    };
    ContinuationOptions options{1, 40};
    options.min_increment = std::ldexp(1.0, -40);
    const ContinuationResult r = solve_continuation(wall, MatX3::Zero(1, 3), VecX(), options);
    EXPECT_FALSE(r.converged);
    ASSERT_GT(r.load_factor, 0.8175);
    const double aimed = r.attempts.back().load_factor;
    ASSERT_LT(aimed - r.load_factor, 1e-11);
    // It gave up at the smallest increment, 2^-40, having crept to the wall in steps of it.
    EXPECT_NE(r.message.find("beyond the wall"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("at the smallest increment, 9.095e-13"), std::string::npos) << r.message;
    EXPECT_LT(r.attempts.size(), 500u);
    const std::string a = fmt::format("to load factor {:.14g} did not", aimed);
    const std::string b = fmt::format("(last accepted load factor {:.14g})", r.load_factor);
    EXPECT_NE(a.substr(15, 10), b.substr(27, 10));  // they differ within the digits printed
    EXPECT_NE(r.message.find(a.substr(0, a.size() - 9)), std::string::npos) << r.message << " / " << a;
    const ContinuationResult coarse = solve_continuation(ReachLimited{0.01}, MatX3::Zero(1, 3), VecX(), {2, 3});
    EXPECT_NE(coarse.message.find("to load factor 0.0625 did not"), std::string::npos) << coarse.message;  // four digits
}

// A caller that tried the full load itself starts from the halved increment: the same attempts
// as the continuation that tried it, but the first.
TEST(Continuation, StartingFromAHalvingSkipsTheIncrementTheCallerTried) {
    const ContinuationResult whole = solve_continuation(ReachLimited{0.3}, MatX3::Zero(1, 3), VecX(), {1, 6});
    ContinuationOptions options{1, 6};
    options.start_halvings = 1;
    const ContinuationResult r = solve_continuation(ReachLimited{0.3}, MatX3::Zero(1, 3), VecX(), options);
    ASSERT_TRUE(r.converged) << r.message;
    ASSERT_EQ(r.attempts.size() + 1, whole.attempts.size());
    for (size_t k = 0; k < r.attempts.size(); ++k) {
        EXPECT_EQ(r.attempts[k].load_factor, whole.attempts[k + 1].load_factor) << k;
        EXPECT_EQ(r.attempts[k].converged, whole.attempts[k + 1].converged) << k;
    }
    // The halving it starts from counts against the budget: with one halving allowed and
    // 0.5 failing, it gives up there.
    ContinuationOptions tight{1, 1};
    tight.start_halvings = 1;
    const ContinuationResult given_up = solve_continuation(ReachLimited{0.3}, MatX3::Zero(1, 3), VecX(), tight);
    EXPECT_FALSE(given_up.converged);
    ASSERT_EQ(given_up.attempts.size(), 1u);
    EXPECT_EQ(given_up.attempts[0].load_factor, 0.5);
    EXPECT_NE(given_up.message.find("after 1 halvings"), std::string::npos) << given_up.message;
}

TEST(Continuation, EqualStepsLandExactlyOnTheFullLoad) {
    std::vector<double> accepted;
    const ContinuationResult r = solve_continuation(ReachLimited{1.0}, MatX3::Zero(1, 3), VecX(), {7, 0}, {},
                                                    [&](double t, const StaticResult&) { accepted.push_back(t); });
    ASSERT_TRUE(r.converged);
    ASSERT_EQ(accepted.size(), 7u);
    EXPECT_EQ(accepted.back(), 1.0);
    for (size_t k = 0; k < accepted.size(); ++k) EXPECT_NEAR(accepted[k], (k + 1) / 7.0, 1e-14);
}

}  // namespace
}  // namespace bcid::solver

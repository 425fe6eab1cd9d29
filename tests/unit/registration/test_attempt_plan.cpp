// The order of a registration's attempts: every start's direct approach before any continuation.
#include <bcid/registration/attempt_plan.hpp>

#include <gtest/gtest.h>

namespace bcid::registration {
namespace attempt_plan_test {
namespace {

ApproachResult approach(bool settled, bool wandering, Index iterations) {
    ApproachResult r;
    r.settled = settled;
    r.wandering = wandering;
    r.iterations = iterations;
    return r;
}

// The plan's next attempts are the long-budget direct approaches of the starts in `order`, and
// each fails to settle.
void expect_long_attempts_that_fail(AttemptPlan& plan, const std::vector<size_t>& order) {
    for (const size_t s : order) {
        const std::optional<Attempt> a = plan.next();
        ASSERT_TRUE(a);
        EXPECT_EQ(a->start, s);
        EXPECT_EQ(a->stages, ApproachStages::Direct);
        EXPECT_EQ(a->budget_factor, kLongApproachBudget);
        EXPECT_FALSE(a->keep_from_inverting);
        EXPECT_FALSE(plan.approached(approach(false, false, 200)));
    }
}

// The continuation of start s kept from inverting, after a direct approach of 50 iterations; it
// fails.
void expect_guarded_continuation_that_fails(AttemptPlan& plan, size_t s) {
    const std::optional<Attempt> a = plan.next();
    ASSERT_TRUE(a);
    EXPECT_EQ(a->start, s);
    EXPECT_EQ(a->stages, ApproachStages::Continuation);
    EXPECT_EQ(a->earlier_iterations, 50);
    EXPECT_TRUE(a->keep_from_inverting);
    EXPECT_TRUE(plan.approached(approach(false, false, 300)));
    plan.exact_failed(approach(false, false, 300));
}

// Then each start's attempts again with steps kept from inverting elements, in `order`: the
// direct approach (the approach of both stages without the continuation), and with the
// continuation, where that does not settle, the continuation, kept from inverting too: at once
// for the first `settled` starts of `order` (their first approach settled), after every direct
// approach for the others. All fail here.
void expect_guarded_attempts_that_fail(AttemptPlan& plan, const std::vector<size_t>& order, bool continuation,
                                       size_t settled = 0) {
    for (size_t k = 0; k < order.size(); ++k) {
        const size_t s = order[k];
        const std::optional<Attempt> a = plan.next();
        ASSERT_TRUE(a);
        EXPECT_EQ(a->start, s);
        EXPECT_EQ(a->stages, continuation ? ApproachStages::Direct : ApproachStages::Both);
        EXPECT_EQ(a->budget_factor, 1);
        EXPECT_TRUE(a->keep_from_inverting);
        // Without the continuation the approach of both stages runs the exact rows whatever it did.
        EXPECT_EQ(plan.approached(approach(false, false, 50)), !continuation);
        if (!continuation) plan.exact_failed(approach(false, false, 50));
        if (continuation && k < settled) expect_guarded_continuation_that_fails(plan, s);
    }
    for (size_t k = settled; continuation && k < order.size(); ++k) expect_guarded_continuation_that_fails(plan, order[k]);
}

TEST(AttemptPlan, EveryStartsDirectApproachComesBeforeAnyContinuation) {
    AttemptPlan plan(2, true);
    // Start 0: its direct approach does not settle; no exact rows now.
    std::optional<Attempt> a = plan.next();
    ASSERT_TRUE(a);
    EXPECT_EQ(a->start, 0u);
    EXPECT_EQ(a->stages, ApproachStages::Direct);
    EXPECT_FALSE(plan.approached(approach(false, false, 50)));
    // Start 1 next, directly too: settled by a cycle of every node, its exact rows fail.
    a = plan.next();
    ASSERT_TRUE(a);
    EXPECT_EQ(a->start, 1u);
    EXPECT_EQ(a->stages, ApproachStages::Direct);
    EXPECT_TRUE(plan.approached(approach(true, false, 12)));
    plan.exact_failed(approach(true, false, 12));
    // Then start 0's continuation, which knows the iterations of its direct approach; start 1,
    // whose approach settled, gets none.
    a = plan.next();
    ASSERT_TRUE(a);
    EXPECT_EQ(a->start, 0u);
    EXPECT_EQ(a->stages, ApproachStages::Continuation);
    EXPECT_EQ(a->earlier_iterations, 50);
    EXPECT_TRUE(plan.approached(approach(false, false, 300)));  // unsettled: its exact rows run anyway
    plan.exact_failed(approach(false, false, 300));
    // Then start 0's direct approach with the long budget (start 1's first approach settled
    // within its budget: a longer one would repeat it); one that does not settle gets no
    // continuation again. Then the attempts kept from inverting, start 1 first, and last start
    // 1's long-budget attempt, and then the plan ends.
    expect_long_attempts_that_fail(plan, {0});
    expect_guarded_attempts_that_fail(plan, {1, 0}, true, 1);
    expect_long_attempts_that_fail(plan, {1});
    EXPECT_FALSE(plan.next());
    EXPECT_EQ(plan.begun(), 9);
}

TEST(AttemptPlan, OnlyAttemptsAfterEveryOtherHasFailedHaveTheLongBudget) {
    AttemptPlan plan(2, true);
    for (int k = 0; k < 2; ++k) {
        const std::optional<Attempt> a = plan.next();
        ASSERT_TRUE(a);
        EXPECT_EQ(a->budget_factor, 1);
        EXPECT_FALSE(plan.approached(approach(false, false, 50)));
    }
    for (int k = 0; k < 2; ++k) {  // the two continuations
        const std::optional<Attempt> a = plan.next();
        ASSERT_TRUE(a);
        EXPECT_EQ(a->stages, ApproachStages::Continuation);
        EXPECT_EQ(a->budget_factor, 1);
        EXPECT_TRUE(plan.approached(approach(false, false, 300)));
        plan.exact_failed(approach(false, false, 300));
    }
    const std::optional<Attempt> a = plan.next();
    ASSERT_TRUE(a);
    EXPECT_EQ(a->budget_factor, kLongApproachBudget);
    EXPECT_EQ(a->start, 0u);
    EXPECT_TRUE(plan.approached(approach(true, false, 189)));  // settled: its exact rows run
}

TEST(AttemptPlan, AWanderingApproachWhoseExactRowsFailGetsTheContinuation) {
    AttemptPlan plan(1, true);
    ASSERT_TRUE(plan.next());
    EXPECT_TRUE(plan.approached(approach(true, true, 50)));
    plan.exact_failed(approach(true, true, 50));
    const std::optional<Attempt> a = plan.next();
    ASSERT_TRUE(a);
    EXPECT_EQ(a->stages, ApproachStages::Continuation);
    EXPECT_TRUE(plan.approached(approach(true, false, 80)));
    plan.exact_failed(approach(true, false, 80));
    // Its first approach settled by wandering (it spent its budget): the long budget comes first.
    expect_long_attempts_that_fail(plan, {0});
    expect_guarded_attempts_that_fail(plan, {0}, true);
    EXPECT_FALSE(plan.next());
}

TEST(AttemptPlan, WithoutTheContinuationAWanderingStartIsTriedAgainAtOnceWithoutWandering) {
    AttemptPlan plan(2, false);
    std::optional<Attempt> a = plan.next();
    ASSERT_TRUE(a);
    EXPECT_EQ(a->stages, ApproachStages::Both);
    EXPECT_TRUE(plan.approached(approach(true, true, 50)));
    plan.exact_failed(approach(true, true, 50));
    a = plan.next();
    ASSERT_TRUE(a);
    EXPECT_EQ(a->start, 0u);
    EXPECT_FALSE(a->accept_wandering);
    EXPECT_TRUE(plan.approached(approach(false, false, 50)));
    plan.exact_failed(approach(false, false, 50));
    a = plan.next();
    ASSERT_TRUE(a);
    EXPECT_EQ(a->start, 1u);
    EXPECT_TRUE(a->accept_wandering);
    EXPECT_TRUE(plan.approached(approach(true, false, 10)));
    plan.exact_failed(approach(true, false, 10));  // settled by a cycle of every node: no retry
    // Then the long-budget direct approach from each start.
    // Start 0's first approach settled by wandering, start 1's within its budget: the long
    // budget for start 0, the attempts kept from inverting with start 1 first, and start 1's
    // long budget last.
    expect_long_attempts_that_fail(plan, {0});
    expect_guarded_attempts_that_fail(plan, {1, 0}, false);
    expect_long_attempts_that_fail(plan, {1});
    EXPECT_FALSE(plan.next());
    EXPECT_EQ(plan.begun(), 7);
}

TEST(AttemptPlan, TheLastAttemptsTakeTheStartsWhoseFirstApproachSettledFirstAndTheirLongBudgetLast) {
    AttemptPlan plan(3, true);
    // Only start 2's first (direct) approach settles; its exact rows fail.
    for (size_t s = 0; s < 3; ++s) {
        const std::optional<Attempt> a = plan.next();
        ASSERT_TRUE(a);
        EXPECT_EQ(a->start, s);
        const bool settled = s == 2;
        EXPECT_EQ(plan.approached(approach(settled, false, 50)), settled);
        if (settled) plan.exact_failed(approach(true, false, 50));
    }
    // The continuations of starts 0 and 1 settle only in the later sense (unsettled, exact rows
    // run anyway): they do not make those starts count as settled.
    for (size_t s = 0; s < 2; ++s) {
        const std::optional<Attempt> a = plan.next();
        ASSERT_TRUE(a);
        EXPECT_EQ(a->stages, ApproachStages::Continuation);
        EXPECT_EQ(a->start, s);
        EXPECT_TRUE(plan.approached(approach(true, false, 300)));
        plan.exact_failed(approach(true, false, 300));
    }
    expect_long_attempts_that_fail(plan, {0, 1});
    expect_guarded_attempts_that_fail(plan, {2, 0, 1}, true, 1);
    expect_long_attempts_that_fail(plan, {2});
    EXPECT_FALSE(plan.next());
}

}  // namespace
}  // namespace attempt_plan_test
}  // namespace bcid::registration

// Nodal relative von Mises errors.
#include <bcid/metrics/von_mises_error.hpp>

#include <bcid/core/error.hpp>

#include <cmath>
#include <limits>
#include <vector>

namespace bcid::metrics {

namespace {

void check_stress(const VecX& s, const char* which) {
    for (Index i = 0; i < s.size(); ++i)
        if (!std::isfinite(s[i]) || s[i] < 0.0)
            fail("{} von Mises stress of node {} is {} Pa (expected finite and >= 0)", which, i,
                 s[i]);
}

}  // namespace

VonMisesError von_mises_error(const VecX& truth, const VecX& registered) {
    if (truth.size() != registered.size())
        fail("von Mises stress has {} nodal values in the truth and {} in the registration",
             truth.size(), registered.size());
    check_stress(truth, "truth");
    check_stress(registered, "registered");
    VonMisesError out;
    out.relative = VecX::Constant(truth.size(), std::numeric_limits<double>::quiet_NaN());
    std::vector<double> sample;
    sample.reserve(static_cast<size_t>(truth.size()));
    const double zero = kZeroStressFraction * (truth.size() ? truth.maxCoeff() : 0.0);
    for (Index i = 0; i < truth.size(); ++i) {
        if (truth[i] <= zero) {
            ++out.zero_truth_nodes;
            continue;
        }
        out.relative[i] = std::abs(registered[i] - truth[i]) / truth[i];
        sample.push_back(out.relative[i]);
    }
    if (sample.empty())
        fail(
            "truth von Mises stress is zero at every node ({} nodes): the relative error is "
            "undefined",
            truth.size());
    out.summary = summarize(std::move(sample));
    return out;
}

}  // namespace bcid::metrics

// Viridis by linear interpolation of nine samples of matplotlib's table (van der Walt, Smith).
#include <bcid/metrics/colour_map.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace bcid::metrics {

Rgb viridis(double t) {
    static constexpr std::array<std::array<double, 3>, 9> kSamples{{{68, 1, 84},
                                                                    {71, 44, 122},
                                                                    {59, 81, 139},
                                                                    {44, 113, 142},
                                                                    {33, 144, 141},
                                                                    {39, 173, 129},
                                                                    {92, 200, 99},
                                                                    {170, 220, 50},
                                                                    {253, 231, 37}}};
    if (std::isnan(t)) return {128, 128, 128};
    const double s = std::clamp(t, 0.0, 1.0) * 8.0;
    const auto k = std::min<size_t>(static_cast<size_t>(s), 7);
    const double f = s - static_cast<double>(k);
    const auto mix = [&](int c) {
        return static_cast<std::uint8_t>(
            std::lround((1.0 - f) * kSamples[k][static_cast<size_t>(c)] +
                        f * kSamples[k + 1][static_cast<size_t>(c)]));
    };
    return {mix(0), mix(1), mix(2)};
}

}  // namespace bcid::metrics

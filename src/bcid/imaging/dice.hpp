// Dice's overlap of two label images on the same grid.
#pragma once

#include <bcid/imaging/image3.hpp>

#include <optional>
#include <string>

namespace bcid::imaging {

/// Voxel counts behind a Dice coefficient.
struct DiceResult {
    double dice = 0.0;  ///< 2 |A and B| / (|A| + |B|)
    Index a = 0;        ///< voxels of A in the label
    Index b = 0;        ///< voxels of B in the label
    Index both = 0;     ///< voxels in the label in both
};

/// Dice of the voxels equal to `label` in `a` and `b` (any non-zero voxel if no label is
/// given), which must share a grid. Throws bcid::Error naming `what_a` and `what_b` if the
/// grids differ or neither image holds the label.
DiceResult dice(const Image3& a, const std::string& what_a, const Image3& b,
                const std::string& what_b, std::optional<int> label = std::nullopt);

}  // namespace bcid::imaging

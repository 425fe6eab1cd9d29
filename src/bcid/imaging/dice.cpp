// Dice's coefficient of two label images.
#include <bcid/imaging/dice.hpp>

#include <bcid/core/error.hpp>

namespace bcid::imaging {

DiceResult dice(const Image3& a, const std::string& what_a, const Image3& b,
                const std::string& what_b, std::optional<int> label) {
    check_image(a, what_a);
    check_image(b, what_b);
    check_same_grid(a, what_a, b, what_b);
    const auto in = [&](float v) {
        return label ? v == static_cast<float>(*label) : v != 0.0f;
    };
    DiceResult r;
    for (std::size_t v = 0; v < a.values.size(); ++v) {
        const bool ia = in(a.values[v]), ib = in(b.values[v]);
        r.a += ia;
        r.b += ib;
        r.both += ia && ib;
    }
    if (r.a + r.b == 0) {
        if (label)
            fail("{} and {}: label {} is in neither image", what_a, what_b, *label);
        fail("{} and {}: both images are empty (all voxels 0)", what_a, what_b);
    }
    r.dice = 2.0 * static_cast<double>(r.both) / static_cast<double>(r.a + r.b);
    return r;
}

}  // namespace bcid::imaging

// Node selection by simple geometric predicates.
#include <bcid/simulation/node_selection.hpp>

#include <bcid/core/error.hpp>

#include <fmt/format.h>

#include <algorithm>

namespace bcid::simulation {

std::vector<Index> select_nodes(const NodeSelector& selector, const MatX3& positions,
                                double tolerance) {
    std::vector<Index> out;
    if (const auto* box = std::get_if<BoxSelector>(&selector)) {
        for (Index i = 0; i < positions.rows(); ++i) {
            const Vec3 x = positions.row(i);
            if ((x.array() >= box->min.array() - tolerance).all() &&
                (x.array() <= box->max.array() + tolerance).all())
                out.push_back(i);
        }
    } else if (const auto* half = std::get_if<HalfSpaceSelector>(&selector)) {
        const double len = half->normal.norm();
        if (!(len > 0.0)) fail("half_space selector: the normal must be non-zero");
        const Vec3 n = half->normal / len;
        for (Index i = 0; i < positions.rows(); ++i)
            if ((positions.row(i).transpose() - half->point).dot(n) <= tolerance) out.push_back(i);
    } else {
        for (const Index id : std::get<NodeIdSelector>(selector).ids) {
            if (id < 0 || id >= positions.rows())
                fail("nodes selector: node id {} is outside 0..{}", id, positions.rows() - 1);
            out.push_back(id);
        }
        std::sort(out.begin(), out.end());
        out.erase(std::unique(out.begin(), out.end()), out.end());
    }
    return out;
}

std::string describe(const NodeSelector& selector) {
    if (const auto* box = std::get_if<BoxSelector>(&selector))
        return fmt::format("box [{} {} {}]-[{} {} {}]", box->min.x(), box->min.y(), box->min.z(),
                           box->max.x(), box->max.y(), box->max.z());
    if (const auto* half = std::get_if<HalfSpaceSelector>(&selector))
        return fmt::format("half_space point [{} {} {}] normal [{} {} {}]", half->point.x(),
                           half->point.y(), half->point.z(), half->normal.x(), half->normal.y(),
                           half->normal.z());
    return fmt::format("nodes ({} ids)", std::get<NodeIdSelector>(selector).ids.size());
}

}  // namespace bcid::simulation

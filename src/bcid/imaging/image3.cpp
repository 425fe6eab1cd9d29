// Grids of images: transforms, checks and sampling.
#include <bcid/imaging/image3.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>
#include <set>
#include <cmath>

namespace bcid::imaging {

GridTransform::GridTransform(const Image3& image)
    : index_to_world(image.direction * image.spacing.asDiagonal()),
      world_to_index(index_to_world.inverse()),
      origin(image.origin) {}

Image3 image_like(const Image3& like, float value) {
    Image3 image;
    image.size = like.size;
    image.origin = like.origin;
    image.spacing = like.spacing;
    image.direction = like.direction;
    image.values.assign(static_cast<std::size_t>(like.num_voxels()), value);
    return image;
}

void check_image(const Image3& image, const std::string& what) {
    for (int a = 0; a < 3; ++a)
        if (image.size[a] <= 0)
            fail("{}: the image has {} x {} x {} voxels (empty)", what, image.size[0],
                 image.size[1], image.size[2]);
    if (static_cast<Index>(image.values.size()) != image.num_voxels())
        fail("{}: {} values for {} voxels", what, image.values.size(), image.num_voxels());
    if (!image.origin.allFinite())
        fail("{}: the origin is not finite", what);
    if (!image.spacing.allFinite() || (image.spacing.array() <= 0).any())
        fail("{}: the spacing ({}, {}, {}) m is not positive", what, image.spacing.x(),
             image.spacing.y(), image.spacing.z());
    const double det = image.direction.determinant();
    if (!image.direction.allFinite() || !std::isfinite(det) || std::abs(det) < 1e-6)
        fail("{}: the direction matrix is singular or not finite (determinant {})", what, det);
    for (std::size_t v = 0; v < image.values.size(); ++v)
        if (!std::isfinite(image.values[v]))
            fail("{}: voxel {} is not finite", what, v);
}

namespace {
// The world positions of a grid's eight corner voxel centres.
std::array<Vec3, 8> corner_centres(const Image3& image) {
    const GridTransform grid(image);
    std::array<Vec3, 8> out;
    for (int c = 0; c < 8; ++c) {
        Vec3 ijk;
        for (int a = 0; a < 3; ++a) ijk[a] = (c >> a) & 1 ? static_cast<double>(image.size[a] - 1) : 0.0;
        out[static_cast<std::size_t>(c)] = grid.world(ijk);
    }
    return out;
}

// How far apart the two grids' voxel centres lie at most (m): at a corner, since the map is
// affine. The grids must have the same size.
double centre_distance(const Image3& a, const Image3& b) {
    const std::array<Vec3, 8> ca = corner_centres(a), cb = corner_centres(b);
    double d = 0.0;
    for (std::size_t c = 0; c < 8; ++c) d = std::max(d, (ca[c] - cb[c]).norm());
    return d;
}
}  // namespace

bool same_grid(const Image3& a, const Image3& b, double tolerance) {
    return a.size == b.size &&
           centre_distance(a, b) <= tolerance * std::min(a.spacing.minCoeff(), b.spacing.minCoeff());
}

void check_same_grid(const Image3& a, const std::string& what_a, const Image3& b,
                     const std::string& what_b) {
    if (same_grid(a, b)) return;
    std::string why;
    if (a.size != b.size) {
        why = fmt::format("{} x {} x {} and {} x {} x {} voxels", a.size[0], a.size[1], a.size[2],
                          b.size[0], b.size[1], b.size[2]);
    } else {
        // What moves the centres most: the origin, the spacing along the grid, or its axes.
        Vec3 extent;
        for (int k = 0; k < 3; ++k) extent[k] = static_cast<double>(a.size[k] - 1);
        const double by_origin = (a.origin - b.origin).norm();
        const double by_spacing = ((a.spacing - b.spacing).cwiseAbs().cwiseProduct(extent)).maxCoeff();
        double by_direction = 0.0;
        for (int k = 0; k < 3; ++k)
            by_direction = std::max(by_direction, (a.direction.col(k) - b.direction.col(k)).norm() * a.spacing[k] * extent[k]);
        std::string field;
        if (by_origin >= by_spacing && by_origin >= by_direction)
            field = fmt::format("origin ({:.6g}, {:.6g}, {:.6g}) and ({:.6g}, {:.6g}, {:.6g}) mm", 1e3 * a.origin.x(),
                                1e3 * a.origin.y(), 1e3 * a.origin.z(), 1e3 * b.origin.x(), 1e3 * b.origin.y(),
                                1e3 * b.origin.z());
        else if (by_spacing >= by_direction)
            field = fmt::format("spacing ({:.6g}, {:.6g}, {:.6g}) and ({:.6g}, {:.6g}, {:.6g}) mm", 1e3 * a.spacing.x(),
                                1e3 * a.spacing.y(), 1e3 * a.spacing.z(), 1e3 * b.spacing.x(), 1e3 * b.spacing.y(),
                                1e3 * b.spacing.z());
        else
            field = "direction matrices";
        why = fmt::format("{}: voxel centres up to {:.3g} mm apart, more than {:g} of a voxel", field,
                          1e3 * centre_distance(a, b), kSameGridVoxels);
    }
    fail("{} and {}: the grids differ ({}); resample one onto the other first (bcid warp)", what_a,
         what_b, why);
}

std::string labels_present(const Image3& labels, int most) {
    std::set<float> seen;
    for (const float v : labels.values)
        if (v != 0.0f && seen.insert(v).second && static_cast<int>(seen.size()) > most) break;
    std::string out;
    int n = 0;
    for (const float v : seen) {
        if (n++ == most) {
            out += ", ...";
            break;
        }
        out += (out.empty() ? "" : ", ") + fmt::format("{:g}", v);
    }
    return out.empty() ? "none but 0" : out;
}

void check_not_background(int label, const std::string& what) {
    if (label == 0) fail("{}: label 0 is the background; give the organ's label", what);
}

float sample_linear(const Image3& image, const Vec3& ijk, float outside) {
    Vec3 base;
    Vec3 t;
    std::array<Index, 3> lo{};
    for (int a = 0; a < 3; ++a) {
        const double last = static_cast<double>(image.size[a] - 1);
        if (!(ijk[a] >= -0.5 && ijk[a] <= last + 0.5)) return outside;
        const double at = std::clamp(ijk[a], 0.0, last);
        base[a] = std::min(std::floor(at), std::max(last - 1.0, 0.0));
        t[a] = image.size[a] == 1 ? 0.0 : at - base[a];
        lo[a] = static_cast<Index>(base[a]);
    }
    double value = 0.0;
    for (int c = 0; c < 8; ++c) {
        double w = 1.0;
        std::array<Index, 3> at = lo;
        for (int a = 0; a < 3; ++a) {
            const bool up = (c >> a) & 1;
            w *= up ? t[a] : 1.0 - t[a];
            if (up) at[a] = std::min(at[a] + 1, image.size[a] - 1);
        }
        if (w != 0.0) value += w * image.at(at[0], at[1], at[2]);
    }
    return static_cast<float>(value);
}

float sample_nearest(const Image3& image, const Vec3& ijk, float outside) {
    std::array<Index, 3> at{};
    for (int a = 0; a < 3; ++a) {
        const double r = std::round(ijk[a]);
        if (!(r >= 0.0 && r <= static_cast<double>(image.size[a] - 1))) return outside;
        at[a] = static_cast<Index>(r);
    }
    return image.at(at[0], at[1], at[2]);
}

}  // namespace bcid::imaging

// Tetrahedral meshes of a label image and of a closed surface by CGAL Mesh_3.
//
// CGAL meshes in a frame of its own, scaled so that coordinates are of order 1 to 1000 rather
// than metres: Mesh_3 pads a label image's bounding box by one unit (a metre would dwarf the
// image) and bounds its surface error relative to that box. Every vertex is mapped to world
// coordinates (m) by an affine Frame afterwards.
#include <bcid/imaging/mesh_from_labels.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/mesh_quality.hpp>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Image_3.h>
#include <CGAL/Labeled_mesh_domain_3.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/Polyhedral_mesh_domain_3.h>
#include <CGAL/Random.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/make_mesh_3.h>
#include <CGAL/refine_mesh_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace bcid::imaging {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using LabelDomain = CGAL::Labeled_mesh_domain_3<Kernel>;
using CgalSurface = CGAL::Surface_mesh<Point>;
using SurfaceDomain = CGAL::Polyhedral_mesh_domain_3<CgalSurface, Kernel>;

template <class Domain>
using Triangulation =
    typename CGAL::Mesh_triangulation_3<Domain, CGAL::Default, CGAL::Sequential_tag>::type;
template <class Domain>
using Complex = CGAL::Mesh_complex_3_in_triangulation_3<Triangulation<Domain>>;
template <class Domain>
using Criteria = CGAL::Mesh_criteria_3<Triangulation<Domain>>;

// Sliver removal after refinement. No time limits: a limit that is reached makes the mesh
// depend on the machine's speed, and the same input must give the same mesh. Instead each
// optimiser stops once every tet's smallest dihedral angle exceeds its bound (degrees). The
// perturber's cost grows steeply with its bound (on a ball with a 0.1-voxel facet distance: 0.3 s
// for 6 degrees, 5 s for 10), the exuder's hardly at all.
constexpr double kPerturbBoundDeg = 6.0;
constexpr double kExudeBoundDeg = 20.0;

// Accuracy of the surface points CGAL finds by bisection on the label image, in voxels.
constexpr double kLabelSurfaceErrorVoxels = 0.01;

// Target element counts are met within this relative error, in at most this many meshings.
constexpr double kTargetTolerance = 0.10;
constexpr int kMaxTargetAttempts = 4;

/// Mesh sizes in metres (before scaling into CGAL's frame).
struct Sizes {
    double cell = 0.0;
    double facet = 0.0;
    double distance = 0.0;
};

/// The affine map from CGAL's meshing frame to world coordinates (m): x = offset + linear * q.
struct Frame {
    Vec3 offset = Vec3::Zero();
    Mat3 linear = Mat3::Identity();
    double scale = 1.0;  ///< metres per unit of CGAL's frame (lengths divide by it going in)
};

void check_length(double value, const char* name, const std::string& what) {
    if (!std::isfinite(value) || value < 0.0)
        fail("{}: {} = {} m is not a finite, non-negative length (0 chooses a default)", what, name,
             value);
}

void check_options(const MeshingOptions& options, const std::string& what) {
    check_length(options.cell_size, "cell_size", what);
    check_length(options.facet_size, "facet_size", what);
    check_length(options.facet_distance, "facet_distance", what);
    // CGAL's facet refinement is proven to terminate only for angle bounds up to 30 degrees,
    // its cell refinement only for radius-edge bounds of at least 2.
    if (!(options.facet_angle_deg > 0.0 && options.facet_angle_deg <= 30.0))
        fail("{}: facet_angle_deg = {} is outside (0, 30] degrees", what, options.facet_angle_deg);
    if (!(options.radius_edge_ratio >= 2.0) || !std::isfinite(options.radius_edge_ratio))
        fail("{}: radius_edge_ratio = {} is below 2 (CGAL's refinement needs at least 2)", what,
             options.radius_edge_ratio);
    if (options.target_elements < 0)
        fail("{}: target_elements = {} is negative", what, options.target_elements);
}

/// A cell size (circumradius bound) expected to give about `target` tets in `volume`: the edge
/// of a regular tet of volume V / N is (6 sqrt(2) V / N)^(1/3), its circumradius 0.61 edges.
double cell_size_for_target(double volume, Index target) {
    const double edge = std::cbrt(6.0 * std::numbers::sqrt2 * volume / static_cast<double>(target));
    return std::sqrt(6.0) / 4.0 * edge;
}

/// Meshes `domain` with the sizes (m) and the options' shape bounds, and returns the cells in
/// the complex as a tet mesh in world coordinates: compact node numbering, every tet
/// positively oriented. `seed` inserts the initial surface points into the complex.
template <class Domain, class Seed>
mesh::TetMesh mesh_domain(const Domain& domain, const Seed& seed, const Sizes& sizes,
                          const MeshingOptions& options, const Frame& frame,
                          const std::string& what) {
    namespace p = CGAL::parameters;
    using Tr = Triangulation<Domain>;
    // Mesh_3 draws from CGAL's default generator (seeding, perturbation): reset it so the same
    // input gives the same mesh on every call.
    CGAL::get_default_random() = CGAL::Random(0);
    const Criteria<Domain> criteria(p::facet_angle = options.facet_angle_deg,
                                    p::facet_size = sizes.facet / frame.scale,
                                    p::facet_distance = sizes.distance / frame.scale,
                                    p::cell_radius_edge_ratio = options.radius_edge_ratio,
                                    p::cell_size = sizes.cell / frame.scale);
    Complex<Domain> c3t3;
    try {
        seed(c3t3, domain, criteria);
        if (options.optimise)
            CGAL::refine_mesh_3(c3t3, domain, criteria,
                                p::perturb(p::time_limit = 0, p::sliver_bound = kPerturbBoundDeg),
                                p::exude(p::time_limit = 0, p::sliver_bound = kExudeBoundDeg),
                                p::no_reset_c3t3());
        else
            CGAL::refine_mesh_3(c3t3, domain, criteria, p::no_perturb(), p::no_exude(),
                                p::no_reset_c3t3());
    } catch (const CGAL::Failure_exception& e) {
        fail("{}: CGAL Mesh_3 failed: {}", what, e.what());
    }

    // Number the nodes in the order the cells first use them, so none is unused.
    std::map<typename Tr::Vertex_handle, int> node_of;
    std::vector<Vec3> positions;
    std::vector<Eigen::RowVector4i> tets;
    const auto& tr = c3t3.triangulation();
    for (auto cell = c3t3.cells_in_complex_begin(); cell != c3t3.cells_in_complex_end(); ++cell) {
        Eigen::RowVector4i tet;
        for (int k = 0; k < 4; ++k) {
            const auto vertex = cell->vertex(k);
            auto [it, inserted] = node_of.emplace(vertex, static_cast<int>(positions.size()));
            if (inserted) {
                const auto& q = tr.point(vertex);
                positions.push_back(frame.offset + frame.linear * Vec3(CGAL::to_double(q.x()),
                                                                       CGAL::to_double(q.y()),
                                                                       CGAL::to_double(q.z())));
            }
            tet[k] = it->second;
        }
        tets.push_back(tet);
    }
    if (tets.empty())
        fail(
            "{}: CGAL Mesh_3 produced no tetrahedra (cell_size {:g} mm); the region may be "
            "thinner than the mesh resolution: try a smaller cell_size",
            what, 1e3 * sizes.cell);

    mesh::TetMesh result;
    result.rest_positions.resize(static_cast<Index>(positions.size()), 3);
    for (std::size_t v = 0; v < positions.size(); ++v)
        result.rest_positions.row(static_cast<Index>(v)) = positions[v].transpose();
    // CGAL's cells are positively oriented in its frame; a frame map with a negative
    // determinant (a reflecting image direction) turns every one of them over.
    const bool reflects = frame.linear.determinant() < 0.0;
    result.tets.resize(static_cast<Index>(tets.size()), 4);
    for (std::size_t t = 0; t < tets.size(); ++t) {
        const Eigen::RowVector4i& tet = tets[t];
        result.tets.row(static_cast<Index>(t)) =
            reflects ? Eigen::RowVector4i(tet[0], tet[1], tet[3], tet[2]) : tet;
    }
    return result;
}

void fill_report(const mesh::TetMesh& mesh, double cell_size, int attempts, MeshingReport* report) {
    if (report == nullptr) return;
    report->nodes = mesh.num_nodes();
    report->tets = mesh.num_tets();
    report->volume = 0.0;
    double min_angle = std::numeric_limits<double>::infinity();
    for (Index t = 0; t < mesh.num_tets(); ++t) {
        report->volume += mesh::signed_volume(mesh.rest_positions, mesh.tets, t);
        const auto x = [&](int k) -> Vec3 {
            return mesh.rest_positions.row(mesh.tets(t, k)).transpose();
        };
        min_angle = std::min(min_angle, mesh::dihedral_angles(x(0), x(1), x(2), x(3)).minCoeff());
    }
    report->min_dihedral_deg = min_angle * 180.0 / std::numbers::pi;
    report->cell_size = cell_size;
    report->attempts = attempts;
}

/// Meshes with `mesh_once(cell_size)`; with a target element count, rescales the cell size by
/// (tets / target)^(1/3) and meshes again until the count is within kTargetTolerance.
template <class MeshOnce>
mesh::TetMesh mesh_to_target(const MeshOnce& mesh_once, double cell_size, Index target,
                             MeshingReport* report) {
    mesh::TetMesh mesh;
    int attempts = 0;
    while (true) {
        mesh = mesh_once(cell_size);
        ++attempts;
        if (target <= 0 || attempts == kMaxTargetAttempts) break;
        const double ratio = static_cast<double>(mesh.num_tets()) / static_cast<double>(target);
        if (std::abs(ratio - 1.0) <= kTargetTolerance) break;
        cell_size *= std::cbrt(ratio);
    }
    fill_report(mesh, cell_size, attempts, report);
    if (report && target > 0)
        report->target_missed =
            std::abs(static_cast<double>(mesh.num_tets()) / static_cast<double>(target) - 1.0) > kTargetTolerance;
    return mesh;
}

// ---- label images ------------------------------------------------------------------------

/// The label's voxels as a 0/1 mask, cropped to their bounding box and padded by one voxel of
/// background on every side, so that the label's surface is closed even where it touches the
/// image border.
struct LabelMask {
    std::array<Index, 3> first{};  ///< image index of the mask's voxel (1, 1, 1)
    std::array<Index, 3> size{};   ///< mask voxels along i, j, k (the padding included)
    std::vector<unsigned char> inside;
    Index count = 0;  ///< voxels of the label

    [[nodiscard]] Index linear(Index a, Index b, Index c) const {
        return a + size[0] * (b + size[1] * c);
    }
};

LabelMask label_mask(const Image3& labels, int label, const std::string& what) {
    const auto value = static_cast<float>(label);
    std::array<Index, 3> lo = labels.size;
    std::array<Index, 3> hi{-1, -1, -1};
    Index count = 0;
    for (Index k = 0; k < labels.size[2]; ++k)
        for (Index j = 0; j < labels.size[1]; ++j)
            for (Index i = 0; i < labels.size[0]; ++i)
                if (labels.at(i, j, k) == value) {
                    ++count;
                    const std::array<Index, 3> ijk{i, j, k};
                    for (int a = 0; a < 3; ++a) {
                        lo[a] = std::min(lo[a], ijk[a]);
                        hi[a] = std::max(hi[a], ijk[a]);
                    }
                }
    if (count == 0)
        fail("{}: label {} is absent (labels present: {})", what, label, labels_present(labels));

    LabelMask mask;
    mask.count = count;
    for (int a = 0; a < 3; ++a) {
        mask.first[a] = lo[a];
        mask.size[a] = hi[a] - lo[a] + 3;
    }
    mask.inside.assign(static_cast<std::size_t>(mask.size[0] * mask.size[1] * mask.size[2]), 0);
    for (Index c = 1; c + 1 < mask.size[2]; ++c)
        for (Index b = 1; b + 1 < mask.size[1]; ++b)
            for (Index a = 1; a + 1 < mask.size[0]; ++a)
                if (labels.at(lo[0] + a - 1, lo[1] + b - 1, lo[2] + c - 1) == value)
                    mask.inside[static_cast<std::size_t>(mask.linear(a, b, c))] = 1;
    return mask;
}

/// The mask as a CGAL image (unsigned char) with voxel sizes `voxel` in CGAL's frame and a zero
/// offset: mask voxel (a, b, c) is sampled at voxel * (a, b, c).
CGAL::Image_3 cgal_image(const LabelMask& mask, const Vec3& voxel, const std::string& what) {
    _image* image = ::_createImage(static_cast<std::size_t>(mask.size[0]),
                                   static_cast<std::size_t>(mask.size[1]),
                                   static_cast<std::size_t>(mask.size[2]), 1, voxel.x(), voxel.y(),
                                   voxel.z(), 1, WK_FIXED, SGN_UNSIGNED);
    if (image == nullptr || image->data == nullptr) {
        if (image != nullptr) ::_freeImage(image);
        fail("{}: no memory for the {} x {} x {} voxel mask", what, mask.size[0], mask.size[1],
             mask.size[2]);
    }
    std::copy(mask.inside.begin(), mask.inside.end(), static_cast<unsigned char*>(image->data));
    return CGAL::Image_3(image);  // owns `image`
}

/// Segments from inside to outside the mask: for every 6-connected component, one from each of
/// its six extreme voxels (smallest and largest i, j, k) to the background neighbour beyond.
/// Their surface crossings seed Mesh_3 with points on every component (its default seeding
/// shoots random rays from the image centre and can miss small or distant components), and
/// they span all three dimensions, even for a single voxel.
std::vector<std::pair<Point, Point>> seed_segments(const LabelMask& mask, const Vec3& voxel) {
    const std::array<Index, 3> stride{1, mask.size[0], mask.size[0] * mask.size[1]};
    const auto coords = [&](Index v) {
        return std::array<Index, 3>{v % mask.size[0], (v / mask.size[0]) % mask.size[1],
                                    v / stride[2]};
    };
    const auto centre = [&](const std::array<Index, 3>& abc) {
        return Point(voxel.x() * static_cast<double>(abc[0]),
                     voxel.y() * static_cast<double>(abc[1]),
                     voxel.z() * static_cast<double>(abc[2]));
    };
    std::vector<std::pair<Point, Point>> segments;
    std::vector<unsigned char> seen(mask.inside.size(), 0);
    std::vector<Index> stack;
    for (Index start = 0; start < static_cast<Index>(mask.inside.size()); ++start) {
        if (mask.inside[static_cast<std::size_t>(start)] == 0 ||
            seen[static_cast<std::size_t>(start)] != 0)
            continue;
        // extreme[2a] has the smallest coordinate a, extreme[2a + 1] the largest.
        std::array<Index, 6> extreme;
        extreme.fill(start);
        seen[static_cast<std::size_t>(start)] = 1;
        stack.assign(1, start);
        while (!stack.empty()) {
            const Index v = stack.back();
            stack.pop_back();
            const auto abc = coords(v);
            for (int a = 0; a < 3; ++a) {
                if (abc[a] < coords(extreme[2 * a])[a]) extreme[2 * a] = v;
                if (abc[a] > coords(extreme[2 * a + 1])[a]) extreme[2 * a + 1] = v;
                // Mask voxels are never on the mask's border (padding): v +- stride is inside.
                for (const Index n : {v - stride[a], v + stride[a]}) {
                    const auto nu = static_cast<std::size_t>(n);
                    if (mask.inside[nu] != 0 && seen[nu] == 0) {
                        seen[nu] = 1;
                        stack.push_back(n);
                    }
                }
            }
        }
        for (int e = 0; e < 6; ++e) {
            const auto inner = coords(extreme[e]);
            auto outer = inner;
            outer[e / 2] += e % 2 == 0 ? -1 : 1;
            segments.emplace_back(centre(inner), centre(outer));
        }
    }
    return segments;
}

/// Inserts the surface crossings of `segments` into the complex as surface vertices.
template <typename Domain>
void insert_seeds(Complex<Domain>& c3t3, const Domain& domain, const Criteria<Domain>& criteria,
                  const std::vector<std::pair<Point, Point>>& segments) {
    auto& tr = c3t3.triangulation();
    const auto weighted = tr.geom_traits().construct_weighted_point_3_object();
    const auto intersection = domain.construct_intersection_object();
    for (const auto& [inner, outer] : segments) {
        const auto hit = intersection(Kernel::Segment_3(inner, outer));
        if (std::get<2>(hit) == 0) continue;  // no crossing (cannot happen for a 0/1 edge)
        const auto vertex = tr.insert(weighted(std::get<0>(hit)));
        c3t3.set_dimension(vertex, 2);
        c3t3.set_index(vertex, std::get<1>(hit));
    }
    // And CGAL's own initial points (rays from the centre) as make_mesh_3 would insert them:
    // six points alone may leave no facet whose dual crosses the surface, and refinement then
    // cannot start (a liver label at 2 mm did); together they also cover coplanar seeds.
    CGAL::Mesh_3::internal::init_c3t3(c3t3, domain, criteria, -1);
}

// ---- surfaces ----------------------------------------------------------------------------

/// Segments across a closed surface (CGAL's frame: x -> (x - offset) / scale), six per connected
/// component: from just outside each of its extreme vertices (smallest and largest x, y, z) to a
/// quarter of the component's extent inside along that axis; none for a single component. Mesh_3's
/// own seeding shoots rays from the bounding box's centre and missed a small ball beside a large
/// one (it was left out of the mesh, silently).
std::vector<std::pair<Point, Point>> surface_seed_segments(const mesh::SurfaceMesh& surface, const Vec3& offset,
                                                           double scale) {
    const Index n = surface.positions.rows();
    std::vector<Index> parent(static_cast<std::size_t>(n));
    for (Index v = 0; v < n; ++v) parent[static_cast<std::size_t>(v)] = v;
    const auto root = [&](Index v) {
        while (parent[static_cast<std::size_t>(v)] != v)
            v = parent[static_cast<std::size_t>(v)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(v)])];
        return v;
    };
    for (Index f = 0; f < surface.faces.rows(); ++f)
        for (int k = 1; k < 3; ++k) parent[static_cast<std::size_t>(root(surface.faces(f, k)))] = root(surface.faces(f, 0));
    std::map<Index, std::array<Index, 6>> extremes;  // component -> extreme vertices
    std::vector<char> used(static_cast<std::size_t>(n), 0);
    for (Index f = 0; f < surface.faces.rows(); ++f)
        for (int k = 0; k < 3; ++k) used[static_cast<std::size_t>(surface.faces(f, k))] = 1;
    for (Index v = 0; v < n; ++v) {
        if (!used[static_cast<std::size_t>(v)]) continue;
        auto [it, fresh] = extremes.try_emplace(root(v));
        if (fresh) it->second.fill(v);
        for (int a = 0; a < 3; ++a) {
            if (surface.positions(v, a) < surface.positions(it->second[static_cast<std::size_t>(2 * a)], a)) it->second[static_cast<std::size_t>(2 * a)] = v;
            if (surface.positions(v, a) > surface.positions(it->second[static_cast<std::size_t>(2 * a + 1)], a)) it->second[static_cast<std::size_t>(2 * a + 1)] = v;
        }
    }
    const auto cgal = [&](const Vec3& x) {
        const Vec3 y = (x - offset) / scale;
        return Point(y.x(), y.y(), y.z());
    };
    std::vector<std::pair<Point, Point>> segments;
    // One component: CGAL's rays from the centre reach it (and the meshes of single closed
    // surfaces stay as they were).
    if (extremes.size() < 2) return segments;
    for (const auto& [component, e] : extremes) {
        for (int a = 0; a < 3; ++a) {
            const double extent = surface.positions(e[static_cast<std::size_t>(2 * a + 1)], a) - surface.positions(e[static_cast<std::size_t>(2 * a)], a);
            if (!(extent > 0.0)) continue;
            for (int side = 0; side < 2; ++side) {
                const Vec3 x = surface.positions.row(e[static_cast<std::size_t>(2 * a + side)]).transpose();
                const Vec3 inward = (side == 0 ? 1.0 : -1.0) * Vec3::Unit(a);
                segments.emplace_back(cgal(x - 0.01 * extent * inward), cgal(x + 0.25 * extent * inward));
            }
        }
    }
    return segments;
}

void check_meshable(const mesh::SurfaceMesh& surface, const std::string& what) {
    std::map<std::pair<int, int>, int> faces_of_edge;
    for (Index f = 0; f < surface.num_faces(); ++f)
        for (int e = 0; e < 3; ++e) {
            const int a = surface.faces(f, e);
            const int b = surface.faces(f, (e + 1) % 3);
            ++faces_of_edge[{std::min(a, b), std::max(a, b)}];
        }
    Index boundary = 0;
    for (const auto& [edge, count] : faces_of_edge)
        if (count == 1) ++boundary;
    if (boundary > 0)
        fail(
            "{}: the surface is not closed ({} boundary edges); bcid mesh surface needs a "
            "closed surface",
            what, boundary);
    // Edges of more than two faces, inconsistent orientation, pinched vertices.
    mesh::check_closed_manifold(surface, what);
}

CgalSurface cgal_surface(const mesh::SurfaceMesh& surface, const Vec3& centre, double scale,
                         const std::string& what) {
    CgalSurface result;
    std::vector<CgalSurface::Vertex_index> vertices;
    vertices.reserve(static_cast<std::size_t>(surface.num_vertices()));
    for (Index v = 0; v < surface.num_vertices(); ++v) {
        const Vec3 q = (surface.positions.row(v).transpose() - centre) / scale;
        vertices.push_back(result.add_vertex(Point(q.x(), q.y(), q.z())));
    }
    for (Index f = 0; f < surface.num_faces(); ++f) {
        const auto vertex = [&](int k) {
            return vertices[static_cast<std::size_t>(surface.faces(f, k))];
        };
        if (result.add_face(vertex(0), vertex(1), vertex(2)) == CgalSurface::null_face())
            fail("{}: face {} cannot join the surface (non-manifold)", what, f);
    }
    return result;
}

}  // namespace

mesh::TetMesh mesh_from_labels(const Image3& labels, int label, const MeshingOptions& options,
                               const std::string& what, MeshingReport* report) {
    check_options(options, what);
    check_image(labels, what);
    check_not_background(label, what);
    const LabelMask mask = label_mask(labels, label, what);

    // CGAL's frame: the mask's voxel grid scaled so that the smallest spacing is one unit.
    // World = origin + direction * diag(spacing) * ijk with ijk = mask index + first - 1.
    const double smallest = labels.spacing.minCoeff();
    const Vec3 voxel = labels.spacing / smallest;
    Frame frame;
    frame.scale = smallest;
    frame.linear = smallest * labels.direction;
    const Vec3 first(static_cast<double>(mask.first[0] - 1), static_cast<double>(mask.first[1] - 1),
                     static_cast<double>(mask.first[2] - 1));
    frame.offset = labels.origin + labels.direction * labels.spacing.cwiseProduct(first);

    const CGAL::Image_3 image = cgal_image(mask, voxel, what);
    // CGAL's box is the grid grown by one unit on every side; its error bound on surface
    // points is relative to half the box's diagonal.
    const Vec3 extent(static_cast<double>(mask.size[0]), static_cast<double>(mask.size[1]),
                      static_cast<double>(mask.size[2]));
    const double diagonal = (voxel.cwiseProduct(extent) + Vec3::Constant(2.0)).norm();
    const LabelDomain domain = LabelDomain::create_labeled_image_mesh_domain(
        image, CGAL::parameters::relative_error_bound = 2.0 * kLabelSurfaceErrorVoxels / diagonal,
        CGAL::parameters::value_outside = 0);
    const auto segments = seed_segments(mask, voxel);
    const auto seed = [&](Complex<LabelDomain>& c3t3, const LabelDomain& d,
                          const Criteria<LabelDomain>& criteria) {
        insert_seeds(c3t3, d, criteria, segments);
    };

    const double volume = static_cast<double>(mask.count) * labels.voxel_volume();
    double cell_size = options.cell_size;
    if (cell_size == 0.0)
        cell_size = options.target_elements > 0
                        ? cell_size_for_target(volume, options.target_elements)
                        : 3.0 * smallest;
    const double initial_cell_size = cell_size;
    const auto mesh_once = [&](double cell) {
        Sizes sizes;
        sizes.cell = cell;
        // A given facet size scales with the cell size when meshing to a target count.
        sizes.facet =
            options.facet_size > 0.0 ? options.facet_size * cell / initial_cell_size : cell;
        sizes.distance = options.facet_distance > 0.0 ? options.facet_distance : 0.5 * smallest;
        return mesh_domain(domain, seed, sizes, options, frame, what);
    };
    return mesh_to_target(mesh_once, cell_size, options.target_elements, report);
}

mesh::TetMesh mesh_from_surface(const mesh::SurfaceMesh& surface, const MeshingOptions& options,
                                const std::string& what, MeshingReport* report) {
    check_options(options, what);
    mesh::check_surface(surface, what);
    check_meshable(surface, what);

    // CGAL's frame: centred on the bounding box, whose diagonal is 100 units.
    const Vec3 lo = surface.positions.colwise().minCoeff().transpose();
    const Vec3 hi = surface.positions.colwise().maxCoeff().transpose();
    const double diagonal = (hi - lo).norm();
    if (!(diagonal > 0.0)) fail("{}: the surface has no extent", what);
    Frame frame;
    frame.scale = diagonal / 100.0;
    frame.offset = 0.5 * (lo + hi);
    frame.linear = frame.scale * Mat3::Identity();

    const CgalSurface cgal = cgal_surface(surface, frame.offset, frame.scale, what);
    const SurfaceDomain domain(cgal);
    const auto segments = surface_seed_segments(surface, frame.offset, frame.scale);
    const auto seed = [&](Complex<SurfaceDomain>& c3t3, const SurfaceDomain& d,
                          const Criteria<SurfaceDomain>& criteria) {
        if (segments.empty())
            CGAL::Mesh_3::internal::init_c3t3(c3t3, d, criteria, -1);  // what make_mesh_3 does
        else
            insert_seeds(c3t3, d, criteria, segments);
    };

    double cell_size = options.cell_size;
    if (cell_size == 0.0)
        cell_size = options.target_elements > 0
                        ? cell_size_for_target(std::abs(mesh::enclosed_volume(surface)),
                                               options.target_elements)
                        : diagonal / 20.0;
    const double initial_cell_size = cell_size;
    const auto mesh_once = [&](double cell) {
        Sizes sizes;
        sizes.cell = cell;
        sizes.facet =
            options.facet_size > 0.0 ? options.facet_size * cell / initial_cell_size : cell;
        sizes.distance = options.facet_distance > 0.0 ? options.facet_distance : cell / 10.0;
        return mesh_domain(domain, seed, sizes, options, frame, what);
    };
    return mesh_to_target(mesh_once, cell_size, options.target_elements, report);
}

}  // namespace bcid::imaging

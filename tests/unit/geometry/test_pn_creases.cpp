// PN surfaces with creases (PnSurfaceOptions::crease_angle_deg): patches take the normals of
// their own side of a sharp edge, so flat faces stay flat and a curved face next to a sharp
// edge keeps its curvature without bulging over the edge.
#include <bcid/geometry/pn_surface.hpp>

#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "support/surface_meshes.hpp"

namespace bcid::geometry {
namespace {

constexpr int kSamples = 8;            // per patch edge
constexpr double kCreaseDeg = 45.0;    // the registration's default sharp angle
constexpr double kExact = 1e-15;       // m: flat patches are their triangles up to rounding
constexpr double kNormalTol = 1e-12;   // unit normals
constexpr double kBulge = 1e-4;        // m: plain PN bulges a 1 cm box by more than this
constexpr double kCurvedGain = 10.0;   // the creased side is this many times closer than flat
constexpr double kCapBulgeShare = 0.1; // plain PN's cap bulge, at least this share of the chord error
constexpr double kChange = 1e-6;       // m: a patch that takes other normals moves by more

PnSurface with_creases(const mesh::SurfaceMesh& s, double angle_deg) {
    PnSurfaceOptions o;
    o.crease_angle_deg = angle_deg;
    return PnSurface(s.positions, s.faces, o);
}

// Largest |f(position)| over a grid of barycentric samples on every face.
template <typename F>
double max_over_patches(const PnSurface& s, const F& f, Index first = 0, Index last = -1) {
    double worst = 0.0;
    for (Index face = first; face < (last < 0 ? s.num_faces() : last); ++face)
        for (int i = 0; i <= kSamples; ++i)
            for (int j = 0; i + j <= kSamples; ++j) {
                const Vec3 w(double(kSamples - i - j) / kSamples, double(i) / kSamples, double(j) / kSamples);
                worst = std::max(worst, std::abs(f(face, s.position(face, w))));
            }
    return worst;
}

// A box (the boundary of a 3 x 3 x 5 node beam): with creases at 45 degrees every patch is its
// flat triangle; with one normal per vertex the patches by the edges bulge.
TEST(PnCreases, FlatFacesOfABoxStayFlat) {
    const mesh::TetMesh beam = mesh::make_beam({3, 3, 5}, Vec3(0.01, 0.01, 0.02));
    const mesh::SurfaceMesh box = mesh::extract_boundary(beam.tets, beam.num_nodes()).compact(beam.rest_positions);
    PnSurfaceOptions flat_options;
    flat_options.kind = SurfaceKind::Flat;
    const PnSurface flat(box.positions, box.faces, flat_options), creased = with_creases(box, kCreaseDeg),
        plain(box.positions, box.faces);
    const auto off_flat = [&](const PnSurface& s) {
        double worst = 0.0;
        for (Index f = 0; f < s.num_faces(); ++f)
            for (const Vec3& w : {Vec3(1. / 3, 1. / 3, 1. / 3), Vec3(0.5, 0.5, 0.0), Vec3(0.2, 0.3, 0.5)})
                worst = std::max(worst, (s.position(f, w) - flat.position(f, w)).norm());
        return worst;
    };
    EXPECT_LT(off_flat(creased), kExact);
    EXPECT_GT(off_flat(plain), kBulge);
    // And its normals are the faces' own.
    for (Index f = 0; f < creased.num_faces(); ++f)
        EXPECT_LT((creased.normal(f, Vec3(0.2, 0.3, 0.5)) - flat.normal(f, Vec3(0.2, 0.3, 0.5))).norm(), kNormalTol);
}

// A smooth surface has no crease at 45 degrees: the same patches as without creases.
TEST(PnCreases, SmoothSurfacesAreUnchanged) {
    const mesh::SurfaceMesh sphere = test::icosphere(2, 0.04);
    const PnSurface creased = with_creases(sphere, kCreaseDeg), plain(sphere.positions, sphere.faces);
    double worst = 0.0;
    for (Index f = 0; f < creased.num_faces(); ++f)
        for (const Vec3& w : {Vec3(1. / 3, 1. / 3, 1. / 3), Vec3(0.5, 0.5, 0.0), Vec3(0.2, 0.3, 0.5)})
            worst = std::max(worst, (creased.position(f, w) - plain.position(f, w)).norm());
    EXPECT_EQ(worst, 0.0);
    // At 10 degrees its edges (about 17 degrees) are creases, and the patches change.
    const PnSurface sharp = with_creases(sphere, 10.0);
    EXPECT_GT((sharp.position(0, Vec3(1. / 3, 1. / 3, 1. / 3)) - plain.position(0, Vec3(1. / 3, 1. / 3, 1. / 3))).norm(),
              kChange);
}

// A capped cylinder (16 around, radius 1 cm): the caps stay exactly flat and the side, next to
// its sharp rims, stays on the cylinder much more closely than the flat triangles do; with one
// normal per vertex the caps bulge by a large fraction of that.
TEST(PnCreases, ACurvedSideMeetsFlatCapsAtSharpRims) {
    constexpr double radius = 0.01, height = 0.02;
    const mesh::SurfaceMesh cylinder = test::capped_cylinder(16, 3, radius, height);
    const Index side_faces = 2 * 16 * 2;  // the caps' fans come last
    PnSurfaceOptions flat_options;
    flat_options.kind = SurfaceKind::Flat;
    const PnSurface creased = with_creases(cylinder, kCreaseDeg), plain(cylinder.positions, cylinder.faces),
        flat(cylinder.positions, cylinder.faces, flat_options);
    const auto off_cylinder = [&](Index, const Vec3& p) { return std::hypot(p.x(), p.y()) - radius; };
    const auto off_caps = [&](Index, const Vec3& p) { return std::min(std::abs(p.z()), std::abs(p.z() - height)); };
    const double creased_side = max_over_patches(creased, off_cylinder, 0, side_faces);
    const double flat_side = max_over_patches(flat, off_cylinder, 0, side_faces);
    const double creased_caps = max_over_patches(creased, off_caps, side_faces);
    const double plain_caps = max_over_patches(plain, off_caps, side_faces);
    std::printf("[          ] capped cylinder: side off the cylinder: flat %.3e m, PN with creases %.3e m; "
                "caps off their planes: PN %.3e m, PN with creases %.3e m\n",
                flat_side, creased_side, plain_caps, creased_caps);
    EXPECT_LT(kCurvedGain * creased_side, flat_side);
    EXPECT_LT(creased_caps, kExact);
    EXPECT_GT(plain_caps, kCapBulgeShare * flat_side);
}

}  // namespace
}  // namespace bcid::geometry

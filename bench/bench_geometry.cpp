// Geometry benchmarks: PN surface build and update, BVH build and refit, closest-point queries
// (100k queries on a 50k-triangle torus; single thread unless the name says Batch).
#include <bcid/geometry/bvh.hpp>
#include <bcid/geometry/pn_surface.hpp>
#include <bcid/geometry/vertex_normals.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>

namespace bcid::bench {
namespace {

constexpr int kMajor = 250, kMinor = 100;                   // 2 x 250 x 100 = 50k triangles
constexpr double kMajorRadius = 0.05, kMinorRadius = 0.02;  // m
constexpr Index kQueries = 100'000;

struct Torus {
    MatX3 positions;
    MatX3i faces;
    MatX3 queries;  // points within 0.25 kMinorRadius of the surface, either side
    Torus() {
        positions.resize(kMajor * kMinor, 3);
        faces.resize(2 * kMajor * kMinor, 3);
        const auto id = [](int i, int j) { return (i % kMajor) * kMinor + (j % kMinor); };
        for (int i = 0; i < kMajor; ++i)
            for (int j = 0; j < kMinor; ++j) {
                const double a = 2 * std::numbers::pi * i / kMajor;
                const double b = 2 * std::numbers::pi * j / kMinor;
                positions.row(id(i, j))
                    << (kMajorRadius + kMinorRadius * std::cos(b)) * std::cos(a),
                    (kMajorRadius + kMinorRadius * std::cos(b)) * std::sin(a),
                    kMinorRadius * std::sin(b);
                faces.row(2 * id(i, j)) << id(i, j), id(i + 1, j), id(i + 1, j + 1);
                faces.row(2 * id(i, j) + 1) << id(i, j), id(i + 1, j + 1), id(i, j + 1);
            }
        std::mt19937 rng{0};
        std::uniform_real_distribution<double> u(0.0, 1.0), h(-0.25, 0.25);
        queries.resize(kQueries, 3);
        for (Index k = 0; k < kQueries; ++k) {
            const double a = 2 * std::numbers::pi * u(rng), b = 2 * std::numbers::pi * u(rng);
            const double r = kMinorRadius * (1.0 + h(rng));
            queries.row(k) << (kMajorRadius + r * std::cos(b)) * std::cos(a),
                (kMajorRadius + r * std::cos(b)) * std::sin(a), r * std::sin(b);
        }
    }
    // The nodes after a smooth deformation (a twist about the z axis and a radial swell).
    [[nodiscard]] MatX3 deformed() const {
        MatX3 p = positions;
        for (Index v = 0; v < p.rows(); ++v) {
            const double t = 0.2 * p(v, 2) / kMinorRadius;
            const double c = std::cos(t), s = std::sin(t);
            p.row(v) << 1.02 * (c * p(v, 0) - s * p(v, 1)), 1.02 * (s * p(v, 0) + c * p(v, 1)),
                p(v, 2);
        }
        return p;
    }
};

const Torus& torus() {
    static const Torus t;
    return t;
}

geometry::PnSurfaceOptions options_of(const benchmark::State& state) {
    geometry::PnSurfaceOptions o;
    o.kind = state.range(0) == 0 ? geometry::SurfaceKind::Pn : geometry::SurfaceKind::Flat;
    return o;
}

void BM_GeometryPnSurfaceBuild(benchmark::State& state) {
    const Torus& t = torus();
    for (auto _ : state) {
        geometry::PnSurface s(t.positions, t.faces, options_of(state));
        benchmark::DoNotOptimize(s.vertex_normals().data());
    }
    state.counters["faces"] = static_cast<double>(t.faces.rows());
}

void BM_GeometryPnSurfaceUpdate(benchmark::State& state) {
    const Torus& t = torus();
    geometry::PnSurface s(t.positions, t.faces, options_of(state));
    const MatX3 moved = t.deformed();
    bool flip = false;
    for (auto _ : state) {
        s.update(flip ? t.positions : moved);
        flip = !flip;
        benchmark::DoNotOptimize(s.vertex_normals().data());
    }
}

std::vector<geometry::Aabb> patch_boxes(const MatX3& positions, const MatX3i& faces) {
    const MatX3 n = geometry::vertex_normals(positions, faces);
    std::vector<geometry::Aabb> boxes(static_cast<size_t>(faces.rows()));
    for (Index f = 0; f < faces.rows(); ++f)
        boxes[static_cast<size_t>(f)] = geometry::patch_bounding_box(geometry::pn_patch(
            positions.row(faces(f, 0)), positions.row(faces(f, 1)), positions.row(faces(f, 2)),
            n.row(faces(f, 0)), n.row(faces(f, 1)), n.row(faces(f, 2))));
    return boxes;
}

void BM_GeometryBvhBuild(benchmark::State& state) {
    const std::vector<geometry::Aabb> boxes = patch_boxes(torus().positions, torus().faces);
    for (auto _ : state) {
        geometry::Bvh bvh(boxes);
        benchmark::DoNotOptimize(bvh.nodes().data());
    }
    state.counters["boxes"] = static_cast<double>(boxes.size());
}

void BM_GeometryBvhRefit(benchmark::State& state) {
    const std::vector<geometry::Aabb> boxes = patch_boxes(torus().positions, torus().faces);
    const std::vector<geometry::Aabb> moved = patch_boxes(torus().deformed(), torus().faces);
    geometry::Bvh bvh(boxes);
    bool flip = false;
    for (auto _ : state) {
        bvh.refit(flip ? boxes : moved);
        flip = !flip;
        benchmark::DoNotOptimize(bvh.nodes().data());
    }
}

void BM_GeometryClosestPoint100k(benchmark::State& state) {
    const Torus& t = torus();
    const geometry::PnSurface s(t.positions, t.faces, options_of(state));
    double checksum = 0.0;
    for (auto _ : state)
        for (Index k = 0; k < kQueries; ++k) {
            const geometry::ClosestPoint c = s.closest_point(t.queries.row(k));
            checksum += c.signed_distance;
        }
    benchmark::DoNotOptimize(checksum);
    state.counters["queries"] = static_cast<double>(kQueries);
    state.counters["faces"] = static_cast<double>(t.faces.rows());
    state.counters["per_query"] = benchmark::Counter(
        static_cast<double>(kQueries),
        benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_GeometryClosestPoints100kBatch(benchmark::State& state) {
    const Torus& t = torus();
    const geometry::PnSurface s(t.positions, t.faces, options_of(state));
    for (auto _ : state) {
        const std::vector<geometry::ClosestPoint> c = s.closest_points(t.queries);
        benchmark::DoNotOptimize(c.data());
    }
}

BENCHMARK(BM_GeometryPnSurfaceBuild)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("flat")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeometryPnSurfaceUpdate)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("flat")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeometryBvhBuild)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeometryBvhRefit)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeometryClosestPoint100k)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("flat")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeometryClosestPoints100kBatch)
    ->Arg(0)
    ->ArgName("flat")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace bcid::bench

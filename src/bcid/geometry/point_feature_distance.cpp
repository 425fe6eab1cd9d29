// Point-plane and point-line distances, differentiated twice by nested forward-mode automatic
// differentiation (Eigen's AutoDiffScalar): exact to rounding, checked against finite differences.
#include <bcid/geometry/point_feature_distance.hpp>

#include <unsupported/Eigen/AutoDiff>

#include <cmath>

namespace bcid::geometry {

namespace {

template <int D>
using First = Eigen::AutoDiffScalar<Eigen::Matrix<double, D, 1>>;
template <int D>
using Second = Eigen::AutoDiffScalar<Eigen::Matrix<First<D>, D, 1>>;

// The D node coordinates as second-order variables (value, unit first derivative, zero second).
template <int D>
Eigen::Matrix<Second<D>, D, 1> variables(const Eigen::Matrix<double, D, 1>& x) {
    Eigen::Matrix<Second<D>, D, 1> out;
    for (int i = 0; i < D; ++i) {
        out[i].value() = First<D>(x[i], D, i);
        out[i].derivatives().resize(D);
        for (int j = 0; j < D; ++j) out[i].derivatives()[j] = First<D>(i == j ? 1.0 : 0.0, Eigen::Matrix<double, D, 1>::Zero());
    }
    return out;
}

template <int N>
FeatureDistance<N> unpack(const Second<3 * N>& d) {
    FeatureDistance<N> out;
    out.value = d.value().value();
    for (int i = 0; i < 3 * N; ++i) {
        out.gradient[i] = d.derivatives()[i].value();
        out.hessian.row(i) = d.derivatives()[i].derivatives().transpose();
    }
    return out;
}

template <typename T>
using V3 = Eigen::Matrix<T, 3, 1>;

}  // namespace

FeatureDistance<3> point_plane_distance(const Vec3& c, const Vec3& x0, const Vec3& x1, const Vec3& x2) {
    Eigen::Matrix<double, 9, 1> x;
    x << x0, x1, x2;
    const auto v = variables<9>(x);
    using T = Second<9>;
    const V3<T> p0 = v.segment<3>(0), u = V3<T>(v.segment<3>(3)) - p0, w = V3<T>(v.segment<3>(6)) - p0;
    const V3<T> m = u.cross(w);
    const V3<T> r = c.cast<T>() - p0;
    using std::sqrt;
    T h = m.dot(r) / sqrt(m.dot(m));
    if (h.value().value() < 0.0) h = -h;
    return unpack<3>(h);
}

FeatureDistance<2> point_line_distance(const Vec3& c, const Vec3& x0, const Vec3& x1) {
    Eigen::Matrix<double, 6, 1> x;
    x << x0, x1;
    const auto v = variables<6>(x);
    using T = Second<6>;
    const V3<T> p0 = v.segment<3>(0), e = V3<T>(v.segment<3>(3)) - p0;
    const V3<T> r = c.cast<T>() - p0;
    const V3<T> m = r.cross(e);
    using std::sqrt;
    return unpack<2>(T(sqrt(m.dot(m) / e.dot(e))));
}

}  // namespace bcid::geometry

// Curved PN triangles: control net (Vlachos et al. 2001, eq. in section 3.1), evaluation,
// derivatives, normals and the linear map onto the vertex positions.
#include <bcid/geometry/pn_triangle.hpp>

#include <bcid/core/error.hpp>
#include <bcid/geometry/degenerate_triangle.hpp>

#include <algorithm>
#include <cmath>

namespace bcid::geometry {

namespace {

// Exponents (i, j, k) of (w0, w1, w2) of each control point, in PnPatch order.
constexpr int kExponents[10][3] = {{3, 0, 0}, {0, 3, 0}, {0, 0, 3}, {2, 1, 0}, {1, 2, 0},
                                   {0, 2, 1}, {0, 1, 2}, {1, 0, 2}, {2, 0, 1}, {1, 1, 1}};
// Edge control points: (control index, vertex it sits next to, vertex it points to).
constexpr int kEdgeControls[6][3] = {{3, 0, 1}, {4, 1, 0}, {5, 1, 2},
                                     {6, 2, 1}, {7, 2, 0}, {8, 0, 2}};
// A normal is unit if its length is within this of 1.
constexpr double kUnitTolerance = 1e-6;
// |P_u x P_v| below this fraction of |P_u| |P_v| leaves the true normal undefined.
constexpr double kSingularNormal = 1e-12;

// Bernstein weights 3!/(i!j!k!) w0^i w1^j w2^k of the ten control points.
std::array<double, 10> bernstein(const Vec3& w) {
    const double a = w[0], b = w[1], c = w[2];
    return {a * a * a,     b * b * b,     c * c * c,     3 * a * a * b, 3 * a * b * b,
            3 * b * b * c, 3 * b * c * c, 3 * a * c * c, 3 * a * a * c, 6 * a * b * c};
}

// Unit mid-edge coefficient of the quadratic normal field (Vlachos et al. 2001, section 3.2).
Vec3 mid_edge_normal(const Vec3& pi, const Vec3& pj, const Vec3& ni, const Vec3& nj) {
    const Vec3 d = pj - pi;
    const double v = 2.0 * d.dot(ni + nj) / d.squaredNorm();
    const Vec3 h = ni + nj - v * d;
    const double length = h.norm();
    return length > 0.0 ? Vec3(h / length) : Vec3::Zero();  // opposite normals: no mid term
}

}  // namespace

PnPatch pn_patch(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& n0, const Vec3& n1,
                 const Vec3& n2) {
    if (is_degenerate_triangle(p0, p1, p2))
        fail("PN patch of a degenerate triangle (area {:.3g} m^2) is undefined",
             triangle_area(p0, p1, p2));
    const Vec3* n[3] = {&n0, &n1, &n2};
    for (int a = 0; a < 3; ++a)
        if (!(std::abs(n[a]->norm() - 1.0) <= kUnitTolerance))
            fail("PN patch: normal n{} has length {:.6g}, not 1", a, n[a]->norm());
    const Vec3* p[3] = {&p0, &p1, &p2};
    PnPatch patch;
    for (int a = 0; a < 3; ++a) patch.control[static_cast<size_t>(a)] = *p[a];
    Vec3 edge_sum = Vec3::Zero();
    for (const auto& e : kEdgeControls) {
        const Vec3& pa = *p[e[1]];
        const Vec3& pb = *p[e[2]];
        const Vec3& na = *n[e[1]];
        // One third along the edge, projected onto the tangent plane of the nearer vertex.
        const Vec3 b = (2.0 * pa + pb - (pb - pa).dot(na) * na) / 3.0;
        patch.control[static_cast<size_t>(e[0])] = b;
        edge_sum += b;
    }
    const Vec3 E = edge_sum / 6.0;
    const Vec3 V = (p0 + p1 + p2) / 3.0;
    patch.control[9] = E + 0.5 * (E - V);
    return patch;
}

Vec3 patch_position(const PnPatch& patch, const Vec3& w) {
    const std::array<double, 10> B = bernstein(w);
    Vec3 x = Vec3::Zero();
    for (size_t c = 0; c < 10; ++c) x += B[c] * patch.control[c];
    return x;
}

PatchJet patch_jet(const PnPatch& patch, const Vec3& w) {
    const auto& c = patch.control;
    const double a = w[0], b = w[1], g = w[2];
    // Partial derivatives with respect to the homogeneous weights (w0, w1, w2).
    const Vec3 d0 = 3 * (c[0] * a * a + c[3] * 2 * a * b + c[4] * b * b + c[7] * g * g +
                         c[8] * 2 * a * g + c[9] * 2 * b * g);
    const Vec3 d1 = 3 * (c[1] * b * b + c[3] * a * a + c[4] * 2 * a * b + c[5] * 2 * b * g +
                         c[6] * g * g + c[9] * 2 * a * g);
    const Vec3 d2 = 3 * (c[2] * g * g + c[5] * b * b + c[6] * 2 * b * g + c[7] * 2 * a * g +
                         c[8] * a * a + c[9] * 2 * a * b);
    const Vec3 d00 = 6 * (c[0] * a + c[3] * b + c[8] * g);
    const Vec3 d11 = 6 * (c[4] * a + c[1] * b + c[5] * g);
    const Vec3 d22 = 6 * (c[7] * a + c[6] * b + c[2] * g);
    const Vec3 d01 = 6 * (c[3] * a + c[4] * b + c[9] * g);
    const Vec3 d02 = 6 * (c[8] * a + c[9] * b + c[7] * g);
    const Vec3 d12 = 6 * (c[9] * a + c[5] * b + c[6] * g);
    PatchJet jet;
    jet.position = patch_position(patch, w);
    // Chain rule for w0 = 1 - u - v.
    jet.du = d1 - d0;
    jet.dv = d2 - d0;
    jet.duu = d11 - 2 * d01 + d00;
    jet.duv = d12 - d01 - d02 + d00;
    jet.dvv = d22 - 2 * d02 + d00;
    return jet;
}

Vec3 patch_normal(const PnPatch& patch, const Vec3& w) {
    const PatchJet jet = patch_jet(patch, w);
    const Vec3 n = jet.du.cross(jet.dv);
    const double length = n.norm();
    if (!(length > kSingularNormal * jet.du.norm() * jet.dv.norm())) return Vec3::Zero();
    return n / length;
}

Vec3 pn_quadratic_normal(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& n0,
                         const Vec3& n1, const Vec3& n2, const Vec3& w) {
    // n(w) = n200 w0^2 + n020 w1^2 + n002 w2^2 + n110 w0 w1 + n011 w1 w2 + n101 w0 w2 (the
    // paper's form: mixed terms without the factor 2), then normalised.
    const Vec3 n = n0 * w[0] * w[0] + n1 * w[1] * w[1] + n2 * w[2] * w[2] +
                   mid_edge_normal(p0, p1, n0, n1) * w[0] * w[1] +
                   mid_edge_normal(p1, p2, n1, n2) * w[1] * w[2] +
                   mid_edge_normal(p2, p0, n2, n0) * w[2] * w[0];
    const double length = n.norm();
    return length > kSingularNormal ? Vec3(n / length) : Vec3::Zero();
}

std::array<Mat3, 3> pn_position_weights(const Vec3& n0, const Vec3& n1, const Vec3& n2,
                                        const Vec3& w) {
    const std::array<double, 10> B = bernstein(w);
    // W_a = alpha[a] I + sum_b gamma[a][b] n_b n_b^T.
    double alpha[3] = {B[0], B[1], B[2]};
    double gamma[3][3] = {};
    for (const auto& e : kEdgeControls) {
        // b = (2 p_a + p_b - n_a n_a^T (p_b - p_a)) / 3.
        const double beta = B[static_cast<size_t>(e[0])];
        const int a = e[1], b = e[2];
        alpha[a] += beta * 2.0 / 3.0;
        gamma[a][a] += beta / 3.0;
        alpha[b] += beta / 3.0;
        gamma[b][a] -= beta / 3.0;
    }
    // b111 = 3/2 E - 1/2 V gives W_a = (4 I + 2 n_a n_a^T - n_b n_b^T - n_c n_c^T) / 12.
    for (int a = 0; a < 3; ++a) {
        alpha[a] += B[9] * 4.0 / 12.0;
        for (int b = 0; b < 3; ++b) gamma[a][b] += B[9] * (a == b ? 2.0 : -1.0) / 12.0;
    }
    const Mat3 nn[3] = {n0 * n0.transpose(), n1 * n1.transpose(), n2 * n2.transpose()};
    std::array<Mat3, 3> W;
    for (int a = 0; a < 3; ++a)
        W[static_cast<size_t>(a)] = alpha[a] * Mat3::Identity() + gamma[a][0] * nn[0] +
                                    gamma[a][1] * nn[1] + gamma[a][2] * nn[2];
    return W;
}

double patch_bulge(const PnPatch& patch) {
    const auto& c = patch.control;
    double bulge = 0.0;
    for (size_t k = 3; k < 10; ++k) {
        const Vec3 flat =
            (kExponents[k][0] * c[0] + kExponents[k][1] * c[1] + kExponents[k][2] * c[2]) / 3.0;
        bulge = std::max(bulge, (c[k] - flat).norm());
    }
    return bulge;
}

Aabb patch_bounding_box(const PnPatch& patch) {
    Aabb box;
    for (const Vec3& c : patch.control) box.expand(c);
    return box;
}

}  // namespace bcid::geometry

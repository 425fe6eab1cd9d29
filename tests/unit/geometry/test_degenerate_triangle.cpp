#include <bcid/geometry/degenerate_triangle.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <limits>
#include <string>

namespace bcid::geometry {
namespace degenerate_triangle_test {
namespace {

constexpr double kTol = 1e-15;

// Two triangles of the unit square in the z = 0 plane.
struct Square {
    MatX3 positions{4, 3};
    MatX3i faces{2, 3};
    Square() {
        positions << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
        faces << 0, 1, 2, 0, 2, 3;
    }
};

// The message of the bcid::Error thrown by f, or "" if none.
template <typename F>
std::string error_of(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(DegenerateTriangle, AreaAndDegeneracy) {
    EXPECT_NEAR(triangle_area(Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 3, 0)), 3.0, kTol);
    EXPECT_FALSE(is_degenerate_triangle(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1e-6, 0)));
    EXPECT_TRUE(is_degenerate_triangle(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)));
    EXPECT_TRUE(is_degenerate_triangle(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 1e-14, 0)));
    EXPECT_TRUE(is_degenerate_triangle(Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(1, 1, 1)));
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(is_degenerate_triangle(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, nan, 0)));
}

TEST(DegenerateTriangle, ValidSurfacePasses) {
    const Square s;
    EXPECT_NO_THROW(check_triangles(s.positions, s.faces));
}

TEST(DegenerateTriangle, ErrorsNameTheTriangle) {
    {
        Square s;
        s.faces(1, 2) = 0;  // repeated vertex
        EXPECT_NE(error_of([&] { check_triangles(s.positions, s.faces); }).find("triangle 1"),
                  std::string::npos);
    }
    {
        Square s;
        s.positions.row(3) << 0.5, 0.5, 0.0;  // on the diagonal: triangle 1 is flat
        const std::string m = error_of([&] { check_triangles(s.positions, s.faces); });
        EXPECT_NE(m.find("triangle 1"), std::string::npos);
        EXPECT_NE(m.find("zero area"), std::string::npos);
    }
    {
        Square s;
        s.positions.row(1) = s.positions.row(0);  // coincident vertices: triangle 0 collapses
        EXPECT_NE(error_of([&] { check_triangles(s.positions, s.faces); }).find("triangle 0"),
                  std::string::npos);
    }
    {
        Square s;
        s.positions(3, 1) = std::numeric_limits<double>::quiet_NaN();
        const std::string m = error_of([&] { check_triangles(s.positions, s.faces); });
        EXPECT_NE(m.find("triangle 1"), std::string::npos);
        EXPECT_NE(m.find("non-finite"), std::string::npos);
    }
    {
        Square s;
        s.faces(0, 1) = 7;
        EXPECT_NE(error_of([&] { check_triangles(s.positions, s.faces); }).find("triangle 0"),
                  std::string::npos);
    }
    EXPECT_THROW(check_triangles(MatX3(0, 3), MatX3i(0, 3)), Error);
}

}  // namespace
}  // namespace degenerate_triangle_test
}  // namespace bcid::geometry

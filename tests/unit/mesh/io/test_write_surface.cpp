// Tests of write_surface and write_point_cloud: round trips, named arrays, failures.
#include <bcid/mesh/io/read_surface.hpp>
#include <bcid/mesh/io/write_surface.hpp>

#include "io_test_support.hpp"

#include <gtest/gtest.h>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>

namespace bcid::mesh::io::test {
namespace write_surface_test {
namespace {

constexpr double kDoubleTolerance = 1e-12;  // m, formats that store Float64
constexpr double kFloatRelative = 1e-6;     // relative, formats that store Float32

struct SurfaceFormat {
    const char* extension;
    bool float32;             // the reader or the format stores single precision
    bool keeps_vertex_order;  // STL stores corners per facet; the reader renumbers them
    friend void PrintTo(const SurfaceFormat& f, std::ostream* os) { *os << f.extension; }
};

class WriteSurfaceRoundTrip : public ::testing::TestWithParam<SurfaceFormat> {};

TEST_P(WriteSurfaceRoundTrip, OctahedronComesBack) {
    TempDir dir;
    const SurfaceMesh surface = octahedron();
    const fs::path path = dir / (std::string("octahedron") + GetParam().extension);
    write_surface(path, surface);
    const SurfaceMesh back = read_surface(path);
    ASSERT_EQ(back.num_vertices(), surface.num_vertices());
    ASSERT_EQ(back.num_faces(), surface.num_faces());
    if (GetParam().keeps_vertex_order) {
        EXPECT_EQ(back.faces, surface.faces);
    }
    const double scale = surface.positions.cwiseAbs().maxCoeff();
    const double tolerance = GetParam().float32 ? kFloatRelative * scale : kDoubleTolerance;
    // Compare corner by corner, which holds whatever the vertex numbering.
    for (Index f = 0; f < surface.num_faces(); ++f)
        for (int a = 0; a < 3; ++a)
            EXPECT_LE(
                (back.positions.row(back.faces(f, a)) - surface.positions.row(surface.faces(f, a)))
                    .cwiseAbs()
                    .maxCoeff(),
                tolerance)
                << "triangle " << f << " corner " << a;
    EXPECT_NO_THROW(check_closed_manifold(back, path.string()));
}

INSTANTIATE_TEST_SUITE_P(
    WriteSurface, WriteSurfaceRoundTrip,
    ::testing::Values(SurfaceFormat{".stl", true, false}, SurfaceFormat{".obj", true, true},
                      SurfaceFormat{".ply", true, true}, SurfaceFormat{".vtp", false, true},
                      SurfaceFormat{".vtu", false, true}),
    [](const auto& test_info) { return std::string(test_info.param.extension + 1); });

vtkSmartPointer<vtkPolyData> read_vtp(const fs::path& path) {
    auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
    const std::string name = path.string();
    reader->SetFileName(name.c_str());
    reader->Update();
    return reader->GetOutput();
}

void expect_array(vtkDataSetAttributes* data, const DataArray& expected, int vtk_type) {
    vtkDataArray* array = data->GetArray(expected.name.c_str());
    ASSERT_NE(array, nullptr) << expected.name;
    EXPECT_EQ(array->GetDataType(), vtk_type) << expected.name;
    ASSERT_EQ(array->GetNumberOfTuples(), expected.values.rows());
    ASSERT_EQ(array->GetNumberOfComponents(), expected.values.cols());
    for (Index i = 0; i < expected.values.rows(); ++i)
        for (Index k = 0; k < expected.values.cols(); ++k)
            EXPECT_EQ(array->GetComponent(i, static_cast<int>(k)), expected.values(i, k));
}

TEST(WriteSurface, VtpKeepsArrayNamesTypesAndValues) {
    TempDir dir;
    const SurfaceMesh surface = octahedron();
    MeshArrays arrays;
    arrays.point_arrays.push_back({"distance", surface.positions.rowwise().norm(), false});
    arrays.cell_arrays.push_back({"normal", MatX::Random(surface.num_faces(), 3), false});
    arrays.cell_arrays.push_back({"patch", MatX::Constant(surface.num_faces(), 1, 7.0), true});
    write_surface(dir / "arrays.vtp", surface, arrays);
    const vtkSmartPointer<vtkPolyData> poly = read_vtp(dir / "arrays.vtp");
    ASSERT_EQ(poly->GetNumberOfPoints(), surface.num_vertices());
    EXPECT_EQ(poly->GetPoints()->GetDataType(), VTK_DOUBLE);
    EXPECT_EQ(poly->GetNumberOfPolys(), surface.num_faces());
    expect_array(poly->GetPointData(), arrays.point_arrays[0], VTK_DOUBLE);
    expect_array(poly->GetCellData(), arrays.cell_arrays[0], VTK_DOUBLE);
    expect_array(poly->GetCellData(), arrays.cell_arrays[1], VTK_INT);
}

TEST(WritePointCloud, WritesOneVertexPerPointWithArrays) {
    TempDir dir;
    const MatX3 points = octahedron().positions;
    const std::vector<DataArray> arrays{{"error", points.rowwise().norm(), false},
                                        {"landmark", MatX(VecX::LinSpaced(6, 0.0, 5.0)), true}};
    write_point_cloud(dir / "landmarks.vtp", points, arrays);
    const vtkSmartPointer<vtkPolyData> poly = read_vtp(dir / "landmarks.vtp");
    ASSERT_EQ(poly->GetNumberOfPoints(), points.rows());
    EXPECT_EQ(poly->GetNumberOfVerts(), points.rows());
    EXPECT_EQ(poly->GetNumberOfPolys(), 0);
    for (Index i = 0; i < points.rows(); ++i) {
        double p[3];
        poly->GetPoint(i, p);
        EXPECT_EQ(Vec3(p[0], p[1], p[2]), points.row(i).transpose());
    }
    expect_array(poly->GetPointData(), arrays[0], VTK_DOUBLE);
    expect_array(poly->GetPointData(), arrays[1], VTK_INT);
    // A point cloud has no triangles, which read_surface says.
    BCID_EXPECT_IO_ERROR(read_surface(dir / "landmarks.vtp"), "landmarks.vtp", "no triangles");
}

TEST(WriteSurface, RejectsBadArraysPathsAndExtensions) {
    TempDir dir;
    const SurfaceMesh surface = octahedron();
    MeshArrays arrays;
    arrays.point_arrays.push_back({"distance", MatX::Zero(surface.num_faces(), 1), false});
    BCID_EXPECT_IO_ERROR(write_surface(dir / "bad.vtp", surface, arrays), "bad.vtp", "'distance'");
    BCID_EXPECT_IO_ERROR(write_point_cloud(dir / "cloud.stl", surface.positions, {}), "cloud.stl",
                         ".vtp");
    BCID_EXPECT_IO_ERROR(write_surface(dir / "surface.off", surface), "surface.off", ".stl");
    BCID_EXPECT_IO_ERROR(write_surface(dir / "absent/surface.stl", surface), "surface.stl",
                         "does not exist");
    BCID_EXPECT_IO_ERROR(write_surface("/proc/bcid_surface.ply", surface), "bcid_surface.ply",
                         "not writable");
    EXPECT_TRUE(fs::is_empty(dir.path()));
}

}  // namespace
}  // namespace write_surface_test
}  // namespace bcid::mesh::io::test

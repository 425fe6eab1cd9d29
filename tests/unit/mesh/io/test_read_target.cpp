// Tests of read_target: imperfect surfaces read as they are, point clouds from text tables and
// vertex-only VTK files (with and without normals), and the errors that name file and line.
#include <bcid/mesh/io/read_target.hpp>
#include <bcid/mesh/io/write_mesh.hpp>
#include <bcid/mesh/io/write_surface.hpp>

#include "io_test_support.hpp"

#include <gtest/gtest.h>

#include <vtkDoubleArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataWriter.h>

#include <cmath>
#include <random>
#include <string>
#include <tuple>

namespace bcid::mesh::io::test {
namespace read_target_test {
namespace {

constexpr double kExactTolerance = 1e-15;  // m, round trips of %.17g decimals
constexpr double kUnitTolerance = 1e-15;   // |n| - 1 after normalisation
constexpr double kFloatRelative = 1e-6;    // relative, readers that store single precision

// `n` points on a sphere of radius 3 cm with their outward normals (seeded).
std::pair<MatX3, MatX3> sphere_points(Index n) {
    std::mt19937 rng{0};
    std::normal_distribution<double> gauss;
    MatX3 points(n, 3), normals(n, 3);
    for (Index i = 0; i < n; ++i) {
        const Vec3 d = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
        normals.row(i) = d.transpose();
        points.row(i) = 0.03 * d.transpose();
    }
    return {points, normals};
}

// One point per line, fields joined by `separator`, normals (scaled by `scale`) if given.
std::string table(const MatX3& points, const MatX3& normals, const std::string& separator,
                  double scale = 1.0) {
    std::string text;
    for (Index i = 0; i < points.rows(); ++i) {
        text += fmt::format("{:.17g}{}{:.17g}{}{:.17g}", points(i, 0), separator, points(i, 1),
                            separator, points(i, 2));
        if (normals.rows() > 0)
            text += fmt::format("{}{:.17g}{}{:.17g}{}{:.17g}", separator, scale * normals(i, 0),
                                separator, scale * normals(i, 1), separator, scale * normals(i, 2));
        text += "\n";
    }
    return text;
}

TEST(ReadTarget, XyzRoundTripWithoutNormals) {
    TempDir dir;
    const auto [points, normals] = sphere_points(50);
    write_text(dir / "cloud.xyz", table(points, MatX3(0, 3), " "));
    const TargetInput target = read_target(dir / "cloud.xyz");
    EXPECT_TRUE(target.is_point_cloud());
    EXPECT_EQ(target.faces.rows(), 0);
    EXPECT_EQ(target.normals.rows(), 0);
    ASSERT_EQ(target.positions.rows(), 50);
    EXPECT_LE((target.positions - points).cwiseAbs().maxCoeff(), kExactTolerance);
}

TEST(ReadTarget, XyzWithNormalsMakesThemUnitAndScalesPositions) {
    TempDir dir;
    const auto [points, normals] = sphere_points(40);
    write_text(dir / "cloud.xyz", table(points * 1000.0, normals, "\t", 2.5));  // mm
    const TargetInput target = read_target(dir / "cloud.xyz", LengthUnit::Millimetre);
    ASSERT_EQ(target.normals.rows(), 40);
    EXPECT_LE((target.positions - points).cwiseAbs().maxCoeff(), 1e3 * kExactTolerance);
    EXPECT_LE((target.normals - normals).cwiseAbs().maxCoeff(), kUnitTolerance * 4);
    EXPECT_LE((target.normals.rowwise().norm().array() - 1.0).abs().maxCoeff(), kUnitTolerance * 4);
    EXPECT_EQ(target.zero_normals, 0);
}

TEST(ReadTarget, CsvWithHeaderCommentsBlankLinesAndMixedSeparators) {
    TempDir dir;
    const auto [points, normals] = sphere_points(12);
    std::string text = "# exported by a sensor\r\nx,y,z,nx,ny,nz\r\n\r\n";
    const std::string body = table(points, normals, ", ");
    // Semicolons on some lines, a trailing comment, Windows line ends.
    size_t line = 0;
    for (size_t begin = 0; begin < body.size(); ++line) {
        const size_t end = body.find('\n', begin);
        std::string row = body.substr(begin, end - begin);
        if (line % 3 == 1)
            for (char& c : row)
                if (c == ',') c = ';';
        text += row + (line == 4 ? "  # a remark\r\n" : "\r\n");
        if (line == 6) text += "   \r\n";
        begin = end + 1;
    }
    write_text(dir / "cloud.csv", text);
    const TargetInput target = read_target(dir / "cloud.csv");
    ASSERT_EQ(target.positions.rows(), 12);
    ASSERT_EQ(target.normals.rows(), 12);
    EXPECT_LE((target.positions - points).cwiseAbs().maxCoeff(), kExactTolerance);
    EXPECT_LE((target.normals - normals).cwiseAbs().maxCoeff(), 4 * kUnitTolerance);
}

// A header that names the columns says which are which, in any order among others (colours,
// intensity), which are left out and listed; CloudCompare's "//X" is read as "x".
TEST(ReadTarget, HeaderNamesTheColumnsInAnyOrderAndTheOthersAreLeftOut) {
    TempDir dir;
    const auto [points, normals] = sphere_points(15);
    std::string text = "//R;Nz;X;G;nx;Y;B;NY;Z\n";
    for (Index i = 0; i < points.rows(); ++i)
        text += fmt::format("{};{:.17g};{:.17g};{};{:.17g};{:.17g};{};{:.17g};{:.17g}\n", 10 + i, normals(i, 2),
                            points(i, 0), 200, normals(i, 0), points(i, 1), 255 - i, normals(i, 1), points(i, 2));
    write_text(dir / "scan.csv", text);
    const TargetInput target = read_target(dir / "scan.csv");
    ASSERT_EQ(target.positions.rows(), 15);
    ASSERT_EQ(target.normals.rows(), 15);
    EXPECT_LE((target.positions - points).cwiseAbs().maxCoeff(), kExactTolerance);
    EXPECT_LE((target.normals - normals).cwiseAbs().maxCoeff(), 4 * kUnitTolerance);
    EXPECT_EQ(target.ignored_columns, (std::vector<std::string>{"//R", "G", "B"}));
    // Without normal columns: no normals; a named x y z with six columns is not read as normals,
    // whether the names are bare or quoted as a CSV writer quotes them.
    const MatX3& xyz = points;  // a lambda cannot capture a structured binding (clang 14)
    const auto with_colours = [&xyz](const std::string& header, const std::string& separator) {
        std::string table_text = header + "\n";
        for (Index i = 0; i < xyz.rows(); ++i)
            table_text += fmt::format("{:.17g}{}{:.17g}{}{:.17g}{}12{}34{}56\n", xyz(i, 0), separator, xyz(i, 1),
                                      separator, xyz(i, 2), separator, separator, separator);
        return table_text;
    };
    const std::string colours = with_colours("x y z r g b", " ");
    for (const auto& [name, contents, ignored] :
         {std::tuple{"colours.xyz", colours, std::vector<std::string>{"r", "g", "b"}},
          std::tuple{"quoted.csv", with_colours("\"x\",\"y\",\"z\",\"r\",\"g\",\"b\"", ","),
                     std::vector<std::string>{"\"r\"", "\"g\"", "\"b\""}}}) {
        write_text(dir / name, contents);
        const TargetInput plain = read_target(dir / name);
        EXPECT_EQ(plain.normals.rows(), 0) << name;
        EXPECT_LE((plain.positions - points).cwiseAbs().maxCoeff(), kExactTolerance) << name;
        EXPECT_EQ(plain.ignored_columns, ignored) << name;
    }
    // pandas' to_csv writes its unnamed index as a first column with an empty name: ",x,y,z".
    for (const std::string header : {",x,y,z", " ,\"x\",\"y\",\"z\"", ";X;Y;Z", "\tx\ty\tz"}) {
        const char separator = header.find(';') != std::string::npos   ? ';'
                               : header.find('\t') != std::string::npos ? '\t'
                                                                        : ',';
        std::string indexed = header + "\n";
        for (Index i = 0; i < points.rows(); ++i)
            indexed += fmt::format("{}{}{:.17g}{}{:.17g}{}{:.17g}\n", i, separator, points(i, 0), separator,
                                   points(i, 1), separator, points(i, 2));
        write_text(dir / "indexed.csv", indexed);
        const TargetInput frame = read_target(dir / "indexed.csv");
        EXPECT_EQ(frame.normals.rows(), 0) << header;
        EXPECT_LE((frame.positions - points).cwiseAbs().maxCoeff(), kExactTolerance) << header;
        EXPECT_EQ(frame.ignored_columns, std::vector<std::string>{"(unnamed)"}) << header;
    }
    // A header indented by a tab, with as many names as the data have columns, is read as it is.
    std::string indented = "\tx\ty\tz\n";
    for (Index i = 0; i < points.rows(); ++i)
        indented += fmt::format("{:.17g}\t{:.17g}\t{:.17g}\n", points(i, 0), points(i, 1), points(i, 2));
    write_text(dir / "indented.xyz", indented);
    const TargetInput tabbed = read_target(dir / "indented.xyz");
    EXPECT_LE((tabbed.positions - points).cwiseAbs().maxCoeff(), kExactTolerance);
    EXPECT_TRUE(tabbed.ignored_columns.empty());
    // A line short of the header's columns is named.
    write_text(dir / "short.xyz", colours + "0.1 0.2 0.3 1 2\n");
    BCID_EXPECT_IO_ERROR(read_target(dir / "short.xyz"), dir / "short.xyz", "line 17: 5 fields, but the header names 6");
}

// Six columns without a header are x y z nx ny nz, but colours are not taken for normals: the
// three last columns never negative and not of unit length are refused, naming the line.
TEST(ReadTarget, ColoursWithoutAHeaderAreNotTakenForNormals) {
    TempDir dir;
    const auto [points, normals] = sphere_points(20);
    std::string text;
    for (Index i = 0; i < points.rows(); ++i)
        text += fmt::format("{:.17g} {:.17g} {:.17g} {} {} {}\n", points(i, 0), points(i, 1), points(i, 2),
                            i == 0 ? 0 : 3 * i, 128, 255 - i);
    write_text(dir / "rgb.xyz", text);
    BCID_EXPECT_IO_ERROR(read_target(dir / "rgb.xyz"), dir / "rgb.xyz",
                         "line 1: columns 4 to 6 are never negative and not of unit length: colours");
    // Normals of any sign and length are normals (made unit), as are unit ones all positive.
    write_text(dir / "scaled.xyz", table(points, normals, " ", 3.0));
    EXPECT_EQ(read_target(dir / "scaled.xyz").normals.rows(), 20);
    write_text(dir / "octant.xyz", table(points, normals.cwiseAbs(), " "));
    EXPECT_EQ(read_target(dir / "octant.xyz").normals.rows(), 20);
}

TEST(ReadTarget, ZeroNormalsDropTheFileNormals) {
    TempDir dir;
    auto [points, normals] = sphere_points(20);
    normals.row(7).setZero();
    normals.row(11).setZero();
    write_text(dir / "cloud.xyz", table(points, normals, " "));
    const TargetInput target = read_target(dir / "cloud.xyz");
    EXPECT_EQ(target.positions.rows(), 20);
    EXPECT_EQ(target.normals.rows(), 0);
    EXPECT_EQ(target.zero_normals, 2);
}

TEST(ReadTarget, RejectsMalformedTables) {
    TempDir dir;
    const auto [points, normals] = sphere_points(20);
    const std::string good = table(points, MatX3(0, 3), " ");
    write_text(dir / "word.xyz", good + "1 2 three\n");
    BCID_EXPECT_IO_ERROR(read_target(dir / "word.xyz"), dir / "word.xyz", "line 21: 'three'");
    write_text(dir / "four.xyz", "1 2 3\n" + good.substr(0, good.find('\n')) + " 4\n" + good);
    BCID_EXPECT_IO_ERROR(read_target(dir / "four.xyz"), dir / "four.xyz", "line 2: 4 fields");
    write_text(dir / "mixed.csv", good + table(points.topRows(2), normals.topRows(2), ","));
    BCID_EXPECT_IO_ERROR(read_target(dir / "mixed.csv"), dir / "mixed.csv",
                         "line 21: 6 fields, but line 1 has 3");
    write_text(dir / "nan.xyz", good + "0.1 nan 0.2\n");
    BCID_EXPECT_IO_ERROR(read_target(dir / "nan.xyz"), dir / "nan.xyz", "line 21: non-finite");
    write_text(dir / "inf.csv", "0.1,0.2,-inf\n" + good);
    BCID_EXPECT_IO_ERROR(read_target(dir / "inf.csv"), dir / "inf.csv", "line 1: non-finite");
    write_text(dir / "normal.xyz", "1 2 3 0 nan 1\n" + table(points, normals, " "));
    BCID_EXPECT_IO_ERROR(read_target(dir / "normal.xyz"), dir / "normal.xyz",
                         "line 1: non-finite value 'nan'");
    // A header is only allowed first.
    write_text(dir / "late.csv", good + "x,y,z\n");
    BCID_EXPECT_IO_ERROR(read_target(dir / "late.csv"), dir / "late.csv", "line 21: 'x'");
}

TEST(ReadTarget, RejectsEmptyTinyMissingAndUnknownFiles) {
    TempDir dir;
    write_text(dir / "empty.xyz", "");
    BCID_EXPECT_IO_ERROR(read_target(dir / "empty.xyz"), dir / "empty.xyz", "no points");
    write_text(dir / "comments.csv", "# nothing\nx,y,z\n\n");
    BCID_EXPECT_IO_ERROR(read_target(dir / "comments.csv"), dir / "comments.csv", "no points");
    const auto [points, normals] = sphere_points(9);
    write_text(dir / "nine.xyz", table(points, normals, " "));
    BCID_EXPECT_IO_ERROR(read_target(dir / "nine.xyz"), dir / "nine.xyz", "at least 10");
    BCID_EXPECT_IO_ERROR(read_target(dir / "absent.xyz"), dir / "absent.xyz", "no such file");
    BCID_EXPECT_IO_ERROR(read_target(dir / "absent.stl"), dir / "absent.stl", "no such file");
    write_text(dir / "cloud.txt", table(points, normals, " "));
    BCID_EXPECT_IO_ERROR(read_target(dir / "cloud.txt"), dir / "cloud.txt",
                         "unknown target extension '.txt'");
}

TEST(ReadTarget, ReadsAnInconsistentNonManifoldObjAsItIs) {
    // A tetrahedron with one face reversed, one face twice and a fin on edge (0, 1).
    TempDir dir;
    write_text(dir / "bad.obj",
               "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 0.5 -0.5 0.1\n"
               "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 4 3\nf 2 3 4\nf 1 2 5\n");
    const TargetInput target = read_target(dir / "bad.obj", LengthUnit::Centimetre);
    EXPECT_FALSE(target.is_point_cloud());
    EXPECT_EQ(target.positions.rows(), 5);
    ASSERT_EQ(target.faces.rows(), 6);
    EXPECT_EQ(target.faces.row(3), Eigen::RowVector3i(1, 3, 2));
    EXPECT_NEAR(target.positions(1, 0), 0.01, kFloatRelative * 0.01);
    EXPECT_EQ(target.normals.rows(), 0);
}

TEST(ReadTarget, SurfacesKeepTheirTrianglesAndNoPerCornerNormals) {
    TempDir dir;
    // OBJ normals indexed per corner: VTK splits the corners, which are merged back.
    write_text(dir / "quad.obj",
               "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\n"
               "f 1//1 2//1 3//1\nf 1//1 3//1 4//1\n");
    write_surface(dir / "octahedron.stl", octahedron());
    for (const auto& [file, vertices, triangles] :
         {std::tuple{"quad.obj", 4, 2}, std::tuple{"octahedron.stl", 6, 8}}) {
        const TargetInput target = read_target(dir / file);
        EXPECT_EQ(target.positions.rows(), vertices) << file;
        EXPECT_EQ(target.faces.rows(), triangles) << file;
        EXPECT_EQ(target.normals.rows(), 0) << file;
    }
}

TEST(ReadTarget, PlyVerticesWithNormalsAreAPointCloud) {
    TempDir dir;
    const auto [points, normals] = sphere_points(15);
    std::string text = fmt::format(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty double x\nproperty double y\n"
        "property double z\nproperty double nx\nproperty double ny\nproperty double nz\n"
        "end_header\n",
        points.rows());
    text += table(points, normals, " ", 3.0);
    write_text(dir / "cloud.ply", text);
    const TargetInput target = read_target(dir / "cloud.ply");
    EXPECT_TRUE(target.is_point_cloud());
    ASSERT_EQ(target.positions.rows(), 15);
    ASSERT_EQ(target.normals.rows(), 15);
    EXPECT_LE((target.positions - points).cwiseAbs().maxCoeff(), kFloatRelative * 0.03);
    EXPECT_LE((target.normals - normals).cwiseAbs().maxCoeff(), kFloatRelative);
}

TEST(ReadTarget, VtpPointCloudWithANormalsArray) {
    TempDir dir;
    const auto [points, normals] = sphere_points(30);
    write_point_cloud(dir / "cloud.vtp", points, {{"Normals", MatX(2.0 * normals), false}});
    const TargetInput target = read_target(dir / "cloud.vtp", LengthUnit::Metre);
    EXPECT_TRUE(target.is_point_cloud());
    ASSERT_EQ(target.normals.rows(), 30);
    EXPECT_LE((target.positions - points).cwiseAbs().maxCoeff(), kExactTolerance);
    EXPECT_LE((target.normals - normals).cwiseAbs().maxCoeff(), 4 * kUnitTolerance);
    write_point_cloud(dir / "bare.vtp", points, {});
    EXPECT_EQ(read_target(dir / "bare.vtp").normals.rows(), 0);
    write_point_cloud(dir / "tiny.vtp", points.topRows(5), {});
    BCID_EXPECT_IO_ERROR(read_target(dir / "tiny.vtp"), dir / "tiny.vtp", "at least 10");
}

// .vtu targets as bcid writes them (surface.vtu of simulate, control_points.vtu of register):
// triangle cells give a surface, vertex cells a cloud with its normals; volume cells are refused.
TEST(ReadTarget, VtuSurfacesAndPointClouds) {
    TempDir dir;
    const auto [points, normals] = sphere_points(30);
    write_point_cloud(dir / "cloud.vtu", points, {{"Normals", MatX(3.0 * normals), false}});
    const TargetInput cloud = read_target(dir / "cloud.vtu");
    EXPECT_TRUE(cloud.is_point_cloud());
    ASSERT_EQ(cloud.normals.rows(), 30);
    EXPECT_LE((cloud.positions - points).cwiseAbs().maxCoeff(), kExactTolerance);
    EXPECT_LE((cloud.normals - normals).cwiseAbs().maxCoeff(), 4 * kUnitTolerance);
    const SurfaceMesh octa = octahedron();
    write_surface(dir / "octa.vtu", octa);
    const TargetInput surface = read_target(dir / "octa.vtu");
    EXPECT_FALSE(surface.is_point_cloud());
    EXPECT_EQ(surface.faces, octa.faces);
    EXPECT_LE((surface.positions - octa.positions).cwiseAbs().maxCoeff(), kExactTolerance);
    MatX3 corners(4, 3);
    corners << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
    MatX4i tet(1, 4);
    tet << 0, 1, 2, 3;
    write_mesh(dir / "tet.vtu", corners, tet);
    BCID_EXPECT_IO_ERROR(read_target(dir / "tet.vtu"), dir / "tet.vtu", "vtkTetra");
    BCID_EXPECT_IO_ERROR(read_target(dir / "tet.vtu"), dir / "tet.vtu", "surface.vtu");
}

TEST(ReadTarget, VtpNormalsAttributeAndLegacyVtkCloud) {
    TempDir dir;
    const auto [points, normals] = sphere_points(11);
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    auto vtk_points = vtkSmartPointer<vtkPoints>::New();
    auto vtk_normals = vtkSmartPointer<vtkDoubleArray>::New();
    vtk_normals->SetName("n");  // not "Normals": found as the normals attribute
    vtk_normals->SetNumberOfComponents(3);
    for (Index i = 0; i < points.rows(); ++i) {
        vtk_points->InsertNextPoint(points(i, 0), points(i, 1), points(i, 2));
        vtk_normals->InsertNextTuple3(normals(i, 0), normals(i, 1), normals(i, 2));
    }
    poly->SetPoints(vtk_points);
    poly->GetPointData()->SetNormals(vtk_normals);
    auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
    writer->SetFileName((dir / "attribute.vtp").string().c_str());
    writer->SetInputData(poly);
    ASSERT_EQ(writer->Write(), 1);
    const TargetInput target = read_target(dir / "attribute.vtp");
    ASSERT_EQ(target.normals.rows(), 11);
    EXPECT_LE((target.normals - normals).cwiseAbs().maxCoeff(), 4 * kUnitTolerance);

    std::string text = fmt::format(
        "# vtk DataFile Version 3.0\ncloud\nASCII\nDATASET POLYDATA\nPOINTS {} double\n",
        points.rows());
    text += table(points, MatX3(0, 3), " ");
    text += fmt::format("POINT_DATA {}\nNORMALS normals double\n", points.rows());
    text += table(normals, MatX3(0, 3), " ");
    write_text(dir / "cloud.vtk", text);
    const TargetInput legacy = read_target(dir / "cloud.vtk");
    EXPECT_TRUE(legacy.is_point_cloud());
    EXPECT_LE((legacy.positions - points).cwiseAbs().maxCoeff(), kExactTolerance);
    ASSERT_EQ(legacy.normals.rows(), 11);
    EXPECT_LE((legacy.normals - normals).cwiseAbs().maxCoeff(), 4 * kUnitTolerance);
}

}  // namespace
}  // namespace read_target_test
}  // namespace bcid::mesh::io::test

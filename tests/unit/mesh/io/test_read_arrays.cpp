// Tests of read_arrays: point and cell arrays round-trip through write_mesh, errors name the
// file and the array.
#include <bcid/mesh/io/read_arrays.hpp>
#include <bcid/mesh/io/write_mesh.hpp>

#include "io_test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bcid::mesh::io::test {
namespace {

class ReadArrays : public ::testing::Test {
protected:
    void SetUp() override {
        // A folder of its own (CTest runs the fixture's tests in parallel processes: a shared
        // folder was removed under one test by another's TearDown).
        dir = temp.path();
        mesh = cube_five_tets();
        MatX displacement(8, 3), stress(8, 1), kind(8, 1), cell(5, 1);
        for (int i = 0; i < 8; ++i) {
            displacement.row(i) << 0.001 * i, -0.002 * i, 0.5;
            stress(i, 0) = 100.0 + i;
            kind(i, 0) = i % 3;
        }
        for (int t = 0; t < 5; ++t) cell(t, 0) = 10.0 * t;
        arrays.point_arrays = {{"displacement", displacement, false},
                               {"von_mises", stress, false},
                               {"constraint_kind", kind, true}};
        arrays.cell_arrays = {{"von_mises", cell, false}};
    }

    TempDir temp;  // removed with the fixture
    fs::path dir;
    TetMesh mesh;
    MeshArrays arrays;
};

TEST_F(ReadArrays, RoundTripsPointAndCellArrays) {
    for (const char* name : {"m.vtu", "m.vtk"}) {
        write_mesh(dir / name, mesh, arrays);
        const MeshWithArrays data = read_arrays(dir / name);
        EXPECT_EQ(data.mesh.num_nodes(), 8);
        EXPECT_EQ(data.mesh.tets, mesh.tets);
        EXPECT_EQ(data.mesh.rest_positions, mesh.rest_positions);
        ASSERT_EQ(data.arrays.point_arrays.size(), 3u) << name;
        ASSERT_EQ(data.arrays.cell_arrays.size(), 1u) << name;
        EXPECT_EQ(point_array(data, "displacement", 3), arrays.point_arrays[0].values);
        EXPECT_EQ(point_array(data, "von_mises", 1), arrays.point_arrays[1].values);
        EXPECT_EQ(data.arrays.cell_arrays[0].values, arrays.cell_arrays[0].values);
        EXPECT_TRUE(has_point_array(data, "constraint_kind"));
        EXPECT_FALSE(has_point_array(data, "contact_force"));
        for (const DataArray& a : data.arrays.point_arrays)
            EXPECT_EQ(a.integer, a.name == "constraint_kind") << a.name;
        EXPECT_EQ(data.source, (dir / name).string());
    }
}

TEST_F(ReadArrays, MissingArrayNamesTheFileTheArrayAndWhatThereIs) {
    write_mesh(dir / "m.vtu", mesh, arrays);
    const MeshWithArrays data = read_arrays(dir / "m.vtu");
    const std::string message = error_message([&] { point_array(data, "constraint_force", 3); });
    EXPECT_NE(message.find("m.vtu"), std::string::npos) << message;
    EXPECT_NE(message.find("'constraint_force'"), std::string::npos) << message;
    EXPECT_NE(message.find("displacement, von_mises, constraint_kind"), std::string::npos)
        << message;
    const std::string width = error_message([&] { point_array(data, "displacement", 1); });
    EXPECT_NE(width.find("has 3 components, expected 1"), std::string::npos) << width;
}

TEST_F(ReadArrays, NonFiniteValueNamesTheNode) {
    arrays.point_arrays[1].values(6, 0) = std::nan("");
    write_mesh(dir / "m.vtu", mesh, arrays);
    const MeshWithArrays data = read_arrays(dir / "m.vtu");
    const std::string message = error_message([&] { point_array(data, "von_mises", 1); });
    EXPECT_NE(message.find("node 6"), std::string::npos) << message;
}

TEST_F(ReadArrays, BadFilesNameThemselves) {
    EXPECT_NE(error_message([&] { read_arrays(dir / "missing.vtu"); }).find("missing.vtu"),
              std::string::npos);
    EXPECT_NE(error_message([&] { read_arrays(dir / "mesh.msh"); }).find("unknown extension"),
              std::string::npos);
    { std::ofstream(dir / "junk.vtu") << "<VTKFile type=\"UnstructuredGrid\""; }
    EXPECT_NE(error_message([&] { read_arrays(dir / "junk.vtu"); }).find("junk.vtu"),
              std::string::npos);
}

}  // namespace
}  // namespace bcid::mesh::io::test

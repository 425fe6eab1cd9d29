// Tests of write_mesh: round trips of every format, named arrays, meshio as a client, failures.
#include <bcid/mesh/io/read_mesh.hpp>
#include <bcid/mesh/io/write_mesh.hpp>

#include "io_test_support.hpp"

#include <gtest/gtest.h>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <unistd.h>
#include <cstdlib>

namespace bcid::mesh::io::test {
namespace write_mesh_test {
namespace {

constexpr double kDoubleTolerance = 1e-12;  // m, formats that store Float64

struct Format {
    const char* name;
    const char* extension;
    MshWriteOptions msh;
    friend void PrintTo(const Format& format, std::ostream* os) { *os << format.name; }
};

const Format kFormats[] = {
    {"vtu", ".vtu", {}},
    {"vtk", ".vtk", {}},
    {"msh1_ascii", ".msh", {1.0, false}},
    {"msh22_ascii", ".msh", {2.2, false}},
    {"msh22_binary", ".msh", {2.2, true}},
    {"msh41_ascii", ".msh", {4.1, false}},
    {"msh41_binary", ".msh", {4.1, true}},
};

class WriteMeshRoundTrip : public ::testing::TestWithParam<Format> {
protected:
    void SetUp() override {
        if (msh_unavailable(std::string("mesh") + GetParam().extension))
            GTEST_SKIP() << "built without Gmsh";
    }
    void expect_round_trip(const TetMesh& mesh) {
        const fs::path path = m_dir / (std::string("mesh") + GetParam().extension);
        write_mesh(path, mesh, {}, GetParam().msh);
        const TetMesh back = read_mesh(path);
        ASSERT_EQ(back.num_nodes(), mesh.num_nodes());
        ASSERT_EQ(back.num_tets(), mesh.num_tets());
        EXPECT_EQ(back.tets, mesh.tets);
        EXPECT_LE((back.rest_positions - mesh.rest_positions).cwiseAbs().maxCoeff(),
                  kDoubleTolerance);
    }
    TempDir m_dir;
};

TEST_P(WriteMeshRoundTrip, CubeOfFiveTets) {
    expect_round_trip(cube_five_tets());
}

TEST_P(WriteMeshRoundTrip, JitteredGridOfTwoByTwoByTwoCells) {
    expect_round_trip(grid_mesh(2, 0.0123));
}

TEST_P(WriteMeshRoundTrip, KeepsNodesUsedByNoTet) {
    TetMesh mesh = cube_five_tets();
    mesh.rest_positions.conservativeResize(10, 3);
    mesh.rest_positions.row(8) << 2.5, 0.125, -1.0;
    mesh.rest_positions.row(9) << -3.0, 0.5, 0.75;
    mesh.rest_positions.row(0).swap(mesh.rest_positions.row(8));  // node 0 is now unused
    for (Index i = 0; i < mesh.tets.size(); ++i)
        if (mesh.tets.data()[i] == 0) mesh.tets.data()[i] = 8;
    expect_round_trip(mesh);
}

INSTANTIATE_TEST_SUITE_P(WriteMesh, WriteMeshRoundTrip, ::testing::ValuesIn(kFormats),
                         [](const auto& test_info) { return std::string(test_info.param.name); });

MeshArrays sample_arrays(const TetMesh& mesh) {
    MeshArrays arrays;
    const Index nv = mesh.num_nodes();
    const Index nt = mesh.num_tets();
    arrays.point_arrays.push_back({"displacement", 1e-3 * mesh.rest_positions, false});
    arrays.point_arrays.push_back({"von_mises", MatX(VecX::LinSpaced(nv, 0.0, 1.5e4)), false});
    MatX labels(nv, 1);
    for (Index i = 0; i < nv; ++i) labels(i, 0) = static_cast<double>(i % 3 - 1);
    arrays.point_arrays.push_back({"label", labels, true});
    arrays.cell_arrays.push_back({"von_mises", MatX(VecX::LinSpaced(nt, 1.0, 2.0)), false});
    return arrays;
}

TEST(WriteMesh, VtuKeepsArrayNamesTypesAndValues) {
    TempDir dir;
    const TetMesh mesh = grid_mesh(2, 0.01);
    const MeshArrays arrays = sample_arrays(mesh);
    write_mesh(dir / "arrays.vtu", mesh, arrays);

    auto reader = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
    const std::string name = (dir / "arrays.vtu").string();
    reader->SetFileName(name.c_str());
    reader->Update();
    vtkUnstructuredGrid* grid = reader->GetOutput();
    ASSERT_EQ(grid->GetNumberOfPoints(), mesh.num_nodes());
    EXPECT_EQ(grid->GetPoints()->GetDataType(), VTK_DOUBLE);
    const auto expect_array = [](vtkDataSetAttributes* data, const DataArray& expected,
                                 int vtk_type) {
        vtkDataArray* array = data->GetArray(expected.name.c_str());
        ASSERT_NE(array, nullptr) << expected.name;
        EXPECT_EQ(array->GetDataType(), vtk_type) << expected.name;
        ASSERT_EQ(array->GetNumberOfTuples(), expected.values.rows());
        ASSERT_EQ(array->GetNumberOfComponents(), expected.values.cols());
        for (Index i = 0; i < expected.values.rows(); ++i)
            for (Index k = 0; k < expected.values.cols(); ++k)
                EXPECT_EQ(array->GetComponent(i, static_cast<int>(k)), expected.values(i, k));
    };
    EXPECT_EQ(grid->GetPointData()->GetNumberOfArrays(), 3);
    EXPECT_EQ(grid->GetCellData()->GetNumberOfArrays(), 1);
    expect_array(grid->GetPointData(), arrays.point_arrays[0], VTK_DOUBLE);
    expect_array(grid->GetPointData(), arrays.point_arrays[1], VTK_DOUBLE);
    expect_array(grid->GetPointData(), arrays.point_arrays[2], VTK_INT);
    expect_array(grid->GetCellData(), arrays.cell_arrays[0], VTK_DOUBLE);
}

TEST(WriteMesh, MeshioReadsTheVtuAndTheVtk) {
    if (std::system("/usr/bin/python3 -c 'import meshio' > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "meshio is not importable by /usr/bin/python3";
    TempDir dir;
    write_text(dir / "check.py",
               "import sys, meshio, numpy as np\n"
               "m = meshio.read(sys.argv[1])\n"
               "nv, nt = int(sys.argv[2]), int(sys.argv[3])\n"
               "assert m.points.shape == (nv, 3), m.points.shape\n"
               "assert [c.type for c in m.cells] == ['tetra'], m.cells\n"
               "assert m.cells[0].data.shape == (nt, 4), m.cells[0].data.shape\n"
               "pd = m.point_data\n"
               "assert sorted(pd) == ['displacement', 'label', 'von_mises'], sorted(pd)\n"
               "assert pd['displacement'].shape == (nv, 3), pd['displacement'].shape\n"
               "assert pd['von_mises'].reshape(-1).shape == (nv,), pd['von_mises'].shape\n"
               "assert (pd['label'].dtype.kind, pd['label'].dtype.itemsize) == ('i', 4)\n"
               "assert sorted(m.cell_data) == ['von_mises'], sorted(m.cell_data)\n"
               "assert m.cell_data['von_mises'][0].reshape(-1).shape == (nt,)\n"
               "assert np.allclose(pd['displacement'], 1e-3 * m.points, rtol=0, atol=1e-15)\n");
    for (const TetMesh& mesh : {cube_five_tets(), grid_mesh(2, 0.01), grid_mesh(3, 0.02)}) {
        for (const char* name : {"result.vtu", "result.vtk"}) {
            write_mesh(dir / name, mesh, sample_arrays(mesh));
            const std::string command =
                "/usr/bin/python3 " + (dir / "check.py").string() + " " + (dir / name).string() +
                " " + std::to_string(mesh.num_nodes()) + " " + std::to_string(mesh.num_tets()) +
                " > " + (dir / "log.txt").string() + " 2>&1";
            const int status = std::system(command.c_str());
            std::ifstream log(dir / "log.txt");
            const std::string output((std::istreambuf_iterator<char>(log)),
                                     std::istreambuf_iterator<char>());
            EXPECT_EQ(status, 0) << name << ", " << mesh.num_nodes() << " nodes: " << output;
        }
    }
}

TEST(WriteMesh, RejectsArraysOfTheWrongLength) {
    TempDir dir;
    const TetMesh mesh = cube_five_tets();
    MeshArrays arrays;
    arrays.cell_arrays.push_back({"stress", MatX::Zero(mesh.num_nodes(), 1), false});
    BCID_EXPECT_IO_ERROR(write_mesh(dir / "bad.vtu", mesh, arrays), dir / "bad.vtu", "'stress'");
    EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(WriteMesh, RejectsUnsupportedMshOptions) {
    if (msh_unavailable("any.msh")) GTEST_SKIP() << "built without Gmsh";
    TempDir dir;
    BCID_EXPECT_IO_ERROR(write_mesh(dir / "v1.msh", cube_five_tets(), {}, {1.0, true}),
                         dir / "v1.msh", "no binary");
    BCID_EXPECT_IO_ERROR(write_mesh(dir / "v3.msh", cube_five_tets(), {}, {3.0, false}),
                         dir / "v3.msh", "version 3");
    EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(WriteMesh, FailureKeepsTheOldFileAndLeavesNoTemporary) {
    TempDir dir;
    for (const char* name : {"mesh.vtu", "mesh.vtk", "mesh.msh"}) {
        const TetMesh good = cube_five_tets();
        TetMesh bad = good;
        bad.tets(2, 1) = 42;
        if (msh_unavailable(name)) continue;
        write_mesh(dir / name, good);
        BCID_EXPECT_IO_ERROR(write_mesh(dir / name, bad), dir / name, "node 42");
        EXPECT_EQ(read_mesh(dir / name).tets, good.tets);
    }
    for (const auto& entry : fs::directory_iterator(dir.path()))
        EXPECT_NE(entry.path().filename().string()[0], '.') << entry.path();
}

TEST(WriteMesh, RejectsMissingOrUnwritableDirectory) {
    TempDir dir;
    const TetMesh mesh = cube_five_tets();
    BCID_EXPECT_IO_ERROR(write_mesh(dir / "absent/mesh.vtu", mesh), "mesh.vtu", "does not exist");
    write_text(dir / "file", "x");
    BCID_EXPECT_IO_ERROR(write_mesh(dir / "file/mesh.vtk", mesh), "mesh.vtk", "does not exist");
    // /proc refuses new files even for root, who ignores permission bits.
    BCID_EXPECT_IO_ERROR(write_mesh("/proc/bcid_mesh.vtu", mesh), "bcid_mesh.vtu", "not writable");
    if (::geteuid() != 0) {
        fs::create_directory(dir / "locked");
        fs::permissions(dir / "locked", fs::perms::owner_read | fs::perms::owner_exec);
        BCID_EXPECT_IO_ERROR(write_mesh(dir / "locked/mesh.msh", mesh), "mesh.msh", "not writable");
        fs::permissions(dir / "locked", fs::perms::owner_all);
    }
}

TEST(WriteMesh, RejectsUnknownExtension) {
    TempDir dir;
    BCID_EXPECT_IO_ERROR(write_mesh(dir / "mesh.inp", cube_five_tets()), dir / "mesh.inp",
                         ".vtu, .vtk, .msh");
}

}  // namespace
}  // namespace write_mesh_test
}  // namespace bcid::mesh::io::test

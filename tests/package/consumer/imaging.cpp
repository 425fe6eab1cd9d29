// The image path through an installed bcid (find_package(bcid COMPONENTS imaging) or
// pkg-config bcid-imaging): the paper's beam voxelized onto an oblique grid, written as NRRD and
// read back through ITK, Dice against itself and against the image shifted by one voxel, and its
// label surface; exits 0 when each figure is what it must be. Argument: a folder to write in.
#include <bcid/imaging/dice.hpp>
#include <bcid/imaging/image_io.hpp>
#include <bcid/imaging/surface_from_labels.hpp>
#include <bcid/imaging/voxelize.hpp>
#include <bcid/mesh/beam_mesh.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <filesystem>

int main(int argc, char** argv) {
    using namespace bcid;
    if (argc != 2) return 2;
    const std::filesystem::path dir = argv[1];
    const mesh::TetMesh beam = mesh::make_beam({6, 6, 30}, Vec3(0.01, 0.01, 0.06));
    imaging::Image3 grid;
    grid.size = {40, 40, 100};
    grid.spacing = Vec3(0.5e-3, 0.5e-3, 0.8e-3);
    grid.direction = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    grid.origin = Vec3(0.005, 0.005, 0.03) - grid.direction * grid.spacing.cwiseProduct(Vec3(20, 20, 50));
    grid.values.assign(static_cast<std::size_t>(grid.num_voxels()), 0.0f);
    const imaging::Image3 labels = imaging::voxelize(beam.rest_positions, beam.tets, grid, 1.0f, "beam");
    imaging::write_image(dir / "beam.nrrd", labels, imaging::PixelKind::Label);
    const imaging::Image3 back = imaging::read_image(dir / "beam.nrrd");
    const double self = imaging::dice(labels, "written", back, "read", 1).dice;
    imaging::Image3 shifted = imaging::image_like(back);
    for (Index k = 0; k < back.size[2]; ++k)
        for (Index j = 0; j < back.size[1]; ++j)
            for (Index i = 1; i < back.size[0]; ++i)
                shifted.values[static_cast<std::size_t>(shifted.linear_index(i, j, k))] = back.at(i - 1, j, k);
    const imaging::DiceResult moved = imaging::dice(back, "read", shifted, "shifted", 1);
    const mesh::SurfaceMesh surface = imaging::surface_from_labels(back, 1, {}, "read");
    const double volume = static_cast<double>(moved.a) * back.voxel_volume();
    std::printf("imaging: %lld voxels (%.3g of the beam's volume), Dice with itself %.6f, shifted %.4f, "
                "surface %lld triangles\n",
                static_cast<long long>(moved.a), volume / 6e-6, self, moved.dice,
                static_cast<long long>(surface.faces.rows()));
    const bool ok = self == 1.0 && moved.dice < 1.0 && moved.dice > 0.8 && std::abs(volume / 6e-6 - 1.0) < 0.05 &&
                    surface.faces.rows() > 100;
    return ok ? 0 : 1;
}

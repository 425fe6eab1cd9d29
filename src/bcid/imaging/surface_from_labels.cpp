// Label surfaces through VTK: discrete flying edges, windowed-sinc smoothing, quadric decimation.
#include <bcid/imaging/surface_from_labels.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/repair_surface.hpp>

#include <vtkAlgorithm.h>
#include <vtkCellArray.h>
#include <vtkDiscreteFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkQuadricDecimation.h>
#include <vtkSmartPointer.h>
#include <vtkTriangleFilter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkPointData.h>
#include <vtkWindowedSincPolyDataFilter.h>

#include <cmath>
#include <set>

namespace bcid::imaging {

namespace {

// The label's mask in index space, padded by one background voxel on every side: voxel
// (i, j, k) of the image is point (i, j, k) of the VTK image, whose origin is (-1, -1, -1).
vtkSmartPointer<vtkImageData> padded_mask(const Image3& labels, int label, Index* count) {
    auto mask = vtkSmartPointer<vtkImageData>::New();
    const int nx = static_cast<int>(labels.size[0]), ny = static_cast<int>(labels.size[1]),
              nz = static_cast<int>(labels.size[2]);
    mask->SetDimensions(nx + 2, ny + 2, nz + 2);
    mask->SetOrigin(-1.0, -1.0, -1.0);
    mask->SetSpacing(1.0, 1.0, 1.0);
    mask->AllocateScalars(VTK_UNSIGNED_CHAR, 1);
    auto* data = static_cast<unsigned char*>(mask->GetScalarPointer());
    std::fill(data, data + static_cast<std::size_t>(nx + 2) * (ny + 2) * (nz + 2), 0);
    *count = 0;
    for (Index k = 0; k < nz; ++k)
        for (Index j = 0; j < ny; ++j)
            for (Index i = 0; i < nx; ++i)
                if (labels.at(i, j, k) == static_cast<float>(label)) {
                    data[(i + 1) + (nx + 2) * ((j + 1) + (ny + 2) * (k + 1))] = 1;
                    ++*count;
                }
    return mask;
}

void run(vtkAlgorithm* filter, const std::string& what, const char* step) {
    filter->Update();
    if (filter->GetErrorCode() != 0) fail("{}: {} failed (VTK error {})", what, step, filter->GetErrorCode());
}

}  // namespace

mesh::SurfaceMesh surface_from_labels(const Image3& labels, int label,
                                      const LabelSurfaceOptions& options, const std::string& what,
                                      LabelSurfaceReport* report) {
    check_image(labels, what);
    check_not_background(label, what);
    if (options.smoothing_iterations < 0 || options.smoothing_iterations > 1000)
        fail("{}: smoothing iterations {} outside 0..1000", what, options.smoothing_iterations);
    if (!(options.pass_band > 0.0 && options.pass_band < 2.0))
        fail("{}: pass band {} outside (0, 2)", what, options.pass_band);
    if (options.target_triangles < 0) fail("{}: negative target triangle count", what);
    Index count = 0;
    const vtkSmartPointer<vtkImageData> mask = padded_mask(labels, label, &count);
    if (count == 0)
        fail("{}: label {} is absent (labels present: {})", what, label, labels_present(labels));

    auto contour = vtkSmartPointer<vtkDiscreteFlyingEdges3D>::New();
    contour->SetInputData(mask);
    contour->SetValue(0, 1.0);
    contour->ComputeNormalsOff();
    contour->ComputeGradientsOff();
    contour->ComputeScalarsOff();
    run(contour, what, "the label's surface (discrete flying edges)");
    vtkSmartPointer<vtkPolyData> poly = contour->GetOutput();

    if (options.smoothing_iterations > 0) {
        auto smooth = vtkSmartPointer<vtkWindowedSincPolyDataFilter>::New();
        smooth->SetInputData(poly);
        smooth->SetNumberOfIterations(options.smoothing_iterations);
        smooth->SetPassBand(options.pass_band);
        smooth->BoundarySmoothingOff();
        smooth->FeatureEdgeSmoothingOff();
        smooth->NonManifoldSmoothingOn();
        smooth->NormalizeCoordinatesOn();  // the pass band does not depend on the image's size
        run(smooth, what, "smoothing");
        poly = smooth->GetOutput();
    }
    if (options.target_triangles > 0 && poly->GetNumberOfPolys() > options.target_triangles) {
        auto decimate = vtkSmartPointer<vtkQuadricDecimation>::New();
        decimate->SetInputData(poly);
        decimate->SetTargetReduction(1.0 - static_cast<double>(options.target_triangles) /
                                               static_cast<double>(poly->GetNumberOfPolys()));
        decimate->VolumePreservationOn();
        run(decimate, what, "decimation");
        auto triangles = vtkSmartPointer<vtkTriangleFilter>::New();
        triangles->SetInputData(decimate->GetOutput());
        run(triangles, what, "triangulation");
        poly = triangles->GetOutput();
    }

    // Index space to world.
    const GridTransform grid(labels);
    mesh::SurfaceMesh surface;
    surface.positions.resize(poly->GetNumberOfPoints(), 3);
    for (vtkIdType p = 0; p < poly->GetNumberOfPoints(); ++p) {
        double ijk[3];
        poly->GetPoint(p, ijk);
        surface.positions.row(p) = grid.world(Vec3(ijk[0], ijk[1], ijk[2])).transpose();
    }
    vtkCellArray* polys = poly->GetPolys();
    surface.faces.resize(polys->GetNumberOfCells(), 3);
    Index f = 0;
    vtkIdType npts = 0;
    const vtkIdType* pts = nullptr;
    for (polys->InitTraversal(); polys->GetNextCell(npts, pts);) {
        if (npts != 3) continue;
        for (int a = 0; a < 3; ++a) surface.faces(f, a) = static_cast<int>(pts[a]);
        ++f;
    }
    surface.faces.conservativeResize(f, 3);
    // One orientation, outward, whatever the contour's and the direction matrix's handedness.
    mesh::SurfaceRepair repaired = mesh::repair_surface(surface);
    if (!repaired.report.closed)
        fail("{}: the surface of label {} is not closed after smoothing ({})", what, label,
             mesh::describe(repaired.report));
    if (report) {
        report->label_voxels = count;
        report->triangles = repaired.surface.num_faces();
        report->vertices = repaired.surface.num_vertices();
        report->components = repaired.report.components;
        report->volume = mesh::enclosed_volume(repaired.surface);
    }
    return std::move(repaired.surface);
}

}  // namespace bcid::imaging

// The module libbcid_vtk_geometry.so: VTK's STL and OBJ readers and writers (vtk_geometry_module.hpp).
#include "vtk_geometry_module.hpp"

#include <vtkOBJReader.h>
#include <vtkOBJWriter.h>
#include <vtkSTLReader.h>
#include <vtkSTLWriter.h>

extern "C" {

int bcid_vtk_geometry_abi(void) { return bcid::mesh::io::detail::kVtkGeometryModuleAbi; }

vtkAlgorithm* bcid_vtk_geometry_stl_reader(const char* path) {
    vtkSTLReader* reader = vtkSTLReader::New();
    reader->SetFileName(path);
    reader->MergingOn();
    return reader;
}

vtkAlgorithm* bcid_vtk_geometry_obj_reader(const char* path) {
    vtkOBJReader* reader = vtkOBJReader::New();
    reader->SetFileName(path);
    return reader;
}

vtkWriter* bcid_vtk_geometry_stl_writer(const char* path) {
    vtkSTLWriter* writer = vtkSTLWriter::New();
    writer->SetFileName(path);
    writer->SetFileTypeToBinary();
    return writer;
}

vtkWriter* bcid_vtk_geometry_obj_writer(const char* path) {
    vtkOBJWriter* writer = vtkOBJWriter::New();
    writer->SetFileName(path);
    return writer;
}
}

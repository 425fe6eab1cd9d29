// Named per-point or per-cell data arrays attached to written meshes.
#pragma once

#include <bcid/core/types.hpp>

#include <string>
#include <vector>

namespace bcid::mesh::io {

/// One named array: (#items x components) values, SI units; `integer` writes it as Int32.
struct DataArray {
    std::string name;
    MatX values;
    bool integer = false;
};

/// Point and cell arrays written with a mesh.
struct MeshArrays {
    std::vector<DataArray> point_arrays;
    std::vector<DataArray> cell_arrays;
};

}  // namespace bcid::mesh::io

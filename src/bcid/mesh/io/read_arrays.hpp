// Reading a tet mesh together with its named point and cell arrays (.vtu, legacy .vtk via VTK).
#pragma once

#include <bcid/mesh/io/data_array.hpp>
#include <bcid/mesh/tet_mesh.hpp>

#include <filesystem>
#include <string>

namespace bcid::mesh::io {

/// A tet mesh read with its arrays; `mesh.rest_positions` holds the file's points (m) as
/// stored, whatever configuration they are (a deformed.vtu holds deformed positions).
struct MeshWithArrays {
    TetMesh mesh;
    MeshArrays arrays;   ///< point arrays (#V rows), cell arrays (#T rows, tets only, file order)
    std::string source;  ///< the file, for messages
};

/// Reads a .vtu or legacy .vtk tet mesh (as read_mesh does, coordinates in metres) and every
/// numeric point and cell array, values as stored; integer VTK arrays get `integer` set. Cell
/// arrays keep the rows of the tets only. A missing or malformed file, or an array whose
/// length is not the number of points (cells), throws bcid::Error naming the file and array.
MeshWithArrays read_arrays(const std::filesystem::path& path);

/// The point array `name` (#V x `components`); throws bcid::Error naming the file and the array
/// if it is missing, has another number of components, or holds a non-finite value (node index).
const MatX& point_array(const MeshWithArrays& data, const std::string& name, Index components);

/// True if the file has a point array called `name`.
bool has_point_array(const MeshWithArrays& data, const std::string& name);

}  // namespace bcid::mesh::io

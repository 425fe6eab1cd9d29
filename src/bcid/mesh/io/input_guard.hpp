// Private helpers of mesh I/O: what is checked before a library reads a file, and turning
// whatever a library throws into bcid::Error naming the file.
#pragma once

#include <bcid/core/error.hpp>

#include <vtkType.h>

#include <cstdint>
#include <exception>
#include <filesystem>
#include <new>
#include <string>

class vtkCellArray;

namespace bcid::mesh::io::detail {

/// Size of the file at `path` (bytes); throws bcid::Error naming it unless it is a readable
/// regular file of 1 byte to kMaxInputFileBytes.
std::uintmax_t check_input_file(const std::filesystem::path& path);

/// The whole file at `path`, after check_input_file.
std::string read_input_bytes(const std::filesystem::path& path);

/// Throws bcid::Error naming the PLY file at `path` for a header that is not PLY, declares an
/// unknown property type, more elements than the limits of bcid/core/input_limits.hpp or than
/// the file can hold, or has no end_header line.
void check_ply_header(const std::filesystem::path& path);

/// Throws bcid::Error naming the Gmsh file at `path` unless it starts as Gmsh's own test takes
/// a mesh file (its first bytes "$MeshFormat", "$Comments", "$NO" as in MSH 1's $NOD, "$ELM",
/// "$PTS" or "$PARA"): Gmsh reads any other file with a .msh name as a .geo script, whose
/// commands include System (a shell command). Throws too if its $Nodes or $Elements (MSH 2, 4;
/// $NOD, $ELM in MSH 1) declare more nodes or elements than the limits of
/// bcid/core/input_limits.hpp or than the file can hold (at least 4 bytes each).
void check_msh_input(const std::filesystem::path& path);

/// Throws bcid::Error naming `source` unless `cells` (VTK's offsets and connectivity lists) is
/// consistent: offsets from 0, non-decreasing, ending at the connectivity's length, every node
/// index in 0..`num_points`-1. `what` names the list ("polygons").
void check_cell_array(vtkCellArray* cells, vtkIdType num_points, const std::string& source,
                      const char* what);

/// Runs `body`; bcid::Error passes through, any other exception becomes bcid::Error
/// "`source`: `what`: ..." (out of memory named as such).
template <typename Body>
decltype(auto) guard_library_call(const std::string& source, const char* what, Body&& body) {
    try {
        return body();
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        fail("{}: {}: out of memory (the file declares more data than fits)", source, what);
    } catch (const std::exception& e) {
        fail("{}: {}: {}", source, what, e.what());
    } catch (...) {
        fail("{}: {}: unknown error in the reading library", source, what);
    }
}

}  // namespace bcid::mesh::io::detail

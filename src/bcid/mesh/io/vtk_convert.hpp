// Private helpers of mesh I/O over VTK: error capture, points and named arrays.
#pragma once

#include <bcid/core/error.hpp>
#include <bcid/core/types.hpp>
#include <bcid/mesh/io/data_array.hpp>

#include <vtkSmartPointer.h>

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

class vtkAlgorithm;
class vtkObject;
class vtkDataSetAttributes;
class vtkPoints;

namespace bcid::mesh::io::detail {

/// While alive, keeps VTK silent and collects the errors and warnings of watched objects and,
/// as a fallback, of VTK's output window (restored after); serialises bcid's VTK I/O.
class VtkErrorCapture {
public:
    VtkErrorCapture();
    ~VtkErrorCapture();
    VtkErrorCapture(const VtkErrorCapture&) = delete;
    VtkErrorCapture& operator=(const VtkErrorCapture&) = delete;

    /// Sends the errors and warnings of `object` (and of an XML reader's parser) here only.
    void watch(vtkObject* object);

    /// Throws bcid::Error "`source`: `what` (first VTK message)" if an error was captured or
    /// `algorithm` reports a non-zero error code.
    void throw_if_failed(vtkAlgorithm* algorithm, const std::string& source,
                         const std::string& what) const;

private:
    struct Impl;
    std::unique_lock<std::mutex> m_lock;
    std::unique_ptr<Impl> m_impl;
};

/// Float64 VTK points from (#V x 3) positions.
vtkSmartPointer<vtkPoints> to_vtk_points(const MatX3& positions);

/// (#V x 3) positions times `scale`; throws bcid::Error naming `source` and the node if a
/// coordinate is not finite.
MatX3 from_vtk_points(vtkPoints* points, double scale, const std::string& source);

/// Adds `arrays` (each with `rows` rows; Float64, or Int32 if `integer`) to `attributes`; throws
/// bcid::Error naming `source` and the array on a row count mismatch, an empty or repeated name.
void add_arrays(vtkDataSetAttributes* attributes, const std::vector<DataArray>& arrays, Index rows,
                const char* kind, const std::string& source);

/// Runs `write` (a VTK file writer's Write, its file and input set) with the writer's messages
/// captured; throws bcid::Error "`source`: cannot write the `what` (first VTK message)" when it
/// fails.
void run_vtk_write(vtkAlgorithm* writer, const std::function<int()>& write,
                   const std::string& source, const std::string& what);

/// Runs a VTK file writer on `data` into `file`, as run_vtk_write.
template <typename Writer, typename Data>
void run_writer(Writer* writer, Data* data, const std::string& file, const std::string& source,
                const std::string& what) {
    writer->SetFileName(file.c_str());
    writer->SetInputData(data);
    run_vtk_write(writer, [writer] { return writer->Write(); }, source, what);
}

}  // namespace bcid::mesh::io::detail

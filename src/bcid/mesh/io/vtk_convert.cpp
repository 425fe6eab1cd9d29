// VTK error capture and conversions between Eigen matrices and VTK points and arrays.
#include "vtk_convert.hpp"

#include <bcid/core/error.hpp>

#include <vtkAlgorithm.h>
#include <vtkCommand.h>
#include <vtkDataSetAttributes.h>
#include <vtkDoubleArray.h>
#include <vtkErrorCode.h>
#include <vtkExecutive.h>
#include <vtkIntArray.h>
#include <vtkLogger.h>
#include <vtkObjectFactory.h>
#include <vtkOutputWindow.h>
#include <vtkPoints.h>
#include <vtkXMLReader.h>

#include <cmath>
#include <set>
#include <string_view>

namespace bcid::mesh::io::detail {

namespace {

// VTK prints errors through a process-wide output window; one mutex keeps our swaps of that
// window (and so our readers' messages) from interleaving across threads.
std::mutex& vtk_mutex() {
    static std::mutex mutex;
    return mutex;
}

// "ERROR: In file.cxx, line 12\nvtkReader (0x1234): message\n\n" -> "message".
std::string clean(const char* text) {
    std::string s = text ? text : "";
    if (const auto nl = s.find('\n');
        nl != std::string::npos && s.substr(0, nl).find(": In ") != std::string::npos)
        s = s.substr(nl + 1);
    if (const auto colon = s.find("): "); colon != std::string::npos && s.find('(') < colon)
        s = s.substr(colon + 3);
    for (char& c : s)
        if (c == '\n' || c == '\r') c = ' ';
    while (!s.empty() && s.back() == ' ') s.pop_back();
    // The executive's "Algorithm vtkPLYReader(0x6110...) returned failure for request:
    // vtkInformation (...) Debug: Off ..." says only which reader gave up, with addresses.
    constexpr std::string_view kFailure = "Algorithm ";
    if (s.rfind(kFailure, 0) == 0 && s.find(" returned failure for request") != std::string::npos) {
        const std::string reader = s.substr(kFailure.size(), s.find('(') - kFailure.size());
        s = reader + " gave up on the file without saying why (malformed header or data)";
    }
    return s;
}

}  // namespace

// Named, not anonymous: VtkErrorCapture::Impl holds these (-Wsubobject-linkage in a unity build).
namespace capture {

struct Messages {
    std::vector<std::string> errors;
    std::vector<std::string> warnings;
};

// Output window for messages of objects nobody watches (generic warnings of helper functions).
class CaptureWindow : public vtkOutputWindow {
public:
    static CaptureWindow* New();
    void DisplayText(const char*) override {}
    void DisplayErrorText(const char* text) override { messages.errors.push_back(clean(text)); }
    void DisplayWarningText(const char* text) override { messages.warnings.push_back(clean(text)); }
    void DisplayGenericWarningText(const char* text) override {
        messages.warnings.push_back(clean(text));
    }
    void DisplayDebugText(const char*) override {}
    Messages messages;
};
vtkStandardNewMacro(CaptureWindow);

// Observer of ErrorEvent and WarningEvent: a watched object's messages come here and are
// neither logged nor displayed.
class CaptureObserver : public vtkCommand {
public:
    static CaptureObserver* New() { return new CaptureObserver; }
    void Execute(vtkObject*, unsigned long event, void* data) override {
        if (messages == nullptr) return;  // the capture has ended
        const char* text = static_cast<const char*>(data);
        (event == vtkCommand::ErrorEvent ? messages->errors : messages->warnings)
            .push_back(clean(text));
    }
    Messages* messages = nullptr;
};

}  // namespace capture

using capture::CaptureObserver;
using capture::CaptureWindow;
using capture::Messages;

struct VtkErrorCapture::Impl {
    vtkSmartPointer<vtkOutputWindow> previous;
    vtkSmartPointer<CaptureWindow> window = vtkSmartPointer<CaptureWindow>::New();
    vtkSmartPointer<CaptureObserver> observer = vtkSmartPointer<CaptureObserver>::New();
    vtkLogger::Verbosity stderr_verbosity = vtkLogger::VERBOSITY_OFF;
};

VtkErrorCapture::VtkErrorCapture() : m_lock(vtk_mutex()), m_impl(std::make_unique<Impl>()) {
    m_impl->observer->messages = &m_impl->window->messages;
    m_impl->previous = vtkOutputWindow::GetInstance();
    vtkOutputWindow::SetInstance(m_impl->window);
    // VTK also logs unwatched messages (generic warnings of helper functions) to stderr.
    // vtkLogger has no getter for the stderr level; its overall cutoff is that level unless
    // the application added a more verbose file or callback log.
    m_impl->stderr_verbosity = vtkLogger::GetCurrentVerbosityCutoff();
    vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
}

void VtkErrorCapture::watch(vtkObject* object) {
    object->AddObserver(vtkCommand::ErrorEvent, m_impl->observer);
    object->AddObserver(vtkCommand::WarningEvent, m_impl->observer);
    if (auto* algorithm = vtkAlgorithm::SafeDownCast(object))
        if (vtkObject* executive = algorithm->GetExecutive(); executive != object)
            watch(executive);  // "Algorithm ... returned failure" comes from the executive
    if (auto* xml = vtkXMLReader::SafeDownCast(object)) {
        xml->SetReaderErrorObserver(m_impl->observer);
        xml->SetParserErrorObserver(m_impl->observer);
    }
}

VtkErrorCapture::~VtkErrorCapture() {
    m_impl->observer->messages = nullptr;
    vtkLogger::SetStderrVerbosity(m_impl->stderr_verbosity);
    vtkOutputWindow::SetInstance(m_impl->previous);
}

void VtkErrorCapture::throw_if_failed(vtkAlgorithm* algorithm, const std::string& source,
                                      const std::string& what) const {
    const auto& errors = m_impl->window->messages.errors;
    const unsigned long code = algorithm ? algorithm->GetErrorCode() : 0UL;
    if (errors.empty() && code == vtkErrorCode::NoError) return;
    std::string detail = errors.empty() ? vtkErrorCode::GetStringFromErrorCode(code) : errors[0];
    if (errors.size() > 1) detail += fmt::format(" (and {} more VTK errors)", errors.size() - 1);
    fail("{}: {}: {}", source, what, detail);
}

vtkSmartPointer<vtkPoints> to_vtk_points(const MatX3& positions) {
    auto points = vtkSmartPointer<vtkPoints>::New();
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(positions.rows());
    for (Index i = 0; i < positions.rows(); ++i)
        points->SetPoint(i, positions(i, 0), positions(i, 1), positions(i, 2));
    return points;
}

MatX3 from_vtk_points(vtkPoints* points, double scale, const std::string& source) {
    const Index n = points ? points->GetNumberOfPoints() : 0;
    MatX3 positions(n, 3);
    for (Index i = 0; i < n; ++i) {
        double p[3];
        points->GetPoint(i, p);
        for (int k = 0; k < 3; ++k) {
            if (!std::isfinite(p[k]))
                fail("{}: node {} has a non-finite coordinate ({}, {}, {})", source, i, p[0], p[1],
                     p[2]);
            positions(i, k) = p[k] * scale;
        }
    }
    return positions;
}

void run_vtk_write(vtkAlgorithm* writer, const std::function<int()>& write,
                   const std::string& source, const std::string& what) {
    VtkErrorCapture capture;
    capture.watch(writer);
    const int ok = write();
    capture.throw_if_failed(writer, source, "cannot write the " + what);
    if (ok != 1) fail("{}: cannot write the {} (the writer reported failure)", source, what);
}

void add_arrays(vtkDataSetAttributes* attributes, const std::vector<DataArray>& arrays, Index rows,
                const char* kind, const std::string& source) {
    std::set<std::string> names;
    for (const DataArray& array : arrays) {
        if (array.name.empty()) fail("{}: a {} array has no name", source, kind);
        if (!names.insert(array.name).second)
            fail("{}: two {} arrays are named '{}'", source, kind, array.name);
        if (array.values.rows() != rows || array.values.cols() < 1)
            fail("{}: {} array '{}' has {} x {} values, expected {} rows (one per {})", source,
                 kind, array.name, array.values.rows(), array.values.cols(), rows, kind);
        vtkSmartPointer<vtkDataArray> data;
        if (array.integer)
            data = vtkSmartPointer<vtkIntArray>::New();
        else
            data = vtkSmartPointer<vtkDoubleArray>::New();
        data->SetName(array.name.c_str());
        data->SetNumberOfComponents(static_cast<int>(array.values.cols()));
        data->SetNumberOfTuples(rows);
        for (Index i = 0; i < rows; ++i)
            for (Index k = 0; k < array.values.cols(); ++k) {
                const double v = array.values(i, k);
                if (array.integer && !(std::abs(v) <= 2147483647.0))
                    fail("{}: {} array '{}' row {} holds {}, which is not an Int32", source, kind,
                         array.name, i, v);
                data->SetComponent(i, static_cast<int>(k), array.integer ? std::round(v) : v);
            }
        attributes->AddArray(data);
    }
}

}  // namespace bcid::mesh::io::detail

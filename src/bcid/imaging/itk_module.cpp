// The module libbcid_itk.so: ITK's image readers and writers behind a C interface (itk_module.hpp).
#include "itk_module.hpp"

#include <itkImage.h>
#include <itkImageFileReader.h>
#include <itkVectorImage.h>
#include <itkImageFileWriter.h>
#include <itkImageIOBase.h>
#include <itkImageIOFactory.h>
#include <itkMetaImageIOFactory.h>
#include <itkNiftiImageIOFactory.h>
#include <itkNrrdImageIOFactory.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <new>
#include <string>

namespace {

using FloatImage = itk::Image<float, 3>;
using VectorImage = itk::VectorImage<float, 3>;
using LabelImage = itk::Image<short, 3>;

// The formats bcid reads, registered once (without ITK's global factory registration, which
// would need ITK's CMake machinery in every consumer).
void register_formats() {
    static std::once_flag once;
    std::call_once(once, [] {
        itk::NiftiImageIOFactory::RegisterOneFactory();
        itk::NrrdImageIOFactory::RegisterOneFactory();
        itk::MetaImageIOFactory::RegisterOneFactory();
    });
}

// ITK's message without its file and line preamble.
std::string itk_message(const itk::ExceptionObject& e) {
    std::string m = e.GetDescription();
    while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
    return m;
}

// What a BcidItkImage points into.
struct Storage {
    BcidItkImage image{};
    std::string message;
    FloatImage::Pointer pixels;
};

BcidItkImage* fail_with(Storage* s, int error, std::string message = {}) {
    s->message = std::move(message);
    s->image.error = error;
    s->image.message = s->message.c_str();
    return &s->image;
}

// Fills the header fields from `io` (its information read).
void copy_header(const itk::ImageIOBase& io, BcidItkImage& out) {
    out.dims = io.GetNumberOfDimensions();
    for (unsigned a = 0; a < 3; ++a) out.file_size[a] = a < out.dims ? io.GetDimensions(a) : 1;
    out.components = io.GetNumberOfComponents();
    out.component_bytes = io.GetComponentSize();
}

// A new Storage with an IO for `path` whose information is read, or null with the error set.
itk::ImageIOBase::Pointer open_io(const char* path, Storage* s) {
    register_formats();
    itk::ImageIOBase::Pointer io =
        itk::ImageIOFactory::CreateImageIO(path, itk::ImageIOFactory::IOFileModeEnum::ReadMode);
    if (!io) {
        fail_with(s, BCID_ITK_NO_READER);
        return nullptr;
    }
    io->SetFileName(path);
    io->ReadImageInformation();
    copy_header(*io, s->image);
    return io;
}

template <typename Read>
const BcidItkImage* guarded(Read&& read) {
    Storage* s = nullptr;
    try {
        s = new Storage();
        s->image.message = "";
        s->image.owner = s;
        return read(s);
    } catch (const itk::ExceptionObject& e) {
        return fail_with(s, BCID_ITK_EXCEPTION, itk_message(e));
    } catch (const std::bad_alloc&) {
        if (s == nullptr) {
            static BcidItkImage no_memory{BCID_ITK_OUT_OF_MEMORY, "", 0, {}, 0, 0, {}, {}, {}, {}, nullptr,
                                          nullptr};
            return &no_memory;
        }
        s->pixels = nullptr;
        return fail_with(s, BCID_ITK_OUT_OF_MEMORY);
    }
}

template <typename ItkImage>
typename ItkImage::Pointer with_geometry(const std::size_t size[3], const double spacing_mm[3],
                                         const double origin_mm[3], const double direction[9]) {
    auto out = ItkImage::New();
    typename ItkImage::SizeType s;
    typename ItkImage::SpacingType spacing;
    typename ItkImage::PointType origin;
    typename ItkImage::DirectionType d;
    for (unsigned a = 0; a < 3; ++a) {
        s[a] = static_cast<itk::SizeValueType>(size[a]);
        spacing[a] = spacing_mm[a];
        origin[a] = origin_mm[a];
        for (unsigned b = 0; b < 3; ++b) d(a, b) = direction[3 * a + b];
    }
    typename ItkImage::RegionType region;
    region.SetSize(s);
    out->SetRegions(region);
    out->SetSpacing(spacing);
    out->SetOrigin(origin);
    out->SetDirection(d);
    out->Allocate();
    return out;
}

template <typename ItkImage>
void write_itk(const char* path, const ItkImage* image) {
    auto writer = itk::ImageFileWriter<ItkImage>::New();
    writer->SetFileName(path);
    writer->SetInput(image);
    writer->SetUseCompression(true);
    writer->Update();
}

// The message when even its copy cannot be allocated (never freed).
constexpr const char* kNoMemoryMessage = "not enough memory";

const char* copy_message(const std::string& m) {
    char* out = static_cast<char*>(std::malloc(m.size() + 1));
    if (out == nullptr) return kNoMemoryMessage;  // still an error: never null
    std::memcpy(out, m.c_str(), m.size() + 1);
    return out;
}

}  // namespace

extern "C" {

int bcid_itk_abi(void) { return bcid::imaging::detail::kItkModuleAbi; }

const BcidItkImage* bcid_itk_read_header(const char* path) {
    return guarded([&](Storage* s) -> const BcidItkImage* {
        open_io(path, s);
        return &s->image;
    });
}

const BcidItkImage* bcid_itk_read(const char* path) {
    return guarded([&](Storage* s) -> const BcidItkImage* {
        itk::ImageIOBase::Pointer io = open_io(path, s);
        if (!io) return &s->image;
        if (io->GetNumberOfComponents() > 1) {
            // The first component, as the README says: ITK's scalar reader would convert the
            // pixels instead (luminance of three components, the product of two).
            auto reader = itk::ImageFileReader<VectorImage>::New();
            reader->SetFileName(path);
            reader->SetImageIO(io);
            reader->Update();
            const VectorImage* vectors = reader->GetOutput();
            auto first = FloatImage::New();
            first->CopyInformation(vectors);
            first->SetRegions(vectors->GetLargestPossibleRegion());
            first->Allocate();
            const std::size_t k = vectors->GetNumberOfComponentsPerPixel();
            const std::size_t n = vectors->GetLargestPossibleRegion().GetNumberOfPixels();
            const float* from = vectors->GetBufferPointer();
            float* to = first->GetBufferPointer();
            for (std::size_t v = 0; v < n; ++v) to[v] = from[v * k];
            s->pixels = first;
        } else {
            auto reader = itk::ImageFileReader<FloatImage>::New();
            reader->SetFileName(path);
            reader->SetImageIO(io);
            reader->Update();
            s->pixels = reader->GetOutput();
        }
        const auto region = s->pixels->GetLargestPossibleRegion();
        BcidItkImage& out = s->image;
        for (unsigned a = 0; a < 3; ++a) {
            out.size[a] = region.GetSize()[a];
            out.spacing_mm[a] = s->pixels->GetSpacing()[a];
            out.origin_mm[a] = s->pixels->GetOrigin()[a];
            for (unsigned b = 0; b < 3; ++b) out.direction[3 * a + b] = s->pixels->GetDirection()(a, b);
        }
        out.values = s->pixels->GetBufferPointer();
        return &out;
    });
}

void bcid_itk_free_image(const BcidItkImage* image) {
    if (image != nullptr && image->owner != nullptr) delete static_cast<Storage*>(image->owner);
}

const char* bcid_itk_write(const char* path, const std::size_t size[3], const double spacing_mm[3],
                           const double origin_mm[3], const double direction[9], const float* values,
                           int labels) {
    try {
        register_formats();
        const std::size_t n = size[0] * size[1] * size[2];
        if (labels != 0) {
            auto out = with_geometry<LabelImage>(size, spacing_mm, origin_mm, direction);
            short* data = out->GetBufferPointer();
            for (std::size_t v = 0; v < n; ++v) data[v] = static_cast<short>(std::round(values[v]));
            write_itk(path, out.GetPointer());
        } else {
            auto out = with_geometry<FloatImage>(size, spacing_mm, origin_mm, direction);
            std::copy(values, values + n, out->GetBufferPointer());
            write_itk(path, out.GetPointer());
        }
        return nullptr;
    } catch (const itk::ExceptionObject& e) {
        return copy_message(itk_message(e));
    } catch (const std::bad_alloc&) {
        return copy_message(kNoMemoryMessage);
    }
}

void bcid_itk_free_error(const char* message) {
    if (message != kNoMemoryMessage) std::free(const_cast<char*>(message));
}
}

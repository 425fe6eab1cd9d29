// Images through ITK (the module libbcid_itk.so, loaded on first use): NIfTI, NRRD and
// MetaImage with their geometry, millimetres on disk.
#include <bcid/imaging/image_io.hpp>

#include "itk_loader.hpp"

#include <bcid/core/atomic_file.hpp>
#include <bcid/core/error.hpp>
#include <bcid/core/input_limits.hpp>

#include <zlib.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace bcid::imaging {

namespace fs = std::filesystem;

namespace {

constexpr double kMetresPerMillimetre = 1e-3;
// Most voxels read: 2^31 (8 GiB of float), beyond any CT or MR volume of one organ.
constexpr Index kMaxVoxels = Index{1} << 31;
// A NIfTI-1 file's voxels start at vox_offset, at least its 348-byte header and 4 bytes of
// extension flags.
constexpr Index kNiftiMinimumOffset = 352;
// Largest length (mm) a NIfTI header's spacing, offsets and sform may hold: a kilometre.
constexpr double kMaxNiftiLength = 1e6;

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string trimmed(const std::string& value) {
    const auto first = value.find_first_not_of(" \t");
    if (first == std::string::npos) return "";
    return value.substr(first, value.find_last_not_of(" \t") - first + 1);
}

// ITK 5.2's MetaIO copies each header key into a 255-byte buffer with strcpy and each value
// into 4096 slots, reading a key up to the next '=' across lines: a longer key or value
// overflows it (the image_mha fuzz target found one). The header is checked here first: lines
// of "key = value" up to ElementDataFile, keys of printable characters shorter than 255 and
// given once, values of at most 4000 characters (arrays of numbers) or 254 (the others), NDims 2
// or 3. Returns the fields and where the
// data of a LOCAL ElementDataFile starts.
struct MetaImageHeader {
    std::map<std::string, std::string> fields;  ///< key -> value, trimmed
    std::streamoff local_data = -1;             ///< offset of LOCAL data, -1 for a data file
};

// NrrdIO formats a field it cannot parse into an error message of about 1 KiB with sprintf, the
// field's value included: a longer value overflows its stack buffer (the image_nrrd fuzz target:
// a 1040-character "space:" line). Field lines (not comments) up to the blank line that ends the
// header are held to kMaxNrrdFieldLine characters, far above any field's real length (the
// space directions of an oblique 3D image at full precision take about 200).
constexpr std::size_t kMaxNrrdFieldLine = 600;

void check_nrrd_header(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::string line;
    int number = 0;
    while (std::getline(in, line) && number < 10000) {
        ++number;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) return;  // the end of an attached header
        if (line.front() == '#') continue;
        if (line.size() > kMaxNrrdFieldLine)
            fail("{}: header line {} has {} characters; bcid reads NRRD fields of at most {}", path.string(), number,
                 line.size(), kMaxNrrdFieldLine);
    }
}

// MetaImage's geometric fields: 1 for NDims numbers, 2 for NDims x NDims.
const std::map<std::string, int> kMetaArrayFields{
    {"DimSize", 1},         {"ElementSpacing", 1}, {"ElementSize", 1}, {"Offset", 1},
    {"Position", 1},        {"Origin", 1},         {"CenterOfRotation", 1},
    {"TransformMatrix", 2}, {"Rotation", 2},       {"Orientation", 2}};

// MetaIO's buffer for a field's text value (MetaObject's fixed char arrays).
constexpr std::size_t kMetaStringValue = 255;

MetaImageHeader check_metaimage_header(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::string line;
    int number = 0;
    MetaImageHeader header;
    std::size_t ndims = 0;
    while (std::getline(in, line)) {
        ++number;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.find_first_not_of(" \t") == std::string::npos) continue;
        const auto equals = line.find('=');
        if (equals == std::string::npos)
            fail("{}: header line {} is not 'key = value'", path.string(), number);
        std::string key = line.substr(0, equals);
        key.erase(key.find_last_not_of(" \t") + 1);
        key.erase(0, key.find_first_not_of(" \t"));
        if (key.empty() || key.size() >= 255)
            fail("{}: header line {} has a key of {} characters (1 to 254)", path.string(), number, key.size());
        for (const char c : key)
            if (c < 0x21 || c > 0x7e)
                fail("{}: header line {} has a key with a control or non-ASCII character", path.string(), number);
        // MetaIO parses values with C string functions: a NUL or another control byte in one
        // (the fuzz target's ClearFields heap corruption came with them) is refused.
        if (std::any_of(line.begin() + static_cast<std::ptrdiff_t>(equals) + 1, line.end(),
                        [](char c) { return (c >= 0 && c < 0x20 && c != '\t') || c == 0x7f; }))
            fail("{}: header line {} has a value with a control character", path.string(), number);
        if (line.find('=', equals + 1) != std::string::npos)
            fail("{}: header line {} has a second '=' (one 'key = value' a line)", path.string(), number);
        if (!header.fields.emplace(key, trimmed(line.substr(equals + 1))).second)
            fail("{}: header line {} gives {} a second time", path.string(), number, key);
        if (line.size() - equals - 1 > 4000)
            fail("{}: header line {} has a value of {} characters (at most 4000)", path.string(), number,
                 line.size() - equals - 1);
        // MetaIO copies the value of a field that is not an array of numbers (ObjectType, Name,
        // Comment, ElementType, ...) into a 255-byte buffer with strcpy: a longer one overflows it
        // (the image_mha fuzz target: an ObjectType of 272 bytes).
        if (!kMetaArrayFields.contains(key) && trimmed(line.substr(equals + 1)).size() >= kMetaStringValue)
            fail("{}: header line {}: the value of {} has {} characters (at most {})", path.string(), number, key,
                 trimmed(line.substr(equals + 1)).size(), kMetaStringValue - 1);
        // MetaIO reads NDims values for every array field: a huge NDims hangs it.
        if (key == "NDims") {
            const std::string digits = trimmed(line.substr(equals + 1));
            if (digits != "2" && digits != "3")
                fail("{}: NDims = {}; bcid reads 3D images (2D as one slice)", path.string(),
                     digits.substr(0, 40));
            ndims = digits == "2" ? 2 : 3;
        }
        // MetaIO allocates CompressedDataSize bytes before it reads them: a size beyond the
        // file (for LOCAL data, the only one MetaIO reads whole from here) asks for terabytes.
        if (key == "CompressedDataSize") {
            const std::string value = trimmed(line.substr(equals + 1));
            std::uintmax_t size = 0;
            const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), size);
            if (value.empty() || error != std::errc() || end != value.data() + value.size() ||
                size > fs::file_size(path))
                fail("{}: CompressedDataSize = {} is not a byte count within the file ({} bytes)", path.string(),
                     value.substr(0, 40), fs::file_size(path));
        }
        // MetaIO reads NDims numbers for each geometric field (NDims squared for a matrix) and
        // fills what is missing from memory; ITK then throws on a zero spacing, which has left
        // MetaIO's fields corrupt (the fuzz target's heap corruption): each is checked in full.
        if (const auto counts = kMetaArrayFields.find(key); counts != kMetaArrayFields.end()) {
            if (ndims == 0) fail("{}: header line {}: {} before NDims", path.string(), number, key);
            const std::size_t expected = counts->second == 2 ? ndims * ndims : ndims;
            std::istringstream values(line.substr(equals + 1));
            std::vector<double> numbers;
            std::string word;
            while (values >> word) {
                char* end = nullptr;
                const double v = std::strtod(word.c_str(), &end);
                if (end != word.c_str() + word.size() || !std::isfinite(v))
                    fail("{}: header line {}: {} has '{}', not a finite number", path.string(), number, key,
                         word.substr(0, 40));
                numbers.push_back(v);
            }
            if (numbers.size() != expected)
                fail("{}: header line {}: {} has {} numbers, NDims = {} needs {}", path.string(), number, key,
                     numbers.size(), ndims, expected);
            const bool positive = key == "ElementSpacing" || key == "ElementSize" || key == "DimSize";
            for (const double v : numbers)
                if (positive && !(v > 0.0))
                    fail("{}: header line {}: {} must be positive, got {}", path.string(), number, key, v);
        }
        if (key == "ElementDataFile") {
            // LOCAL or a file name: MetaIO copies it without a bound (the image_mha fuzz
            // target's heap overflows and corruptions came from names of control or non-ASCII bytes).
            const std::string value = trimmed(line.substr(equals + 1));
            if (value.empty() || std::any_of(value.begin(), value.end(), [](char c) { return c < 0x20 || c > 0x7e; }))
                fail("{}: header line {}: ElementDataFile is empty or has a control or non-ASCII character "
                     "(LOCAL or a file name of printable ASCII)",
                     path.string(), number);
            // A name with '%' is a printf pattern to MetaIO, which formats it with the header's
            // numbers (a crash on a '%s'); LIST reads file names from the lines after it.
            if (value.find('%') != std::string::npos || lower(value) == "list" || value.find(' ') != std::string::npos)
                fail("{}: header line {}: ElementDataFile '{}' is a file list or pattern; bcid reads LOCAL data or "
                     "one data file",
                     path.string(), number, value.substr(0, 80));
            if (lower(value) == "local") header.local_data = static_cast<std::streamoff>(in.tellg());
            return header;
        }
        if (number > 1000) break;
    }
    fail("{}: no ElementDataFile line ends the MetaImage header", path.string());
}

// Where a NIfTI file's voxels start and how many bytes they take as stored.
struct NiftiLayout {
    Index vox_offset = kNiftiMinimumOffset;
    Index data_bytes = 0;
};

// How an attached-header file stores its voxels, from the extension and the header's own keys
// (read once): whether they may take fewer bytes than they declare (compressed or text), and
// where a zlib or gzip stream of them starts (the whole file for .nii.gz, after the blank line
// that ends a NRRD header, after MetaImage's "ElementDataFile = LOCAL"; -1 when there is none
// bcid can check: raw data, or a text or bzip2 encoding, which ITK checks itself).
struct VoxelStorage {
    bool may_be_smaller = false;
    std::streamoff compressed_offset = -1;
    /// Raw voxels: where they start (the NIfTI header's size, a LOCAL MetaImage's header), -1
    /// when they are in another file.
    std::streamoff raw_offset = 0;
    /// The bytes the compressed stream must take exactly (a MetaImage's CompressedDataSize:
    /// MetaIO inflates that much and leaves the voxels uninitialised, reporting nothing, when the
    /// stream ends before or goes on after it); -1: not checked.
    Index compressed_size = -1;
};

VoxelStorage voxel_storage(const fs::path& path, const std::string& name) {
    if (ends_with(name, ".nii.gz")) return {true, 0, -1};
    if (ends_with(name, ".nii")) return {false, -1, kNiftiMinimumOffset};
    std::ifstream in(path, std::ios::binary);
    std::string head(64 * 1024, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
    const std::string low = lower(head);
    if (ends_with(name, ".nrrd")) {
        const auto encoding = low.find("\nencoding:");
        if (encoding == std::string::npos) return {true, -1};  // ITK refuses it below
        const std::string value = low.substr(encoding + 11, low.find('\n', encoding + 1) - encoding - 11);
        const auto end = head.find("\n\n");
        // Raw voxels after the blank line that ends the header.
        if (value.find("raw") != std::string::npos)
            return {false, -1, end != std::string::npos ? static_cast<std::streamoff>(end + 2) : 0};
        return {true, value.find("gz") != std::string::npos && end != std::string::npos
                          ? static_cast<std::streamoff>(end + 2)
                          : -1};
    }
    // MetaImage: MetaIO takes a boolean as true when its value starts with T, t or 1 (and
    // BinaryData as false when it is missing: text voxels, which ITK parses itself).
    const MetaImageHeader meta = check_metaimage_header(path);
    const auto is_true = [&](const char* key) {
        const auto f = meta.fields.find(key);
        return f != meta.fields.end() && !f->second.empty() && std::string("Tt1").find(f->second.front()) != std::string::npos;
    };
    if (is_true("CompressedData")) {
        VoxelStorage storage{true, meta.local_data, -1};
        if (meta.local_data >= 0) {
            // Without a CompressedDataSize MetaIO reads the stream into uninitialised voxels
            // when it does not inflate whole, reporting nothing: ITK always writes the size.
            const auto size = meta.fields.find("CompressedDataSize");  // a byte count (checked)
            if (size == meta.fields.end())
                fail("{}: compressed LOCAL data without a CompressedDataSize", path.string());
            storage.compressed_size = static_cast<Index>(std::stoull(size->second));
        }
        return storage;
    }
    if (!is_true("BinaryData")) return {true, -1, -1};
    return {false, -1, meta.local_data};
}

// The bytes the zlib or gzip stream from `offset` of `path` inflates to; throws bcid::Error
// naming the file if the stream is corrupt or ends early. ITK 5.2's NrrdIO leaks its state on
// a gzip stream that ends early, and its NIfTI and MetaImage readers read short data silently:
// the stream is checked here before ITK reads it.
Index inflated_bytes(const fs::path& path, std::streamoff offset, Index* consumed = nullptr) {
    std::ifstream in(path, std::ios::binary);
    in.seekg(offset);
    z_stream z{};
    if (inflateInit2(&z, 15 + 32) != Z_OK)  // zlib or gzip, by its header
        fail("{}: cannot start inflating the voxels", path.string());
    std::vector<unsigned char> input(1 << 16), output(1 << 16);
    Index total = 0;
    int status = Z_OK;
    while (status != Z_STREAM_END) {
        if (z.avail_in == 0) {
            in.read(reinterpret_cast<char*>(input.data()), static_cast<std::streamsize>(input.size()));
            z.avail_in = static_cast<unsigned>(in.gcount());
            z.next_in = input.data();
            if (z.avail_in == 0) break;  // the file ended inside the stream
        }
        z.avail_out = static_cast<unsigned>(output.size());
        z.next_out = output.data();
        status = inflate(&z, Z_NO_FLUSH);
        total += static_cast<Index>(output.size() - z.avail_out);
        if (status != Z_OK && status != Z_STREAM_END && status != Z_BUF_ERROR) break;
    }
    inflateEnd(&z);
    if (status != Z_STREAM_END)
        fail("{}: the compressed voxels are corrupt or end early (after {} bytes)", path.string(), total);
    if (consumed) *consumed = static_cast<Index>(z.total_in);
    return total;
}

// A data file's skip (bytes before its voxels) is at most this.
constexpr Index kMaxSkipBytes = Index{1} << 50;

// The fields of a NRRD header ("key: value", keys lower case), up to the blank line that ends
// an attached header.
std::map<std::string, std::string> nrrd_fields(const fs::path& path) {
    std::map<std::string, std::string> fields;
    std::ifstream in(path, std::ios::binary);
    std::string line;
    for (int number = 0; std::getline(in, line) && number < 10000; ++number) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) break;
        if (line.front() == '#' || line.find(":=") != std::string::npos) continue;
        const auto colon = line.find(": ");
        if (colon == std::string::npos) continue;
        fields[lower(line.substr(0, colon))] = line.substr(colon + 2);
    }
    return fields;
}

// Checks the voxel data of a header whose voxels are in another file (a NRRD's "data file", a
// MetaImage's ElementDataFile other than LOCAL): the file exists and holds the declared bytes
// after its skip (inflated, when compressed). MetaIO and NrrdIO read a short data file
// silently (a .mhd whose .raw held half its voxels gave half an organ). Returns false when the
// voxels are in the header's own file. Lists and file-name patterns, text encodings and skips
// counted from the end are left to ITK.
bool check_detached_data(const fs::path& path, const std::string& name, Index declared_bytes) {
    std::string file, encoding;
    Index skip = 0;
    if (ends_with(name, ".nrrd") || ends_with(name, ".nhdr")) {
        const auto fields = nrrd_fields(path);
        const auto find = [&](const char* a, const char* b) {
            auto it = fields.find(a);
            if (it == fields.end()) it = fields.find(b);
            return it == fields.end() ? std::string() : it->second;
        };
        file = find("data file", "datafile");
        if (file.empty()) return false;
        encoding = lower(find("encoding", "encoding"));
        const std::string bytes = find("byte skip", "byteskip");
        if (!bytes.empty()) skip = std::strtoll(bytes.c_str(), nullptr, 10);
        if (encoding != "raw" && encoding != "gzip" && encoding != "gz") return true;
    } else if (ends_with(name, ".mha") || ends_with(name, ".mhd")) {
        const MetaImageHeader meta = check_metaimage_header(path);
        if (meta.local_data >= 0) return false;
        const auto field = [&](const char* key) {
            const auto f = meta.fields.find(key);
            return f == meta.fields.end() ? std::string() : f->second;
        };
        file = field("ElementDataFile");
        const auto is_true = [&](const std::string& v) { return !v.empty() && std::string("Tt1").find(v.front()) != std::string::npos; };
        if (!is_true(field("BinaryData"))) return true;
        encoding = is_true(field("CompressedData")) ? "gzip" : "raw";
        if (!field("HeaderSize").empty()) skip = std::strtoll(field("HeaderSize").c_str(), nullptr, 10);
    } else {
        return false;
    }
    if (file.rfind("LIST", 0) == 0 || file.find('%') != std::string::npos || file.find(' ') != std::string::npos ||
        skip < 0)
        return true;
    // A skip beyond any file (and the sum below) stays far from Index's range.
    skip = std::min<Index>(skip, kMaxSkipBytes);
    const fs::path data = fs::path(file).is_absolute() ? fs::path(file) : path.parent_path() / file;
    std::error_code ec;
    if (!fs::is_regular_file(data, ec)) fail("{}: its data file {} does not exist", path.string(), data.string());
    if (encoding == "raw") {
        const auto bytes = static_cast<Index>(fs::file_size(data, ec));
        if (bytes < declared_bytes + skip)
            fail("{}: declares {} bytes of voxels, its data file {} holds {} after a skip of {} (truncated?)",
                 path.string(), declared_bytes, data.string(), std::max<Index>(0, bytes - skip), skip);
    } else if (const Index inflated = inflated_bytes(data, 0); inflated < declared_bytes + skip) {
        fail("{}: declares {} bytes of voxels, its compressed data file {} holds {} (truncated?)", path.string(),
             declared_bytes, data.string(), inflated);
    }
    return true;
}

// Refuses a header that declares more voxel data than its file can hold: a truncated file, or
// one whose sizes would exhaust memory before ITK noticed (ITK reads short files silently).
void check_declared_size(const fs::path& path, const std::string& name, Index declared_bytes,
                         const std::optional<NiftiLayout>& nifti) {
    if (check_detached_data(path, name, declared_bytes)) return;
    if (ends_with(name, ".nhdr") || ends_with(name, ".mhd")) return;  // no data file named: ITK refuses it
    const auto bytes = static_cast<Index>(fs::file_size(path));
    if (nifti) {
        // The voxels as stored (int16 with an intercept is still int16 on disk), after the
        // header and its extensions.
        const Index needed = nifti->vox_offset + nifti->data_bytes;
        if (ends_with(name, ".nii")) {
            if (needed > bytes)
                fail("{}: declares {} bytes of voxels from byte {}, the file holds {} after it (truncated?)",
                     path.string(), nifti->data_bytes, nifti->vox_offset,
                     std::max<Index>(0, bytes - nifti->vox_offset));
            return;
        }
        if (nifti->data_bytes / kMaxCompressionRatio > bytes)
            fail("{}: declares {} bytes of voxels, more than {} times the file's {} bytes", path.string(),
                 nifti->data_bytes, kMaxCompressionRatio, bytes);
        const Index inflated = inflated_bytes(path, 0);
        if (inflated < needed)
            fail("{}: declares {} bytes of voxels from byte {}, its compressed data holds {} after it (truncated?)",
                 path.string(), nifti->data_bytes, nifti->vox_offset, std::max<Index>(0, inflated - nifti->vox_offset));
        return;
    }
    if (const VoxelStorage storage = voxel_storage(path, name); storage.may_be_smaller) {
        if (declared_bytes / kMaxCompressionRatio > bytes)
            fail("{}: declares {} bytes of voxels, more than {} times the file's {} bytes", path.string(),
                 declared_bytes, kMaxCompressionRatio, bytes);
        if (storage.compressed_offset >= 0) {
            const Index header = ends_with(name, ".nii.gz") ? kNiftiMinimumOffset : 0;
            Index consumed = 0;
            const Index inflated = inflated_bytes(path, storage.compressed_offset, &consumed);
            if (storage.compressed_size >= 0 && consumed != storage.compressed_size)
                fail("{}: the compressed voxels take {} bytes, the header's CompressedDataSize says {}",
                     path.string(), consumed, storage.compressed_size);
            if (inflated < declared_bytes + header)
                fail("{}: declares {} bytes of voxels, its compressed data holds {} (truncated?)",
                     path.string(), declared_bytes, inflated - header);
        }
    } else if (storage.raw_offset >= 0 && declared_bytes + static_cast<Index>(storage.raw_offset) > bytes) {
        fail("{}: declares {} bytes of voxels, the file holds {} after its {}-byte header (truncated?)",
             path.string(), declared_bytes, std::max<Index>(0, bytes - static_cast<Index>(storage.raw_offset)),
             static_cast<Index>(storage.raw_offset));
    }
}

// The NIfTI header's geometry must be finite before ITK sees it: ITK 5.2 builds its direction
// from the qform or sform with vnl's SVD, which aborts the process on a NaN or infinity.
// NIfTI-1 (348-byte header, float fields) and NIfTI-2 (540 bytes, double fields), either byte
// order, .nii or .nii.gz. Returns where the voxels start and how many bytes they take as stored
// (before scl_slope and scl_inter, which ITK applies and reports as float voxels).
NiftiLayout check_nifti_geometry(const fs::path& path, const std::string& name) {
    std::array<unsigned char, 540> h{};
    int got = 0;
    if (ends_with(name, ".nii.gz")) {
        gzFile gz = gzopen(path.c_str(), "rb");
        if (gz == nullptr) fail("{}: cannot open the file", path.string());
        got = gzread(gz, h.data(), static_cast<unsigned>(h.size()));
        gzclose(gz);
    } else {
        std::ifstream in(path, std::ios::binary);
        in.read(reinterpret_cast<char*>(h.data()), static_cast<std::streamsize>(h.size()));
        got = static_cast<int>(in.gcount());
    }
    const auto read = [&](std::size_t at, std::size_t size, bool swap) {
        std::array<unsigned char, 8> b{};
        std::copy(h.begin() + static_cast<std::ptrdiff_t>(at),
                  h.begin() + static_cast<std::ptrdiff_t>(at + size), b.begin());
        if (swap) std::reverse(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(size));
        return b;
    };
    const auto int32 = [&](std::size_t at, bool swap) {
        std::int32_t v;
        const auto b = read(at, 4, swap);
        std::memcpy(&v, b.data(), 4);
        return v;
    };
    const auto real = [&](std::size_t at, bool wide, bool swap) {
        const auto b = read(at, wide ? 8 : 4, swap);
        if (wide) {
            double d;
            std::memcpy(&d, b.data(), 8);
            return d;
        }
        float f;
        std::memcpy(&f, b.data(), 4);
        return static_cast<double>(f);
    };
    if (got < 348) fail("{}: the NIfTI header is cut short ({} bytes)", path.string(), got);
    bool swap = false, wide = false;
    if (int32(0, false) == 348) {
    } else if (int32(0, true) == 348) {
        swap = true;
    } else if (int32(0, false) == 540 || int32(0, true) == 540) {
        wide = true;
        swap = int32(0, false) != 540;
        if (got < 540) fail("{}: the NIfTI-2 header is cut short ({} bytes)", path.string(), got);
    } else {
        // ITK's NIfTI library accepted a header of any size here and then overran its buffer.
        fail("{}: not a NIfTI file (its header size field is {}, not 348 or 540)", path.string(),
             int32(0, false));
    }
    // The byte order as the NIfTI library decides it (need_nhdr_swap): from dim[0] when it is not
    // 0 (1..7 as read, or 1..7 swapped), from the header size otherwise. Deciding it from the
    // header size alone read a swapped file's geometry in the wrong order (a fuzz finding of
    // image_nii: the true values overflowed vnl's float matrix, which aborted the process).
    const auto int16 = [&](std::size_t at, bool byte_swap) {
        std::int16_t v;
        const auto b = read(at, 2, byte_swap);
        std::memcpy(&v, b.data(), 2);
        return static_cast<std::int64_t>(v);
    };
    const auto int64 = [&](std::size_t at, bool byte_swap) {
        std::int64_t v;
        const auto b = read(at, 8, byte_swap);
        std::memcpy(&v, b.data(), 8);
        return v;
    };
    const auto dim0 = [&](bool byte_swap) { return wide ? int64(16, byte_swap) : int16(40, byte_swap); };
    if (dim0(false) != 0) {
        if (dim0(false) >= 1 && dim0(false) <= 7) swap = false;
        else if (dim0(true) >= 1 && dim0(true) <= 7) swap = true;
        else
            fail("{}: the NIfTI header's dim[0] is {} in either byte order, not 1 to 7", path.string(),
                 dim0(false));
    }
    // Offsets of pixdim[8], quatern_b..qoffset_z (6) and srow_x..srow_z (12) in each version.
    const std::size_t pixdim = wide ? 104 : 76, quatern = wide ? 352 : 256, srow = wide ? 400 : 280;
    const std::size_t step = wide ? 8 : 4;
    // Finite, and within what a scanner writes (lengths in mm): extreme finite values made the
    // same SVD iterate without end (a fuzz finding).
    const auto bounded = [](double v, double limit) { return std::isfinite(v) && std::abs(v) <= limit; };
    for (std::size_t k = 0; k < 8; ++k)
        if (!bounded(real(pixdim + k * step, wide, swap), kMaxNiftiLength))
            fail("{}: the NIfTI header's pixdim[{}] is not finite or beyond {} mm", path.string(), k,
                 kMaxNiftiLength);
    for (std::size_t k = 0; k < 6; ++k)
        if (!bounded(real(quatern + k * step, wide, swap), k < 3 ? 1.0 + 1e-6 : kMaxNiftiLength))
            fail("{}: the NIfTI header's qform (quaternion or offset) is not finite or out of range",
                 path.string());
    for (std::size_t k = 0; k < 12; ++k)
        if (!bounded(real(srow + k * step, wide, swap), kMaxNiftiLength))
            fail("{}: the NIfTI header's sform is not finite or beyond {} mm", path.string(),
                 kMaxNiftiLength);
    // The stored voxels: dim[1..dim[0]] of bitpix bits each, from vox_offset (a float in
    // NIfTI-1, an integer in NIfTI-2; extensions sit between the header and it).
    NiftiLayout layout;
    const std::int64_t dims = std::clamp<std::int64_t>(dim0(swap), 1, 7);
    const std::int64_t bitpix = int16(wide ? 14 : 72, swap);
    if (bitpix <= 0 || bitpix % 8 != 0)
        fail("{}: the NIfTI header's bitpix is {}, not a positive multiple of 8", path.string(), bitpix);
    layout.data_bytes = bitpix / 8;
    for (std::int64_t a = 1; a <= dims; ++a) {
        const std::int64_t n = wide ? int64(16 + 8 * static_cast<std::size_t>(a), swap)
                                    : int16(40 + 2 * static_cast<std::size_t>(a), swap);
        if (n <= 0) fail("{}: the NIfTI header's dim[{}] is {}", path.string(), a, n);
        if (layout.data_bytes > std::numeric_limits<Index>::max() / 2 / n)
            fail("{}: the NIfTI header declares more voxels than bcid reads", path.string());
        layout.data_bytes *= n;
    }
    const double offset = wide ? static_cast<double>(int64(168, swap)) : real(108, false, swap);
    const Index minimum = wide ? 544 : kNiftiMinimumOffset;
    // NIfTI-1 readers take a vox_offset below the header's end as the header's end.
    layout.vox_offset = std::isfinite(offset) && offset >= static_cast<double>(minimum) && offset < 1e15
                            ? static_cast<Index>(offset)
                            : minimum;
    return layout;
}

// A result of the module, freed with it.
using ModuleImage = std::unique_ptr<const BcidItkImage, void (*)(const BcidItkImage*)>;

// Throws bcid::Error naming `source` when the module reports an error.
void check_module_image(const BcidItkImage& image, const std::string& source) {
    if (image.error == BCID_ITK_NO_READER) fail("{}: not a readable NIfTI, NRRD or MetaImage file", source);
    if (image.error == BCID_ITK_EXCEPTION) fail("{}: cannot read the image ({})", source, image.message);
    if (image.error == BCID_ITK_OUT_OF_MEMORY) fail("{}: not enough memory to read the image", source);
}

}  // namespace

bool is_image_path(const fs::path& path) {
    const std::string name = lower(path.filename().string());
    for (const char* ext : {".nii", ".nii.gz", ".nrrd", ".nhdr", ".mha", ".mhd"})
        if (ends_with(name, ext)) return true;
    return false;
}

Image3 read_image(const fs::path& path) {
    const std::string source = path.string();
    if (!is_image_path(path))
        fail("{}: unknown image extension (supported: .nii, .nii.gz, .nrrd, .nhdr, .mha, .mhd)",
             source);
    std::error_code ec;
    if (!fs::exists(path, ec)) fail("{}: no such file", source);
    if (!fs::is_regular_file(path, ec)) fail("{}: not a regular file", source);
    const std::string name = lower(path.filename().string());
    std::optional<NiftiLayout> nifti;
    if (ends_with(name, ".nii") || ends_with(name, ".nii.gz")) nifti = check_nifti_geometry(path, name);
    if (ends_with(name, ".mha") || ends_with(name, ".mhd")) (void)check_metaimage_header(path);
    if (ends_with(name, ".nrrd") || ends_with(name, ".nhdr")) check_nrrd_header(path);
    const detail::ItkModule& itk = detail::itk_module(source, "read the image");
    const ModuleImage header(itk.read_header(source.c_str()), itk.free_image);
    check_module_image(*header, source);
    const unsigned dims = header->dims;
    if (dims < 2 || dims > 3)
        fail("{}: a {}-dimensional image; bcid reads 3D images (2D as one slice)", source, dims);
    Index voxels = 1;
    for (unsigned a = 0; a < dims; ++a) {
        const auto n = static_cast<Index>(header->file_size[a]);
        if (n <= 0) fail("{}: axis {} has no voxels", source, a);
        if (voxels > kMaxVoxels / n)
            fail("{}: more than {} voxels declared; bcid reads at most that many", source, kMaxVoxels);
        voxels *= n;
    }
    check_declared_size(path, lower(path.filename().string()),
                        voxels * static_cast<Index>(header->components) * static_cast<Index>(header->component_bytes),
                        nifti);
    const ModuleImage read(itk.read(source.c_str()), itk.free_image);
    check_module_image(*read, source);
    Image3 image;
    for (unsigned a = 0; a < 3; ++a) {
        image.size[a] = static_cast<Index>(read->size[a]);
        image.spacing[a] = read->spacing_mm[a] * kMetresPerMillimetre;
        image.origin[a] = read->origin_mm[a] * kMetresPerMillimetre;
        for (unsigned b = 0; b < 3; ++b) image.direction(a, b) = read->direction[3 * a + b];
    }
    try {
        image.values.assign(read->values, read->values + image.num_voxels());
    } catch (const std::bad_alloc&) {
        fail("{}: not enough memory to read the image", source);
    }
    check_image(image, source);
    return image;
}

void write_image(const fs::path& path, const Image3& image, PixelKind kind) {
    const std::string source = path.string();
    if (!is_image_path(path))
        fail("{}: unknown image extension (bcid writes .nii, .nii.gz, .nrrd, .mha)", source);
    if (lower(path.extension().string()) == ".nhdr" || lower(path.extension().string()) == ".mhd")
        fail("{}: detached headers are not written (the data file could not be renamed with "
             "it); write .nrrd or .mha",
             source);
    check_image(image, source);
    if (kind == PixelKind::Label)
        for (std::size_t v = 0; v < image.values.size(); ++v) {
            const float value = std::round(image.values[v]);
            if (value < std::numeric_limits<short>::min() || value > std::numeric_limits<short>::max())
                fail("{}: voxel {} holds {}, outside the 16-bit labels", source, v, image.values[v]);
        }
    const detail::ItkModule& itk = detail::itk_module(source, "write the image");
    std::size_t size[3];
    double spacing[3], origin[3], direction[9];
    for (unsigned a = 0; a < 3; ++a) {
        size[a] = static_cast<std::size_t>(image.size[a]);
        spacing[a] = image.spacing[a] / kMetresPerMillimetre;
        origin[a] = image.origin[a] / kMetresPerMillimetre;
        for (unsigned b = 0; b < 3; ++b) direction[3 * a + b] = image.direction(a, b);
    }
    write_atomically(path, [&](const fs::path& temporary) {
        const std::unique_ptr<const char, void (*)(const char*)> error(
            itk.write(temporary.c_str(), size, spacing, origin, direction, image.values.data(),
                      kind == PixelKind::Label ? 1 : 0),
            itk.free_error);
        if (error) fail("{}: cannot write the image ({})", source, error.get());
    });
}

}  // namespace bcid::imaging

// Checks of input files before a library reads them: size, and the counts a VTK XML file
// declares (VTK allocates what they say before it finds the data missing).
#include "input_guard.hpp"

#include "file_access.hpp"

#include <bcid/core/input_limits.hpp>

#include <vtkCellArray.h>
#include <vtkDataArray.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>
#include <string_view>
#include <system_error>

namespace bcid::mesh::io::detail {

namespace fs = std::filesystem;

std::uintmax_t check_input_file(const fs::path& path) {
    require_readable_file(path);
    std::error_code ec;
    const std::uintmax_t size = fs::file_size(path, ec);
    if (ec) fail("{}: cannot read the file size ({})", path.string(), ec.message());
    if (size == 0) fail("{}: the file is empty (no points, no cells)", path.string());
    if (size > kMaxInputFileBytes)
        fail("{}: the file is {} bytes, larger than bcid reads ({} GiB)", path.string(), size,
             kMaxInputFileBytes >> 30);
    return size;
}

std::string read_input_bytes(const fs::path& path) {
    const std::uintmax_t size = check_input_file(path);
    std::string bytes(static_cast<size_t>(size), '\0');
    std::ifstream in(path, std::ios::binary);
    in.read(bytes.data(), static_cast<std::streamsize>(size));
    bytes.resize(static_cast<size_t>(std::max<std::streamsize>(in.gcount(), 0)));
    if (bytes.empty()) fail("{}: cannot read the file", path.string());
    return bytes;
}

namespace {

// Bytes of a PLY scalar type (binary), or 0 if the name is not one.
int ply_type_size(std::string_view type) {
    if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
    if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
    if (type == "int" || type == "uint" || type == "int32" || type == "uint32" ||
        type == "float" || type == "float32")
        return 4;
    if (type == "double" || type == "float64") return 8;
    return 0;
}

}  // namespace

namespace {

// vtkPLY reads an ASCII element from one line and dereferences a word for each property: every
// line must hold its element's words (a list: its length, then that many).
struct PlyProperty {
    bool list = false;
    int count_size = 0;  // bytes of a list's length
    int size = 0;        // bytes of the value, or of each list item
    bool indices = false;      // the face element's vertex_indices: items must name a vertex
    bool item_signed = true;   // an integer item type is signed
    bool item_integer = true;  // the items are integers
};

// vtkPLYReader builds its cells from the face lists before any check: every index must name
// one of the vertices.
void check_ply_index(std::int64_t index, std::int64_t vertices, std::int64_t face, const std::string& source) {
    if (index < 0 || index >= vertices)
        fail("{}: PLY face {} names vertex {}, the file has {} vertices", source, face, index, vertices);
}

// Binary elements: every list's length (as stored) and items must lie inside the file.
void check_ply_binary_body(const std::string& bytes, size_t at,
                           const std::vector<std::int64_t>& counts,
                           const std::vector<std::vector<PlyProperty>>& lists, bool big_endian,
                           std::int64_t vertices, const std::string& source) {
    auto pos = static_cast<std::uint64_t>(at == std::string::npos ? bytes.size() : at + 1);
    const auto size = static_cast<std::uint64_t>(bytes.size());
    for (size_t e = 0; e < counts.size(); ++e)
        for (std::int64_t i = 0; i < counts[e]; ++i)
            for (const PlyProperty& p : lists[e]) {
                std::uint64_t length = 1;
                if (p.list) {
                    if (pos + static_cast<std::uint64_t>(p.count_size) > size) length = size;
                    else {
                        length = 0;
                        for (int b = 0; b < p.count_size; ++b) {
                            const int k = big_endian ? b : p.count_size - 1 - b;
                            length = (length << 8) |
                                     static_cast<unsigned char>(bytes[pos + static_cast<std::uint64_t>(k)]);
                        }
                        pos += static_cast<std::uint64_t>(p.count_size);
                    }
                }
                if (length > size || pos + length * static_cast<std::uint64_t>(p.size) > size)
                    fail("{}: PLY binary data ends inside element {} of '{}' (item {})", source, i,
                         e, length);
                if (p.indices && p.item_integer)
                    for (std::uint64_t k = 0; k < length; ++k) {
                        std::uint64_t raw = 0;
                        for (int b = 0; b < p.size; ++b) {
                            const int byte = big_endian ? b : p.size - 1 - b;
                            raw = (raw << 8) | static_cast<unsigned char>(
                                                   bytes[pos + k * static_cast<std::uint64_t>(p.size) +
                                                         static_cast<std::uint64_t>(byte)]);
                        }
                        std::int64_t value = static_cast<std::int64_t>(raw);
                        const int bits = 8 * p.size;
                        if (p.item_signed && bits < 64 && (raw >> (bits - 1)) != 0)
                            value = static_cast<std::int64_t>(raw) - (std::int64_t{1} << bits);
                        check_ply_index(value, vertices, i, source);
                    }
                pos += length * static_cast<std::uint64_t>(p.size);
            }
}

// Every ASCII value is a number (vtkPLY converts words with atoi and strtod, and rewrites a
// word that starts with "vertex_index" in place: a segfault on a mutated file).
void check_ply_number(const std::string& word, std::int64_t line, const std::string& source) {
    char* end = nullptr;
    (void)std::strtod(word.c_str(), &end);
    if (word.empty() || end != word.c_str() + word.size())
        fail("{}: PLY data line {}: '{}' is not a number", source, line, word.substr(0, 40));
}

void check_ply_ascii_body(const std::string& bytes, size_t at, const std::vector<std::int64_t>& counts,
                          const std::vector<std::vector<PlyProperty>>& lists, std::int64_t vertices,
                          const std::string& source) {
    std::int64_t line_number = 0;
    for (size_t e = 0; e < counts.size(); ++e)
        for (std::int64_t i = 0; i < counts[e]; ++i) {
            ++line_number;
            if (at == std::string::npos || at + 1 >= bytes.size())
                fail("{}: PLY data ends after {} lines", source, line_number - 1);
            const size_t end = std::min(bytes.find('\n', at + 1), bytes.size());
            // vtkPLY reads a line up to its newline: without one it reports the end of the file
            // and frees its element twice (a fuzz finding).
            if (end == bytes.size())
                fail("{}: PLY data line {} does not end with a newline", source, line_number);
            std::istringstream words(bytes.substr(at + 1, end - at - 1));
            at = end;
            for (const PlyProperty& property : lists[e]) {
                const bool list = property.list;
                std::string word;
                if (!(words >> word))
                    fail("{}: PLY data line {} has fewer values than its element", source,
                         line_number);
                check_ply_number(word, line_number, source);
                if (!list) continue;
                std::int64_t length = -1;
                const auto [ptr, error] =
                    std::from_chars(word.data(), word.data() + word.size(), length);
                if (error != std::errc() || length < 0)
                    fail("{}: PLY data line {}: list length '{}'", source, line_number, word);
                for (std::int64_t k = 0; k < length; ++k) {
                    if (!(words >> word))
                        fail("{}: PLY data line {} has fewer values than its list", source,
                             line_number);
                    check_ply_number(word, line_number, source);
                    if (!property.indices) continue;
                    std::int64_t index = -1;
                    const auto [end_of, bad] = std::from_chars(word.data(), word.data() + word.size(), index);
                    if (bad != std::errc() || end_of != word.data() + word.size())
                        fail("{}: PLY data line {}: vertex index '{}'", source, line_number, word);
                    check_ply_index(index, vertices, i, source);
                }
            }
        }
}

}  // namespace

void check_ply_header(const fs::path& path) {
    const std::string source = path.string();
    const std::string bytes = read_input_bytes(path);
    const size_t header_end = bytes.find("end_header");
    if (bytes.rfind("ply", 0) != 0 || header_end == std::string::npos)
        fail("{}: not a PLY file (no 'ply' first line or no end_header)", source);
    // vtkPLY ends the header only at a line whose word is exactly end_header: on any other it
    // reads the data as header lines and frees what it never allocated (a fuzz finding).
    const size_t after = bytes.find_first_not_of(" \t\r", header_end + 10);
    if ((header_end > 0 && bytes[header_end - 1] != '\n') ||
        (after != std::string::npos && bytes[after] != '\n'))
        fail("{}: the PLY header's last line is not 'end_header'", source);
    std::istringstream header(bytes.substr(0, header_end));
    std::string line;
    std::getline(header, line);  // ply
    bool binary = false;
    std::int64_t elements = 0, element_bytes = 0, needed = 0;
    std::vector<std::int64_t> counts;      // per element
    bool big_endian = false;
    std::vector<std::vector<PlyProperty>> lists;  // per element, per property
    const auto close_element = [&] { needed += elements * std::max<std::int64_t>(element_bytes, 1); };
    if (bytes.find('\0') < header_end) fail("{}: the PLY header holds a NUL byte", source);
    // vtkPLY splits header lines at spaces, tabs and line ends only (CRLF files read): any other
    // control byte (a form feed) would join words that this check splits and misplace every
    // property after it.
    for (size_t i = 0; i < header_end; ++i) {
        const auto c = static_cast<unsigned char>(bytes[i]);
        if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f)
            fail("{}: the PLY header holds the control byte 0x{:02x} (only spaces and tabs separate its words)",
                 source, static_cast<unsigned>(c));
    }
    bool has_vertex = false;
    std::int64_t vertex_count = 0;
    std::string element_name;
    std::vector<std::string> names;  // of the elements so far
    std::set<std::string> property_names;  // of the current element
    bool seen_format = false;
    std::set<std::string> vertex_properties, face_lists;  // what vtkPLYReader assumes exists
    bool has_face = false;
    while (std::getline(header, line)) {
        std::istringstream words(line);
        std::string keyword;
        words >> keyword;
        // vtkPLY takes a line without words for the end of its header's records and later frees
        // what it never allocated (a fuzz finding of surface_ply: an empty line after an element
        // line, a bad free in ply_close).
        if (keyword.empty()) fail("{}: the PLY header has an empty line", source);
        // vtkPLY skips lines it does not know and then looks up elements that are not there.
        if (keyword != "format" && keyword != "element" && keyword != "property" &&
            keyword != "comment" && keyword != "obj_info")
            fail("{}: unknown PLY header line '{}'", source, line.substr(0, 40));
        // Header lines hold exactly their words (vtkPLY reads them by position and rewrites
        // words that contain "vertex_index" in place).
        std::vector<std::string> all;  // every word of the line, the keyword first
        {
            std::istringstream again(line);
            for (std::string w; again >> w;) all.push_back(w);
        }
        if (keyword == "element" || keyword == "property")
            for (const std::string& w : all)
                if (w.find("vertex_index") != std::string::npos && w != "vertex_index" &&
                    w != "vertex_indices")
                    fail("{}: PLY header word '{}' (vtkPLY rewrites it)", source, w.substr(0, 40));
        const size_t expected_words = keyword == "format" ? 3
                                      : keyword == "element" ? 3
                                      : keyword == "property" ? (all.size() > 1 && all[1] == "list" ? 5 : 3)
                                                              : all.size();
        if (all.size() != expected_words)
            fail("{}: PLY header line '{}' has {} words, not {}", source, line.substr(0, 60),
                 all.size(), expected_words);
        if (keyword == "format") {
            if (seen_format) fail("{}: the PLY header has two format lines", source);
            seen_format = true;
            std::string format;
            words >> format;
            if (format != "ascii" && format != "binary_little_endian" &&
                format != "binary_big_endian")
                fail("{}: unknown PLY format '{}'", source, format);
            binary = format != "ascii";
            big_endian = format == "binary_big_endian";
        } else if (keyword == "element") {
            close_element();
            if (!lists.empty() && lists.back().empty())
                fail("{}: PLY element '{}' has no properties", source, element_name);
            std::string name, count_word, rest;
            words >> name >> count_word >> rest;
            // vtkPLY reads the count with atoi ("8zproperty" is 8) and frees what an element
            // without properties never allocated: the line must be exactly a name and a count.
            std::int64_t count = -1;
            const auto [end, error] =
                std::from_chars(count_word.data(), count_word.data() + count_word.size(), count);
            if (name.empty() || error != std::errc() ||
                end != count_word.data() + count_word.size() || count < 0 || !rest.empty())
                fail("{}: PLY element line '{}' is not 'element <name> <count>'", source,
                     line.substr(0, 60));
            // vtkPLYReader misreads files with other elements (a fuzz finding: an element "fa"
            // of x, y, z before the faces, and a segfault building cells).
            if (name != "vertex" && name != "face")
                fail("{}: PLY element '{}' (bcid reads the vertex and face elements only)", source,
                     name);
            if (std::find(names.begin(), names.end(), name) != names.end())
                fail("{}: PLY element '{}' is declared twice", source, name);
            names.push_back(name);
            property_names.clear();
            if (count > std::max(kMaxInputPoints, kMaxInputCells))
                fail("{}: PLY element '{}' declares {} items, more than bcid reads ({})", source,
                     name, count, std::max(kMaxInputPoints, kMaxInputCells));
            elements = count;
            element_bytes = 0;
            if (name == "vertex" && !has_vertex) vertex_count = count;
            has_vertex = has_vertex || name == "vertex";
            has_face = has_face || name == "face";
            element_name = name;
            counts.push_back(count);
            lists.emplace_back();
        } else if (keyword == "property") {
            if (lists.empty()) fail("{}: PLY property before any element", source);
            std::string type;
            words >> type;
            if (type == "list") {
                std::string count_type, item_type;
                words >> count_type >> item_type;
                if (ply_type_size(count_type) == 0 || ply_type_size(item_type) == 0)
                    fail("{}: PLY list property of unknown types '{} {}'", source, count_type,
                         item_type);
                element_bytes += binary ? ply_type_size(count_type) : 2;
                std::string name;
                words >> name;
                if (!property_names.insert(name).second)
                    fail("{}: PLY element '{}' has two properties named '{}'", source, element_name, name);
                PlyProperty property{true, ply_type_size(count_type), ply_type_size(item_type)};
                property.indices = element_name == "face" && (name == "vertex_indices" || name == "vertex_index");
                property.item_signed = item_type.rfind("u", 0) != 0;
                property.item_integer = item_type.find("float") == std::string::npos && item_type != "double";
                lists.back().push_back(property);
                if (element_name == "face") face_lists.insert(name);
            } else {
                if (ply_type_size(type) == 0)
                    fail("{}: PLY property of unknown type '{}'", source, type);
                element_bytes += binary ? ply_type_size(type) : 2;
                lists.back().push_back({false, 0, ply_type_size(type)});
                std::string name;
                words >> name;
                if (!property_names.insert(name).second)
                    fail("{}: PLY element '{}' has two properties named '{}'", source, element_name, name);
                if (element_name == "vertex") vertex_properties.insert(name);
            }
        }
    }
    close_element();
    // Without a format line vtkPLY reads the body as binary whatever it holds, where this check
    // would take it as ASCII (a fuzz finding of surface_ply: face indices read from text, a
    // segfault in vtkPLYReader).
    if (!seen_format) fail("{}: the PLY header has no format line", source);
    if (!lists.empty() && lists.back().empty())
        fail("{}: PLY element '{}' has no properties", source, element_name);
    if (!has_vertex) fail("{}: the PLY file has no vertex element", source);
    for (const char* axis : {"x", "y", "z"})
        if (!vertex_properties.count(axis))
            fail("{}: the PLY vertex element has no property {}", source, axis);
    if (has_face && !face_lists.count("vertex_indices") && !face_lists.count("vertex_index"))
        fail("{}: the PLY face element has no vertex_indices list", source);
    const auto left = static_cast<std::int64_t>(bytes.size() - header_end);
    if (needed > left + 1)
        fail("{}: the PLY header declares at least {} bytes of data, the file has {}", source,
             needed, left);
    const size_t data = bytes.find('\n', header_end);
    if (!binary && bytes.find('\0', header_end) != std::string::npos)
        fail("{}: an ASCII PLY file holds a NUL byte (vtkPLY would read a line short)", source);
    // vtkPLY splits data lines at spaces, tabs and line ends only: another control byte (a
    // vertical tab) joins two values into one word, the line comes up short for vtkPLY and it
    // reads past its words (a segfault in strtol, found by a 1M run of surface_ply).
    if (!binary)
        for (size_t i = header_end; i < bytes.size(); ++i) {
            const auto c = static_cast<unsigned char>(bytes[i]);
            if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f)
                fail("{}: the ASCII PLY data holds the control byte 0x{:02x} (only spaces and tabs separate its values)",
                     source, static_cast<unsigned>(c));
        }
    if (binary)
        check_ply_binary_body(bytes, data, counts, lists, big_endian, vertex_count, source);
    else
        check_ply_ascii_body(bytes, data, counts, lists, vertex_count, source);
}

void check_cell_array(vtkCellArray* cells, vtkIdType num_points, const std::string& source,
                      const char* what) {
    if (cells == nullptr) return;
    vtkDataArray* offsets = cells->GetOffsetsArray();
    vtkDataArray* connectivity = cells->GetConnectivityArray();
    const vtkIdType num_offsets = offsets ? offsets->GetNumberOfValues() : 0;
    const vtkIdType num_ids = connectivity ? connectivity->GetNumberOfValues() : 0;
    if (num_offsets == 0) {
        if (num_ids != 0) fail("{}: {}: {} node indices but no offsets", source, what, num_ids);
        return;
    }
    double previous = 0.0;
    for (vtkIdType i = 0; i < num_offsets; ++i) {
        const double offset = offsets->GetComponent(i, 0);
        if ((i == 0 && offset != 0.0) || offset < previous || offset > static_cast<double>(num_ids))
            fail("{}: {}: offset {} is {} (previous {}, {} node indices)", source, what, i, offset,
                 previous, num_ids);
        previous = offset;
    }
    if (previous != static_cast<double>(num_ids))
        fail("{}: {}: the last offset is {}, not the {} node indices", source, what, previous,
             num_ids);
    for (vtkIdType i = 0; i < num_ids; ++i) {
        const double id = connectivity->GetComponent(i, 0);
        if (!(id >= 0.0 && id < static_cast<double>(num_points)))
            fail("{}: {}: node index {} is outside 0..{}", source, what, id, num_points - 1);
    }
}

namespace {

// The count after the section header `name` in `bytes`: MSH 4 "blocks count min max" (binary:
// four size_t), or a single count; -1 if the section is absent.
std::int64_t msh_count(const std::string& bytes, const std::string& name, bool msh4, bool binary) {
    const size_t at = bytes.find(name + "\n");
    if (at == std::string::npos) return -1;
    const size_t begin = at + name.size() + 1;
    if (msh4 && binary) {
        if (bytes.size() < begin + 16) return std::numeric_limits<std::int64_t>::max();
        std::uint64_t count = 0;
        std::memcpy(&count, bytes.data() + begin + 8, sizeof count);
        return count > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())
                   ? std::numeric_limits<std::int64_t>::max()
                   : static_cast<std::int64_t>(count);
    }
    std::istringstream line(bytes.substr(begin, bytes.find('\n', begin) - begin));
    std::int64_t first = -1, second = -1;
    line >> first;
    if (msh4) line >> second;
    const std::int64_t count = msh4 ? second : first;
    return count < 0 ? std::numeric_limits<std::int64_t>::max() : count;
}

}  // namespace

void check_msh_input(const fs::path& path) {
    const std::string source = path.string();
    const std::string bytes = read_input_bytes(path);
    // Gmsh's MergeFile: a file whose first line starts otherwise goes to its .geo parser (or to
    // its post-processing reader for $PostFormat and $View).
    constexpr std::array<std::string_view, 6> kMshStarts{"$MeshFormat", "$Comments", "$NO", "$ELM", "$PTS", "$PARA"};
    const std::string_view start(bytes);
    if (std::none_of(kMshStarts.begin(), kMshStarts.end(), [&](std::string_view s) { return start.starts_with(s); }))
        fail("{}: cannot read the Gmsh file: it does not start with $MeshFormat (MSH 2 and 4) or $NOD (MSH 1), "
             "and Gmsh would run it as a .geo script",
             source);
    double version = 1.0;
    int file_type = 0;
    if (const size_t at = bytes.find("$MeshFormat\n"); at != std::string::npos) {
        std::istringstream line(bytes.substr(at + 12, 64));
        line >> version >> file_type;
        if (!line) fail("{}: cannot read the Gmsh file: malformed $MeshFormat line", source);
    }
    const bool msh4 = version >= 4.0;
    const bool binary = file_type == 1;
    const auto size = static_cast<std::int64_t>(bytes.size());
    const std::int64_t nodes =
        std::max(msh_count(bytes, "$Nodes", msh4, binary), msh_count(bytes, "$NOD", false, false));
    const std::int64_t elements = std::max(msh_count(bytes, "$Elements", msh4, binary),
                                           msh_count(bytes, "$ELM", false, false));
    // MSH 4 $Entities: numbers of points, curves, surfaces and volumes, each allocated first.
    if (const size_t at = bytes.find("$Entities\n"); msh4 && at != std::string::npos) {
        const size_t begin = at + 10;
        std::array<std::int64_t, 4> entities{-1, -1, -1, -1};
        if (binary && bytes.size() >= begin + 32) {
            for (size_t k = 0; k < 4; ++k) {
                std::uint64_t v = 0;
                std::memcpy(&v, bytes.data() + begin + 8 * k, sizeof v);
                entities[k] = v > static_cast<std::uint64_t>(size) ? size + 1 : static_cast<std::int64_t>(v);
            }
        } else if (!binary) {
            std::istringstream line(bytes.substr(begin, 128));
            for (auto& n : entities) line >> n;
        }
        for (const std::int64_t n : entities)
            if (n < 0 || n > size / 4)
                fail("{}: cannot read the Gmsh file: $Entities declares {} entities, more than the "
                     "file holds", source, n);
    }
    if (nodes > kMaxInputPoints || nodes > size / 4)
        fail("{}: cannot read the Gmsh file: it declares {} nodes, more than bcid reads ({}) or the file holds",
             source, nodes, kMaxInputPoints);
    if (elements > kMaxInputCells || elements > size / 4)
        fail("{}: cannot read the Gmsh file: it declares {} elements, more than bcid reads ({}) or the file "
             "holds",
             source, elements, kMaxInputCells);
}

}  // namespace bcid::mesh::io::detail

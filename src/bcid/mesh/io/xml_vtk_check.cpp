// Checking the counts a VTK XML file declares, and the block headers and zlib blocks of its
// compressed arrays, before VTK allocates what they say (vtkXMLDataParser::ReadBlock trusts the
// block size, and dereferences null when a block does not inflate).
#include "xml_vtk_check.hpp"

#include "input_guard.hpp"
#include "vtk_convert.hpp"

#include <bcid/core/error.hpp>
#include <bcid/core/input_limits.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <vtkDataCompressor.h>
#include <vtkLZ4DataCompressor.h>
#include <vtkLZMADataCompressor.h>
#include <vtkSmartPointer.h>
#include <zlib.h>

namespace bcid::mesh::io::detail {

namespace {

// The value of attribute `name` inside the tag text `tag`, if present.
std::optional<std::string_view> attribute(std::string_view tag, std::string_view name) {
    const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
    for (size_t at = tag.find(name); at != std::string_view::npos; at = tag.find(name, at + 1)) {
        size_t equals = at + name.size();
        if (at > 0 && !space(tag[at - 1])) continue;
        while (equals < tag.size() && space(tag[equals])) ++equals;  // XML allows white space around '='
        if (equals + 1 >= tag.size() || tag[equals] != '=') continue;
        size_t open = equals + 1;
        while (open < tag.size() && space(tag[open])) ++open;
        if (open >= tag.size()) continue;
        const char quote = tag[open];
        if (quote != '"' && quote != '\'') continue;
        equals = open - 1;  // the value starts at equals + 2
        const size_t close = tag.find(quote, equals + 2);
        if (close == std::string_view::npos) return std::nullopt;
        return tag.substr(equals + 2, close - equals - 2);
    }
    return std::nullopt;
}

int base64_value(char c) {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
}

// VTK's base64 input stream (vtkBase64InputStream and vtkBase64Utilities::DecodeTriplet), so that
// the words checked here are the words VTK reads: four characters at a time from where the
// stream starts, '=' decoding as 0; a group yields 3 bytes, 1 if its third character is '=', 2
// if its fourth is, none if any character is outside the alphabet (white space included); a read
// that comes up short ends the stream, and a seek starts it again (a fuzz finding: "x=eJ" is
// three bytes for VTK, 0xC4 among them, and a compressed size of 3.3 GB came out of a header
// this check had decoded as truncated).
class Base64Stream {
public:
    explicit Base64Stream(std::string_view text) : m_text(text) {}

    // VTK's Seek: to the group holding byte `offset`, its first bytes decoded and dropped.
    void seek(size_t offset) {
        m_at = 4 * (offset / 3);
        const int skip = static_cast<int>(offset % 3);
        m_buffered = 0;
        if (skip == 0) return;
        unsigned char out[3];
        const int n = group(out);
        m_buffered = n - skip;
        for (int k = 0; k < m_buffered; ++k) m_buffer[k] = out[skip + k];
    }

    // VTK's Read of `length` bytes.
    std::string read(size_t length) {
        std::string out;
        if (m_buffered < 0) return out;
        while (out.size() < length && m_buffered > 0) {
            out.push_back(static_cast<char>(m_buffer[0]));
            m_buffer[0] = m_buffer[1];
            --m_buffered;
        }
        while (length - out.size() >= 3) {
            unsigned char g[3];
            const int n = group(g);
            out.append(reinterpret_cast<const char*>(g), static_cast<size_t>(n));
            if (n < 3) {
                m_buffered = n - 3;
                return out;
            }
        }
        const size_t rest = length - out.size();
        if (rest > 0) {
            unsigned char g[3];
            const int n = group(g);
            const int kept = std::min(n, static_cast<int>(rest));
            out.append(reinterpret_cast<const char*>(g), static_cast<size_t>(kept));
            m_buffered = n - static_cast<int>(rest);
            for (int k = 0; k < m_buffered; ++k) m_buffer[k] = g[static_cast<int>(rest) + k];
        }
        return out;
    }

private:
    int group(unsigned char out[3]) {
        if (m_at + 4 > m_text.size()) return 0;
        int d[4];
        for (int k = 0; k < 4; ++k) {
            const char c = m_text[m_at + static_cast<size_t>(k)];
            d[k] = c == '=' ? 0 : base64_value(c);
            if (d[k] < 0) return 0;
        }
        const char third = m_text[m_at + 2], fourth = m_text[m_at + 3];
        m_at += 4;
        out[0] = static_cast<unsigned char>((d[0] << 2) | (d[1] >> 4));
        out[1] = static_cast<unsigned char>(((d[1] & 0xf) << 4) | (d[2] >> 2));
        out[2] = static_cast<unsigned char>(((d[2] & 0x3) << 6) | d[3]);
        return third == '=' ? 1 : fourth == '=' ? 2 : 3;
    }

    std::string_view m_text;
    size_t m_at = 0;
    int m_buffered = 0;  ///< bytes of the last group not yet read; < 0: the stream ended
    unsigned char m_buffer[2] = {0, 0};
};

// Where VTK's stream of inline data starts: after the white space that follows the tag.
std::string_view skip_leading_space(std::string_view text) {
    const size_t first = text.find_first_not_of(" \t\r\n\f\v");
    return first == std::string_view::npos ? std::string_view() : text.substr(first);
}

class XmlCheck {
public:
    XmlCheck(std::string bytes, std::string source)
        : m_bytes(std::move(bytes)), m_source(std::move(source)) {
        m_text = m_bytes.substr(0, std::min(m_bytes.find("<AppendedData"), m_bytes.size()));
        blank_comments();
        m_xml = m_text;
        const size_t file_tag = m_xml.find("<VTKFile");
        m_vtk_file = file_tag == std::string_view::npos ? std::string_view() : tag_at(file_tag);
        m_compressed = attribute(m_vtk_file, "compressor").has_value();
        m_room = static_cast<std::int64_t>(m_bytes.size()) * (m_compressed ? kMaxCompressionRatio : 1);
    }

    void run() {
        markup();
        counts();
        for (size_t at = m_xml.find("<DataArray"); at != std::string_view::npos;
             at = m_xml.find("<DataArray", at + 1)) {
            // VTK reads an unknown format as another and allocates what its bytes say.
            const std::string_view format = attribute(tag_at(at), "format").value_or("ascii");
            if (format != "ascii" && format != "binary" && format != "appended")
                fail("{}: a data array has format \"{}\" (not ascii, binary or appended)",
                     m_source, format);
            // VTK reads an array with an offset as appended data, whatever its format says.
            if (attribute(tag_at(at), "offset").has_value() != (format == "appended"))
                fail("{}: a data array of format \"{}\" {}", m_source, format,
                     format == "appended" ? "has no offset" : "has an offset");
        }
        m_word = attribute(m_vtk_file, "header_type").value_or("UInt32") == "UInt64" ? 8 : 4;
        m_big_endian = attribute(m_vtk_file, "byte_order").value_or("") == "BigEndian";
        m_compressor = std::string(attribute(m_vtk_file, "compressor").value_or(""));
        // VTK reads the data of an unknown compressor as uncompressed, after an error.
        if (m_compressed && m_compressor != "vtkZLibDataCompressor" && m_compressor != "vtkLZ4DataCompressor" &&
            m_compressor != "vtkLZMADataCompressor")
            fail("{}: compressor \"{}\" is none VTK reads (vtkZLibDataCompressor, vtkLZ4DataCompressor, "
                 "vtkLZMADataCompressor)",
                 m_source, m_compressor);
        appended();
        for (size_t at = m_xml.find("<DataArray"); at != std::string_view::npos;
             at = m_xml.find("<DataArray", at + 1)) {
            const bool offsets = is_offsets(at);
            std::optional<std::string> bytes;
            if (m_compressed) bytes = data_array(at, offsets);
            else if (offsets) bytes = uncompressed_bytes(at);
            if (offsets) check_offsets(at, bytes);
        }
    }

private:
    // Comments blanked (the same length, so that every offset stays): expat skips them, and
    // the element tree this check reads must be the one VTK reads. Inside a data array's text
    // VTK reads the raw bytes, comment included: refused there.
    void blank_comments() {
        for (size_t at = m_text.find("<!--"); at != std::string::npos; at = m_text.find("<!--", at)) {
            const size_t end = m_text.find("-->", at + 4);
            const size_t stop = end == std::string::npos ? m_text.size() : end + 3;
            const size_t array = m_text.rfind("<DataArray", at);
            if (array != std::string::npos) {
                const size_t closed = m_text.rfind("</DataArray", at);
                const size_t tag_end = m_text.find('>', array);
                if ((closed == std::string::npos || closed < array) && tag_end < at && m_text[tag_end - 1] != '/')
                    fail("{}: a comment inside a data array's values", m_source);
            }
            std::fill(m_text.begin() + static_cast<std::ptrdiff_t>(at), m_text.begin() + static_cast<std::ptrdiff_t>(stop), ' ');
            at = stop;
        }
    }

    // Markup that would make the element tree VTK reads differ from the text this check reads:
    // a document type (entities), CDATA sections, character references in a cell list's tags,
    // a '>' inside a data array tag's attribute value.
    void markup() const {
        if (m_xml.find("<!DOCTYPE") != std::string_view::npos || m_xml.find("<!ENTITY") != std::string_view::npos)
            fail("{}: a document type declaration (bcid reads VTK XML without entities)", m_source);
        if (m_xml.find("<![CDATA[") != std::string_view::npos)
            fail("{}: a CDATA section (VTK XML has none)", m_source);
        for (size_t at = m_xml.find("<DataArray"); at != std::string_view::npos; at = m_xml.find("<DataArray", at + 1)) {
            const std::string_view tag = tag_at(at);
            // The tag ends at its first '>' here: inside a quoted value there (a '"' may hold a
            // '\'' and the reverse), the element VTK reads goes on.
            char quote = 0;
            for (const char c : tag) {
                if (quote == 0 && (c == '"' || c == '\'')) quote = c;
                else if (c == quote) quote = 0;
            }
            if (quote != 0) fail("{}: a data array tag with '>' inside an attribute value", m_source);
            if (tag.find('&') != std::string_view::npos && in_cell_list(at))
                fail("{}: a character reference in a cell list's data array tag", m_source);
        }
    }

    bool in_cell_list(size_t at) const {
        if (inside(at, "PointData") || inside(at, "CellData") || inside(at, "FieldData")) return false;
        for (const std::string_view section : {"Cells", "Verts", "Lines", "Strips", "Polys"})
            if (inside(at, section)) return true;
        return false;
    }

    std::string_view tag_at(size_t at) const {
        const size_t end = m_xml.find('>', at);
        return m_xml.substr(at, end == std::string_view::npos ? std::string_view::npos : end - at);
    }

    void counts() const {
        constexpr std::string_view kPrefix = "NumberOf";
        std::int64_t values = 0;  // declared point coordinates and cells
        for (size_t at = m_xml.find(kPrefix); at != std::string_view::npos;
             at = m_xml.find(kPrefix, at + kPrefix.size())) {
            const size_t equals = m_xml.find('=', at);
            if (equals == std::string_view::npos) break;
            const std::string_view name = m_xml.substr(at, equals - at);
            if (name.find_first_of(" \t\r\n<>\"") != std::string_view::npos) continue;  // prose
            if (at == 0) continue;
            const std::optional<std::string_view> text = attribute(m_xml.substr(at - 1), name);
            if (!text) continue;
            const std::int64_t n = count(*text, name);
            const std::int64_t limit = name == "NumberOfComponents" ? kMaxArrayComponents
                                       : name == "NumberOfPoints"   ? kMaxInputPoints
                                                                    : kMaxInputCells;
            if (n > limit)
                fail("{}: {}=\"{}\" is more than bcid reads ({})", m_source, name, n, limit);
            if (name == "NumberOfPoints")
                values += 3 * n;
            else if (name != "NumberOfComponents" && name != "NumberOfTuples")
                values += n;
        }
        if (values > m_room)
            fail("{}: the file declares {} coordinates and cells, more than its {} bytes can hold",
                 m_source, values, m_bytes.size());
    }

    std::int64_t count(std::string_view text, std::string_view name) const {
        std::int64_t n = 0;
        const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), n);
        if (text.empty() || error != std::errc() || end != text.data() + text.size() || n < 0)
            fail("{}: {}=\"{}\" is not a count", m_source, name, text);
        return n;
    }

    // Where appended data starts (after its '_') and how it is encoded.
    void appended() {
        const size_t tag = m_bytes.find("<AppendedData");
        if (tag == std::string::npos) return;
        const size_t end = m_bytes.find('>', tag);
        if (end == std::string::npos) return;  // VTK reports the unclosed tag itself
        // VTK skips the white space after the tag and then one character, the '_' that starts
        // the data, whatever it is: anything else there would shift every offset.
        const size_t underscore = m_bytes.find_first_not_of(" \t\r\n\f\v", end + 1);
        if (underscore == std::string::npos || m_bytes[underscore] != '_')
            fail("{}: the appended data does not start with '_'", m_source);
        const std::string_view text(m_bytes.data() + tag, end - tag);
        m_appended_base64 = attribute(text, "encoding").value_or("raw") == "base64";
        m_appended = underscore + 1;
        if (m_appended_base64) {
            // Base64 text only up to the closing tag: where this check's decoder and VTK's part
            // on another byte (a NUL, say), VTK reads its block table from other bytes than
            // were checked here.
            const size_t close = m_bytes.find("</AppendedData", m_appended);
            check_base64(std::string_view(m_bytes).substr(m_appended, close == std::string::npos
                                                                           ? std::string::npos
                                                                           : close - m_appended),
                         "the appended base64 data");
        }
    }

    void check_base64(std::string_view text, const char* what) const {
        for (size_t i = 0; i < text.size(); ++i) {
            const char c = text[i];
            if (base64_value(c) >= 0 || c == '=' || c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
            fail("{}: {} holds a byte that is not base64 (0x{:02x}, {} bytes in)", m_source, what,
                 static_cast<unsigned>(static_cast<unsigned char>(c)), i);
        }
    }

    // Where the binary DataArray at `at` starts (its header, then its data) and whether it is
    // base64: in the appended data at its offset, or its inline text (checked to be base64);
    // nullopt for ASCII data or an offset VTK reports itself.
    struct ArrayBytes {
        std::string_view data;
        bool base64 = true;
    };
    std::optional<ArrayBytes> array_bytes(size_t at) const {
        const std::string_view tag = tag_at(at);
        const std::string_view format = attribute(tag, "format").value_or("ascii");
        if (format == "appended") {
            if (m_appended == std::string::npos) return std::nullopt;
            const std::optional<std::string_view> offset_text = attribute(tag, "offset");
            if (!offset_text) return std::nullopt;
            const std::int64_t offset = count(*offset_text, "offset");
            if (offset > static_cast<std::int64_t>(m_bytes.size() - m_appended)) return std::nullopt;
            return ArrayBytes{std::string_view(m_bytes).substr(m_appended + static_cast<size_t>(offset)),
                              m_appended_base64};
        }
        if (format != "binary") return std::nullopt;
        const size_t open = at + tag.size() + 1;
        if (open >= m_xml.size()) return std::nullopt;
        const std::string_view data = m_xml.substr(open);
        check_base64(data.substr(0, data.find('<')), "a binary DataArray");
        return ArrayBytes{skip_leading_space(data), true};
    }

    // Checks the compressed DataArray at `at` (its header, block table and blocks) and, with
    // `keep`, returns its inflated bytes: nullopt when VTK will report the array itself or the
    // compressor is none this check knows.
    std::optional<std::string> data_array(size_t at, bool keep) {
        size_t words = 3 * static_cast<size_t>(m_word);
        const std::optional<ArrayBytes> located = array_bytes(at);
        if (!located) return std::nullopt;
        const std::string_view data = located->data;
        const bool base64 = located->base64;
        std::string header = base64 ? Base64Stream(data).read(words) : std::string(data.substr(0, words));
        if (header.size() < words) return std::nullopt;  // VTK reports the truncation itself
        const std::int64_t blocks = word(header, 0);
        const std::int64_t block_size = word(header, 1);
        const std::int64_t last_size = word(header, 2);
        const std::int64_t total =
            blocks <= 0 ? 0
                        : (blocks - 1 > m_room / std::max<std::int64_t>(block_size, 1)
                               ? m_room + 1
                               : (blocks - 1) * block_size + (last_size > 0 ? last_size : block_size));  // 0: a full last block
        if (blocks > 0 && block_size == 0)  // VTK divides by the block size
            fail("{}: a compressed data array declares {} blocks of 0 bytes", m_source, blocks);
        if (blocks < 0 || block_size < 0 || last_size < 0 || blocks > m_room ||
            block_size > m_room || last_size > m_room || total > m_room)
            fail("{}: a compressed data array declares {} blocks of {} bytes (last {}), more than "
                 "its {} bytes can hold",
                 m_source, blocks, block_size, last_size, m_bytes.size());
        // VTK finds a byte's block by dividing by the block size: a longer last block sends it
        // to a block past the table (a fuzz finding: an allocation of a size read from there).
        if (last_size > block_size)
            fail("{}: a compressed data array's last block ({} bytes) is longer than its blocks "
                 "({} bytes)",
                 m_source, last_size, block_size);
        // VTK reads the blocks that hold the values the file declares: fewer bytes than those
        // values and it reads a block past its table (a null dereference in ReadBlock, a fuzz
        // finding: three points declared, no block).
        const std::int64_t needed = needed_bytes(at);
        if (needed > total)
            fail("{}: a compressed data array holds {} bytes, its declared values need {}", m_source,
                 total, needed);
        // Then one compressed size per block, each read into a buffer of that size.
        const auto size = static_cast<std::int64_t>(m_bytes.size());
        if (blocks > size / m_word)
            fail("{}: a compressed data array declares {} blocks, more than its {} bytes hold",
                 m_source, blocks, m_bytes.size());
        const size_t first_words = words;
        words = static_cast<size_t>(3 + blocks) * static_cast<size_t>(m_word);
        if (base64) {
            // As VTK reads them: the three words, then the block sizes, in two reads of one stream.
            Base64Stream stream(data);
            header = stream.read(first_words);
            header += stream.read(words - first_words);
        } else {
            header = std::string(data.substr(0, words));
        }
        if (header.size() < words) return std::nullopt;  // VTK reports the truncation itself
        std::vector<std::int64_t> compressed(static_cast<size_t>(blocks));
        std::int64_t stored = 0;
        for (std::int64_t b = 0; b < blocks; ++b) {
            compressed[static_cast<size_t>(b)] = word(header, static_cast<size_t>(3 + b));
            if (compressed[static_cast<size_t>(b)] < 0 || compressed[static_cast<size_t>(b)] > size)
                fail("{}: compressed block {} of a data array declares {} bytes, the file has {}",
                     m_source, b, compressed[static_cast<size_t>(b)], m_bytes.size());
            stored += compressed[static_cast<size_t>(b)];
        }
        // VTK reads only the blocks that hold the values it asks for: a table past the file's end
        // would leave blocks this check cannot inflate, and VTK would read them.
        if (stored > size)
            fail("{}: the compressed blocks of a data array declare {} bytes, the file has {}", m_source, stored,
                 m_bytes.size());
        // VTK dereferences null when a block does not inflate: each must, to its declared size.
        // The blocks, each read as VTK reads it: base64 blocks by a seek to their offset in the
        // stream that starts after the header's own encoding.
        std::string blob;
        if (base64) {
            const size_t skip = std::min(data.size(), 4 * ((words + 2) / 3));
            Base64Stream stream(data.substr(skip));
            std::int64_t block_start = 0;
            for (std::int64_t b = 0; b < blocks; ++b) {
                stream.seek(static_cast<size_t>(block_start));
                const std::string block = stream.read(static_cast<size_t>(compressed[static_cast<size_t>(b)]));
                if (static_cast<std::int64_t>(block.size()) < compressed[static_cast<size_t>(b)])
                    fail("{}: compressed block {} of a data array is cut short ({} of {} bytes)", m_source, b,
                         block.size(), compressed[static_cast<size_t>(b)]);
                blob += block;
                block_start += compressed[static_cast<size_t>(b)];
            }
        } else {
            blob = std::string(data.substr(std::min(words, data.size()), static_cast<size_t>(stored)));
        }
        if (static_cast<std::int64_t>(blob.size()) < stored)
            fail("{}: the compressed blocks of a data array are cut short ({} of {} bytes)", m_source, blob.size(),
                 stored);
        std::vector<unsigned char> out(static_cast<size_t>(std::max(block_size, last_size)) + 1);
        std::string inflated;
        std::int64_t offset = 0;
        for (std::int64_t b = 0; b < blocks; ++b) {
            const std::int64_t expected = b + 1 == blocks && last_size > 0 ? last_size : block_size;
            const auto length = inflate(blob.data() + offset, compressed[static_cast<size_t>(b)], expected, out);
            if (!length) return std::nullopt;  // a compressor VTK does not know: VTK says so
            if (length->first != expected)
                fail("{}: compressed block {} of a data array does not inflate to its {} bytes "
                     "({}: {})",
                     m_source, b, expected, m_compressor,
                     length->second.empty() ? "a different size" : length->second);
            if (keep) inflated.append(reinterpret_cast<const char*>(out.data()), static_cast<size_t>(expected));
            offset += compressed[static_cast<size_t>(b)];
        }
        if (!keep) return std::nullopt;
        return inflated;
    }

    // Inflates `size` bytes at `data` into `out` as VTK's compressor of the file does, expecting
    // `expected` bytes: the inflated size (-1 on failure) and what went wrong; nullopt for an
    // unknown compressor. zlib is asked for all of `out` (a longer block shows as longer); VTK's
    // LZ4 and LZMA compressors for `expected` bytes (they fail on any other size).
    std::optional<std::pair<std::int64_t, std::string>> inflate(const char* data, std::int64_t size,
                                                                std::int64_t expected,
                                                                std::vector<unsigned char>& out) const {
        if (m_compressor == "vtkZLibDataCompressor") {
            uLongf length = static_cast<uLongf>(out.size());
            const int status = ::uncompress(out.data(), &length, reinterpret_cast<const Bytef*>(data),
                                            static_cast<uLong>(size));
            if (status != Z_OK) return std::pair<std::int64_t, std::string>{-1, zError(status)};
            return std::pair<std::int64_t, std::string>{static_cast<std::int64_t>(length), ""};
        }
        vtkSmartPointer<vtkDataCompressor> compressor;
        if (m_compressor == "vtkLZ4DataCompressor") compressor = vtkSmartPointer<vtkLZ4DataCompressor>::New();
        else if (m_compressor == "vtkLZMADataCompressor") compressor = vtkSmartPointer<vtkLZMADataCompressor>::New();
        else return std::nullopt;
        VtkErrorCapture capture;
        capture.watch(compressor);
        const size_t length = compressor->Uncompress(reinterpret_cast<const unsigned char*>(data),
                                                     static_cast<size_t>(size), out.data(),
                                                     static_cast<size_t>(expected));
        if (length == 0) return std::pair<std::int64_t, std::string>{-1, "does not decompress"};
        return std::pair<std::int64_t, std::string>{static_cast<std::int64_t>(length), ""};
    }

    // True when the DataArray at `at` lies inside an element `name` (opened and not closed).
    bool inside(size_t at, std::string_view name) const {
        size_t open = std::string_view::npos, close = std::string_view::npos;
        for (size_t p = m_xml.rfind(name, at); p != std::string_view::npos && p >= 1;
             p = m_xml.rfind(name, p - 1)) {
            const size_t end = p + name.size();
            const char after = end < m_xml.size() ? m_xml[end] : '>';
            const bool whole = after == ' ' || after == '>' || after == '\n' || after == '\t' || after == '\r';
            if (whole && m_xml[p - 1] == '<' && open == std::string_view::npos) open = p - 1;
            if (whole && p >= 2 && m_xml[p - 1] == '/' && m_xml[p - 2] == '<' && close == std::string_view::npos)
                close = p - 2;
            if (open != std::string_view::npos) break;  // a close after it was met first
        }
        return open != std::string_view::npos && (close == std::string_view::npos || close < open);
    }

    // The size of one value of the DataArray at `at` (bytes; 0 for a type this check does not
    // know, a string, say).
    std::int64_t type_size(size_t at) const {
        const std::string_view type = attribute(tag_at(at), "type").value_or("");
        return type == "Int8" || type == "UInt8" || type == "Char"          ? 1
               : type == "Int16" || type == "UInt16"                        ? 2
               : type == "Int32" || type == "UInt32" || type == "Float32" ? 4
               : type == "Int64" || type == "UInt64" || type == "Float64" ? 8
                                                                            : 0;
    }

    // The values VTK reads from the DataArray at `at`: those its piece declares (points, point or
    // cell data, cell offsets and types, polyhedron face offsets); 0 where the count is not
    // declared (a connectivity array).
    std::int64_t declared_values(size_t at) const {
        const std::string_view tag = tag_at(at);
        const size_t piece_at = m_xml.rfind("<Piece", at);
        if (piece_at == std::string_view::npos) return 0;
        const std::string_view piece = tag_at(piece_at);
        const auto declared = [&](std::string_view name) -> std::int64_t {
            const std::optional<std::string_view> v = attribute(piece, name);
            if (!v) return 0;
            std::int64_t n = 0;
            const auto [p, error] = std::from_chars(v->data(), v->data() + v->size(), n);
            return error == std::errc() && n > 0 && n < m_room ? n : 0;
        };
        std::int64_t components = 1;
        if (const auto c = attribute(tag, "NumberOfComponents")) {
            const auto [p, error] = std::from_chars(c->data(), c->data() + c->size(), components);
            if (error != std::errc() || components < 1 || components > m_room) return 0;
        }
        const std::string_view name = attribute(tag, "Name").value_or("");
        const std::int64_t cells = declared("NumberOfCells") + declared("NumberOfVerts") + declared("NumberOfLines") +
                                   declared("NumberOfStrips") + declared("NumberOfPolys");
        std::int64_t values = 0;
        if (inside(at, "Points") || inside(at, "PointData")) values = declared("NumberOfPoints") * components;
        else if (inside(at, "CellData")) values = cells * components;
        else if (inside(at, "Cells") && (name == "offsets" || name == "types" || name == "faceoffsets"))
            values = declared("NumberOfCells");
        else if (name == "offsets")
            for (const auto& [section, count] : {std::pair<std::string_view, std::string_view>{"Verts", "NumberOfVerts"},
                                                 {"Lines", "NumberOfLines"},
                                                 {"Strips", "NumberOfStrips"},
                                                 {"Polys", "NumberOfPolys"}})
                if (inside(at, section)) values = declared(count);
        return values;
    }

    // The bytes VTK reads for the DataArray at `at`: its declared values times their size.
    std::int64_t needed_bytes(size_t at) const {
        const std::int64_t size = type_size(at);
        if (size == 0) return 0;
        const std::int64_t values = declared_values(at);
        return values > m_room / size ? m_room : values * size;
    }

    // True for an array of cell offsets (of Cells, Verts, Lines, Strips or Polys) or of
    // polyhedron face offsets: VTK sizes the connectivity (faces) array it reads next by
    // the largest of them.
    bool is_offsets(size_t at) const {
        const std::string_view name = attribute(tag_at(at), "Name").value_or("");
        // Only in a cell list: point or cell data may be named "offsets" too.
        return (name == "offsets" || name == "faceoffsets") && in_cell_list(at);
    }

    // The bytes of the uncompressed binary (inline base64 or appended) DataArray at `at` as VTK
    // reads them, after their header: at most the bytes its header declares and its declared
    // values need; nullopt for ASCII data or where VTK reports a short header itself.
    std::optional<std::string> uncompressed_bytes(size_t at) const {
        const std::optional<ArrayBytes> located = array_bytes(at);
        if (!located) return std::nullopt;
        const std::string_view data = located->data;
        const bool base64 = located->base64;
        const auto words = static_cast<size_t>(m_word);
        std::optional<Base64Stream> stream;
        if (base64) stream.emplace(data);
        const std::string header = base64 ? stream->read(words) : std::string(data.substr(0, words));
        if (header.size() < words) return std::nullopt;  // VTK reports the truncation itself
        const std::int64_t declared = word(header, 0);
        const std::int64_t size = type_size(at);
        const std::int64_t values = declared_values(at);
        std::int64_t length = declared < 0 ? m_room : std::min(declared, m_room);
        if (size > 0 && values > 0 && values <= m_room / size) length = std::min(length, values * size);
        if (!base64) return std::string(data.substr(std::min(words, data.size()), static_cast<size_t>(length)));
        stream->seek(words);  // as VTK does, past the header
        return stream->read(static_cast<size_t>(length));
    }

    // Refuses offsets at `at` whose largest value (of those VTK reads) is more connectivity
    // entries than the file can hold (a fuzz finding: VTK allocated 8 bytes per entry of a last
    // offset read from a mutated binary array). `bytes`: the decoded binary values, if any;
    // ASCII values are read from the text.
    void check_offsets(size_t at, const std::optional<std::string>& bytes) const {
        const std::string_view tag = tag_at(at);
        const std::string_view format = attribute(tag, "format").value_or("ascii");
        std::int64_t limit = declared_values(at);
        if (limit <= 0) limit = m_room;
        double largest = 0;
        std::int64_t read = 0;
        const std::string_view type = attribute(tag, "type").value_or("");
        const bool is_unsigned = type.starts_with("UInt");
        if (format == "ascii") {
            const size_t open = at + tag.size() + 1;
            if (open >= m_xml.size()) return;
            std::string_view view = m_xml.substr(open);
            // As VTK's stream reads values: each from where the last ended (white space skipped,
            // a sign taken, "4+9" two values), until one does not parse; an unsigned type takes a
            // negative value modulo 2^64 (libstdc++), so it counts as huge.
            const std::string text(view.substr(0, view.find('<')));
            const char* p = text.c_str();
            while (read < limit) {
                char* end = nullptr;
                const double v = std::strtod(p, &end);
                if (end == p) break;
                largest = std::max(largest, is_unsigned && v < 0.0 ? HUGE_VAL : v);
                ++read;
                p = end;
            }
        } else {
            const std::int64_t size = type_size(at);
            if (!bytes || size == 0) return;
            const std::int64_t declared = declared_values(at);
            // VTK accepts a short uncompressed read and leaves the rest of its buffer as it was.
            if (declared > 0 && static_cast<std::int64_t>(bytes->size()) < declared * size)
                fail("{}: an offsets array holds {} bytes, its {} declared values need {}", m_source, bytes->size(),
                     declared, declared * size);
            const std::int64_t n = std::min(limit, static_cast<std::int64_t>(bytes->size()) / size);
            for (std::int64_t i = 0; i < n; ++i) largest = std::max(largest, value(*bytes, i, size, type));
        }
        if (largest > static_cast<double>(m_room))
            fail("{}: an offsets array ends at {}, more entries than the file's {} bytes can hold",
                 m_source, largest, m_bytes.size());
    }

    // Value `i` of decoded binary values of `size` bytes each and VTK type `type`.
    double value(const std::string& bytes, std::int64_t i, std::int64_t size, std::string_view type) const {
        std::uint64_t v = 0;
        for (std::int64_t b = 0; b < size; ++b) {
            const auto k = static_cast<size_t>(i * size + (m_big_endian ? b : size - 1 - b));
            v = (v << 8) | static_cast<unsigned char>(bytes[k]);
        }
        if (type == "Float32") {
            const auto bits = static_cast<std::uint32_t>(v);
            float f = 0;
            std::memcpy(&f, &bits, sizeof f);
            return static_cast<double>(f);
        }
        if (type == "Float64") {
            double d = 0;
            std::memcpy(&d, &v, sizeof d);
            return d;
        }
        if (type.starts_with("UInt")) return static_cast<double>(v);
        const int shift = static_cast<int>(64 - 8 * size);  // sign-extend
        return static_cast<double>(static_cast<std::int64_t>(v << shift) >> shift);
    }

    // Word `i` of a compressed-data header, as a signed count (huge values become negative).
    std::int64_t word(const std::string& header, size_t i) const {
        std::uint64_t v = 0;
        for (int b = 0; b < m_word; ++b) {
            const size_t k = i * static_cast<size_t>(m_word) +
                             static_cast<size_t>(m_big_endian ? b : m_word - 1 - b);
            v = (v << 8) | static_cast<unsigned char>(header[k]);
        }
        return v > static_cast<std::uint64_t>(INT64_MAX) ? -1 : static_cast<std::int64_t>(v);
    }

    std::string m_bytes;
    std::string m_source;
    std::string m_text;      // the XML part, comments blanked
    std::string_view m_xml;  // m_text
    std::string_view m_vtk_file;  // the VTKFile tag
    bool m_compressed = false;
    std::int64_t m_room = 0;
    int m_word = 4;
    bool m_big_endian = false;
    std::string m_compressor;  // of the VTKFile tag
    size_t m_appended = std::string::npos;
    bool m_appended_base64 = false;
};

}  // namespace

void check_xml_counts(const std::filesystem::path& path) {
    XmlCheck(read_input_bytes(path), path.string()).run();
}

}  // namespace bcid::mesh::io::detail

// Reading a .msh file with the Gmsh module in a child process: Gmsh's parser trusts the counts
// deep inside a file (a mutated MSH 4.1 entity record made it allocate 1.2e17 bytes), and a
// crash or an exhausted memory there must become an error naming the file, not end bcid.
#pragma once

#include "gmsh_loader.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace bcid::mesh::io::detail {

/// What the module's bcid_gmsh_read returns, owned by the reading process.
struct GmshFile {
    struct Elements {
        int type = 0;
        int dim = 0;
        std::string name;
        std::vector<std::size_t> tags;
        std::vector<std::size_t> node_tags;
    };
    std::vector<std::size_t> node_tags;
    std::vector<double> coords;  ///< 3 per node, row after row
    std::vector<Elements> elements;
};

/// What a reading process left: its wait status (waitpid's) and the bytes it sent.
struct ReaderOutcome {
    int status = 0;
    std::string bytes;
};

/// Forks a process that reads `source` with `gmsh` (under the address-space limit below) and sends
/// the result through a pipe, and collects what it left. Throws bcid::Error naming `source` when
/// no pipe or process can be made.
ReaderOutcome run_reader_process(const GmshModule& gmsh, const std::string& source, std::size_t file_size);

/// Exit codes of a reading process besides 0 (its result not sent whole, an exception out of the
/// module: std::bad_alloc most likely).
inline constexpr int kReaderWriteFailed = 3;
inline constexpr int kReaderException = 4;

/// What a reading process does after the fork: the default actions for the fault signals and no
/// sanitizer death callback (it dies of its own faults, reported by nobody but its wait status).
void prepare_reader_process() noexcept;

/// A reading process's work: reads `source` with `gmsh` (under the address-space limit of
/// read_msh_in_child) and writes the result to `fd`; frees Gmsh's copy after when `release` (a
/// process that reads again). A failed write ends the process with kReaderWriteFailed; exceptions
/// (std::bad_alloc) propagate, and the caller ends with kReaderException.
void write_reader_result(const GmshModule& gmsh, const std::string& source, std::size_t file_size, int fd,
                         bool release);

/// How read_msh_in_child gets its reader's outcome: run_reader_process unless a harness set
/// another (the mesh_msh fuzz target's fork server, which starts readers from a small process
/// with Gmsh already loaded). nullptr restores the default.
using ReaderRunner = ReaderOutcome (*)(const GmshModule& gmsh, const std::string& source, std::size_t file_size);
void set_reader_runner(ReaderRunner runner);

/// Reads `path` with `gmsh` in a forked child, under an address-space limit of 1 GiB plus 64
/// times the file's size (not under AddressSanitizer, whose shadow memory the limit would count),
/// and copies the result back through a pipe. The reader opens it through a link of its own in a
/// private folder (TMPDIR or /tmp), so that Gmsh's merge of NAME.opt after a file NAME finds
/// nothing to run. Throws bcid::Error naming `source` with Gmsh's
/// message, or when the child dies (a signal, a non-zero exit) or sends a malformed result.
GmshFile read_msh_in_child(const GmshModule& gmsh, const std::string& source,
                           std::size_t file_size);

}  // namespace bcid::mesh::io::detail

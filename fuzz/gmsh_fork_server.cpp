// A fork server for the mesh_msh fuzz target: requests (a path and a size) go down one pipe, the
// server has them read by a reader process it keeps for several inputs and sends back the
// reader's wait status (0 while it lives) and bytes.
#include "gmsh_fork_server.hpp"

#include "mesh/io/gmsh_child.hpp"
#include "mesh/io/gmsh_loader.hpp"

#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace bcid::fuzz {

namespace {

namespace detail = mesh::io::detail;

int g_requests = -1;   // the fuzzing process writes requests here
int g_responses = -1;  // and reads the server's answers here

// Whole transfers or false (the other end closed or failed).
bool write_all(int fd, const void* data, std::size_t size) {
    const auto* at = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t n = ::write(fd, at, size);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        at += n;
        size -= static_cast<std::size_t>(n);
    }
    return true;
}

bool read_all(int fd, void* data, std::size_t size) {
    auto* at = static_cast<char*>(data);
    while (size > 0) {
        const ssize_t n = ::read(fd, at, size);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        at += n;
        size -= static_cast<std::size_t>(n);
    }
    return true;
}

// One request: the path's length, the path, the file's size (the same framing on every pipe).
bool read_request(int fd, std::string& source, std::uint64_t& file_size) {
    std::uint64_t length = 0;
    if (!read_all(fd, &length, sizeof length)) return false;
    source.assign(length, '\0');
    return read_all(fd, source.data(), length) && read_all(fd, &file_size, sizeof file_size);
}

bool write_request(int fd, const std::string& source, std::uint64_t file_size) {
    const std::uint64_t length = source.size();
    return write_all(fd, &length, sizeof length) && write_all(fd, source.data(), source.size()) &&
           write_all(fd, &file_size, sizeof file_size);
}

// How many inputs one reader takes before the server starts a fresh one (it starts one at once
// after a reader dies): a reader's Gmsh is initialised and finalised around each input by the
// product's own session, so what one input leaves behind is what the product's finalize leaves.
// BCID_FUZZ_READS_PER_READER=1 forks one reader per input, as the product does.
int reads_per_reader() {
    const char* value = std::getenv("BCID_FUZZ_READS_PER_READER");
    const int n = value != nullptr ? std::atoi(value) : 0;
    return n > 0 ? n : 500;
}

// A reader that the server keeps for several inputs: requests down `requests`, the result of
// each into `result` (a memory file: the reader never blocks on a full pipe), its size back up
// `acks`. It dies of its faults as a product reader does, and the server reports its wait status.
struct Reader {
    pid_t pid = -1;
    int requests = -1;
    int acks = -1;
    int reads = 0;
};

[[noreturn]] void reader_main(const detail::GmshModule& gmsh, int requests, int result, int acks) noexcept {
    detail::prepare_reader_process();
    for (;;) {
        std::string source;
        std::uint64_t file_size = 0;
        if (!read_request(requests, source, file_size)) ::_exit(0);
        if (::ftruncate(result, 0) != 0 || ::lseek(result, 0, SEEK_SET) != 0) ::_exit(detail::kReaderWriteFailed);
        try {
            detail::write_reader_result(gmsh, source, static_cast<std::size_t>(file_size), result, true);
        } catch (...) {
            ::_exit(detail::kReaderException);
        }
        const std::uint64_t size = static_cast<std::uint64_t>(::lseek(result, 0, SEEK_CUR));
        if (!write_all(acks, &size, sizeof size)) ::_exit(0);
    }
}

void stop(Reader& reader) {
    if (reader.pid < 0) return;
    ::close(reader.requests);
    ::close(reader.acks);
    int status = 0;
    while (::waitpid(reader.pid, &status, 0) < 0 && errno == EINTR) {
    }
    reader = Reader{};
}

void start(const detail::GmshModule& gmsh, Reader& reader, int result, int server_requests, int server_responses) {
    int requests[2], acks[2];
    if (::pipe(requests) != 0 || ::pipe(acks) != 0) ::_exit(3);
    const pid_t pid = ::fork();
    if (pid < 0) ::_exit(3);
    if (pid == 0) {
        ::close(requests[1]);
        ::close(acks[0]);
        ::close(server_requests);
        ::close(server_responses);
        reader_main(gmsh, requests[0], result, acks[1]);
    }
    ::close(requests[0]);
    ::close(acks[1]);
    reader = Reader{pid, requests[1], acks[0], 0};
}

// The bytes a reader left in the memory file (all of them after an ack, what it wrote before it
// died otherwise: the product's parent reads its pipe to the end too).
std::string result_bytes(int result) {
    struct stat st {};
    if (::fstat(result, &st) != 0) ::_exit(3);
    std::string bytes(static_cast<std::size_t>(st.st_size), '\0');
    std::size_t at = 0;
    while (at < bytes.size()) {
        const ssize_t n = ::pread(result, bytes.data() + at, bytes.size() - at, static_cast<off_t>(at));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) ::_exit(3);
        at += static_cast<std::size_t>(n);
    }
    return bytes;
}

// The server: requests from the fuzzing process, each read by the current reader (a fresh one
// after reads_per_reader() inputs or a death), until the fuzzing process closes its end.
[[noreturn]] void serve(const detail::GmshModule& gmsh, int requests, int responses) {
    const int result = ::memfd_create("bcid-fuzz-msh-result", 0);
    if (result < 0) ::_exit(3);
    const int per_reader = reads_per_reader();
    Reader reader;
    for (;;) {
        std::string source;
        std::uint64_t file_size = 0;
        if (!read_request(requests, source, file_size)) ::_exit(0);
        if (reader.pid >= 0 && reader.reads >= per_reader) stop(reader);
        if (reader.pid < 0) start(gmsh, reader, result, requests, responses);
        ++reader.reads;
        std::int32_t status = 0;
        std::uint64_t size = 0;
        const bool sent = write_request(reader.requests, source, file_size);
        std::string bytes;
        if (sent && read_all(reader.acks, &size, sizeof size)) {
            bytes = result_bytes(result);
            if (bytes.size() != size) ::_exit(3);
        } else {  // the reader died on this input: its wait status is the answer
            bytes = result_bytes(result);
            ::close(reader.requests);
            ::close(reader.acks);
            int wait_status = 0;
            while (::waitpid(reader.pid, &wait_status, 0) < 0 && errno == EINTR) {
            }
            status = wait_status;
            reader = Reader{};
        }
        const std::uint64_t n = bytes.size();
        if (!write_all(responses, &status, sizeof status) || !write_all(responses, &n, sizeof n) ||
            !write_all(responses, bytes.data(), bytes.size()))
            ::_exit(0);
    }
}

// The runner read_msh_in_child calls in the fuzzing process. The server gone is a harness
// failure, not an answer to the input: abort (libFuzzer reports it).
detail::ReaderOutcome run_through_server(const detail::GmshModule&, const std::string& source, std::size_t file_size) {
    detail::ReaderOutcome out;
    std::int32_t status = 0;
    std::uint64_t n = 0;
    if (!write_request(g_requests, source, file_size) || !read_all(g_responses, &status, sizeof status) ||
        !read_all(g_responses, &n, sizeof n)) {
        std::fprintf(stderr, "fuzz: the Gmsh fork server is gone\n");
        std::abort();
    }
    out.status = status;
    out.bytes.resize(n);
    if (!read_all(g_responses, out.bytes.data(), n)) {
        std::fprintf(stderr, "fuzz: the Gmsh fork server is gone\n");
        std::abort();
    }
    return out;
}

}  // namespace

void start_gmsh_fork_server(const std::filesystem::path& warm_up) {
    const detail::GmshModule& gmsh = detail::gmsh_module();
    // One read in this process first: Gmsh's libraries bind their symbols and set their statics
    // here, so that neither the server's readers nor this process repeat it per input.
    gmsh.free_mesh(gmsh.read(warm_up.c_str()));
    int requests[2], responses[2];
    if (::pipe(requests) != 0 || ::pipe(responses) != 0) {
        std::perror("fuzz: pipe");
        std::exit(2);
    }
    const pid_t pid = ::fork();
    if (pid < 0) {
        std::perror("fuzz: fork");
        std::exit(2);
    }
    if (pid == 0) {
        ::close(requests[1]);
        ::close(responses[0]);
        for (const int signal : {SIGINT, SIGTERM, SIGSEGV, SIGBUS, SIGABRT, SIGFPE, SIGILL})
            (void)std::signal(signal, SIG_DFL);
        (void)std::signal(SIGPIPE, SIG_IGN);  // a reader gone is seen at its pipe's end, not a signal
        serve(gmsh, requests[0], responses[1]);
    }
    ::close(requests[0]);
    ::close(responses[1]);
    g_requests = requests[1];
    g_responses = responses[0];
    detail::set_reader_runner(run_through_server);
}

}  // namespace bcid::fuzz

// libFuzzer refuses single allocations above -malloc_limit_mb (-rss_limit_mb, 2048 by default) with
// malloc hooks that it installs after LLVMFuzzerInitialize, where the fork server starts: the
// readers it forks would not have them. AddressSanitizer's own cap holds in every process
// (ASAN_OPTIONS may override it).
extern "C" const char* __asan_default_options() { return "max_allocation_size_mb=2048"; }

// A fork server for the mesh_msh fuzz target: requests (a path and a size) go down one pipe, the
// server forks the product's reader for each and sends back its wait status and bytes.
#include "gmsh_fork_server.hpp"

#include "mesh/io/gmsh_child.hpp"
#include "mesh/io/gmsh_loader.hpp"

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

// The server: one reader per request, until the fuzzing process closes its end.
[[noreturn]] void serve(const detail::GmshModule& gmsh, int requests, int responses) {
    for (;;) {
        std::uint64_t length = 0, file_size = 0;
        if (!read_all(requests, &length, sizeof length)) ::_exit(0);
        std::string source(length, '\0');
        if (!read_all(requests, source.data(), length) || !read_all(requests, &file_size, sizeof file_size))
            ::_exit(0);
        // The product's reader process, forked from here (it inherits this server's two pipe
        // ends, which it never uses and closes by exiting).
        detail::ReaderOutcome outcome;
        try {
            outcome = detail::run_reader_process(gmsh, source, static_cast<std::size_t>(file_size));
        } catch (...) {
            ::_exit(3);  // no pipe or no process: the fuzzing process sees the server gone
        }
        const std::int32_t st = outcome.status;
        const std::uint64_t n = outcome.bytes.size();
        if (!write_all(responses, &st, sizeof st) || !write_all(responses, &n, sizeof n) ||
            !write_all(responses, outcome.bytes.data(), outcome.bytes.size()))
            ::_exit(0);
    }
}

// The runner read_msh_in_child calls in the fuzzing process. The server gone is a harness
// failure, not an answer to the input: abort (libFuzzer reports it).
detail::ReaderOutcome run_through_server(const detail::GmshModule&, const std::string& source, std::size_t file_size) {
    const std::uint64_t length = source.size(), size = file_size;
    detail::ReaderOutcome out;
    std::int32_t status = 0;
    std::uint64_t n = 0;
    if (!write_all(g_requests, &length, sizeof length) || !write_all(g_requests, source.data(), source.size()) ||
        !write_all(g_requests, &size, sizeof size) || !read_all(g_responses, &status, sizeof status) ||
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

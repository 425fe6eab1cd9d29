// Gmsh's reader in a forked child (gmsh_child.hpp): the child reads, writes the result to a pipe
// and leaves with _exit; the parent reads the pipe to its end, then waits for the child.
#include "gmsh_child.hpp"

#include <bcid/core/error.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <span>
#include <type_traits>

#if defined(__SANITIZE_ADDRESS__)
#define BCID_GMSH_CHILD_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BCID_GMSH_CHILD_ASAN 1
#endif
#endif

// Sanitizer runtimes (weak: absent in a normal build).
extern "C" [[gnu::weak]] void __sanitizer_set_death_callback(void (*callback)(void));

namespace bcid::mesh::io::detail {

namespace {

// Result kinds the child sends first.
constexpr std::uint8_t kMesh = 1;
constexpr std::uint8_t kGmshError = 2;


class PipeWriter {
public:
    explicit PipeWriter(int fd) : m_fd(fd) {}

    void bytes(const void* data, std::size_t size) {
        const auto* at = static_cast<const char*>(data);
        while (size > 0) {
            const ssize_t n = ::write(m_fd, at, size);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) ::_exit(kReaderWriteFailed);
            at += n;
            size -= static_cast<std::size_t>(n);
        }
    }

    template <typename T>
    void value(T v) {
        static_assert(std::is_trivially_copyable_v<T>);
        bytes(&v, sizeof v);
    }

    template <typename T>
    void array(const T* data, std::size_t count) {
        value<std::uint64_t>(count);
        if (count > 0) bytes(data, count * sizeof(T));
    }

private:
    int m_fd;
};

class PipeReader {
public:
    PipeReader(const std::string& bytes, const std::string& source)
        : m_bytes(bytes), m_source(source) {}

    template <typename T>
    T value() {
        T v{};
        take(&v, sizeof v);
        return v;
    }

    template <typename T>
    std::vector<T> array() {
        const auto count = value<std::uint64_t>();
        if (count > (m_bytes.size() - m_at) / sizeof(T)) malformed();
        std::vector<T> out(static_cast<std::size_t>(count));
        if (count > 0) take(out.data(), out.size() * sizeof(T));
        return out;
    }

    bool done() const { return m_at == m_bytes.size(); }

    [[noreturn]] void malformed() const {
        fail("{}: cannot read the Gmsh file: the reading process sent a malformed result", m_source);
    }

private:
    void take(void* out, std::size_t size) {
        if (size > m_bytes.size() - m_at) malformed();
        std::memcpy(out, m_bytes.data() + m_at, size);
        m_at += size;
    }

    const std::string& m_bytes;
    const std::string& m_source;
    std::size_t m_at = 0;
};

}  // namespace

// The child's side: read and send; the caller leaves with _exit.
void write_reader_result(const GmshModule& gmsh, const std::string& source, std::size_t file_size, int fd,
                         bool release) {
#ifndef BCID_GMSH_CHILD_ASAN
    const rlim_t limit = (rlim_t{1} << 30) + 64 * static_cast<rlim_t>(file_size);
    rlimit current{};
    if (::getrlimit(RLIMIT_AS, &current) == 0 && (current.rlim_cur == RLIM_INFINITY || current.rlim_cur > limit)) {
        const rlimit wanted{limit, current.rlim_max};
        (void)::setrlimit(RLIMIT_AS, &wanted);
    }
#else
    (void)file_size;
#endif
    const BcidGmshMesh* mesh = gmsh.read(source.c_str());
    PipeWriter out(fd);
    if (mesh->error != nullptr) {
        out.value(kGmshError);
        out.array(mesh->error, std::strlen(mesh->error));
    } else {
        out.value(kMesh);
        out.array(mesh->node_tags, mesh->num_nodes);
        out.array(mesh->coords, 3 * mesh->num_nodes);
        out.value<std::uint64_t>(mesh->num_types);
        for (const BcidGmshElements& block : std::span(mesh->elements, mesh->num_types)) {
            out.value(block.type);
            out.value(block.dim);
            out.array(block.name, block.name != nullptr ? std::strlen(block.name) : 0);
            out.array(block.tags, block.count);
            out.array(block.node_tags, block.num_node_tags);
        }
    }
    if (release) gmsh.free_mesh(mesh);
}

void prepare_reader_process() noexcept {
    // The child dies of its own faults: no handler inherited from the parent (a fuzzer's, a
    // sanitizer's) may report them as the parent's or write files for them.
    if (&__sanitizer_set_death_callback != nullptr) __sanitizer_set_death_callback(nullptr);
    for (const int signal : {SIGSEGV, SIGBUS, SIGABRT, SIGFPE, SIGILL})
        (void)std::signal(signal, SIG_DFL);
}

namespace {

std::string read_to_end(int fd) {
    std::string bytes;
    char buffer[1 << 16];
    for (;;) {
        const ssize_t n = ::read(fd, buffer, sizeof buffer);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        bytes.append(buffer, static_cast<std::size_t>(n));
    }
    return bytes;
}

ReaderRunner g_runner = nullptr;

// Every occurrence of `from` in `text` replaced by `to`.
std::string replace_all(std::string text, const std::string& from, const std::string& to) {
    if (from.empty()) return text;
    for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
        text.replace(at, from.size(), to);
    return text;
}

// The name under which Gmsh reads a file: a link "mesh.msh" to it in a folder of its own, made
// for this read and removed after. Gmsh merges "NAME.opt" after any file NAME it reads, as a .geo
// script (shell commands included): a stray or planted liver.msh.opt beside the mesh must not
// run, nor change the options of the read (Mesh.ScalingFactor, ...).
class PrivateName {
public:
    explicit PrivateName(const std::string& source) {
        std::error_code ec;
        const std::filesystem::path target = std::filesystem::absolute(source, ec);
        const char* tmp = std::getenv("TMPDIR");
        std::string pattern = fmt::format("{}/bcid-msh-XXXXXX", tmp != nullptr && *tmp != '\0' ? tmp : "/tmp");
        if (ec || ::mkdtemp(pattern.data()) == nullptr)
            fail("{}: cannot read the Gmsh file: cannot make a private folder for its reader in {} ({})", source,
                 pattern.substr(0, pattern.rfind('/')), std::strerror(errno));
        m_folder = pattern;
        m_path = m_folder + "/mesh.msh";
        if (::symlink(target.c_str(), m_path.c_str()) != 0) {
            const int error = errno;
            (void)::rmdir(m_folder.c_str());
            fail("{}: cannot read the Gmsh file: cannot link it into {} ({})", source, m_folder, std::strerror(error));
        }
    }
    ~PrivateName() {
        (void)::unlink(m_path.c_str());
        (void)::rmdir(m_folder.c_str());
    }
    PrivateName(const PrivateName&) = delete;
    PrivateName& operator=(const PrivateName&) = delete;

    const std::string& path() const { return m_path; }

private:
    std::string m_folder;
    std::string m_path;
};

// The reading process's side: read, send, leave with _exit. No exception may unwind out of the
// child into the parent's stack (it would go on running the parent's code in the child).
[[noreturn]] void reader_process_main(const GmshModule& gmsh, const std::string& source, std::size_t file_size,
                                      int fd) noexcept {
    prepare_reader_process();
    try {
        write_reader_result(gmsh, source, file_size, fd, false);
    } catch (...) {
        ::_exit(kReaderException);
    }
    ::close(fd);
    ::_exit(0);
}

}  // namespace

void set_reader_runner(ReaderRunner runner) { g_runner = runner; }

ReaderOutcome run_reader_process(const GmshModule& gmsh, const std::string& source, std::size_t file_size) {
    int fds[2];
    if (::pipe(fds) != 0)
        fail("{}: cannot read the Gmsh file: no pipe to a reading process ({})", source,
             std::strerror(errno));
    const pid_t pid = ::fork();
    if (pid < 0) {
        ::close(fds[0]);
        ::close(fds[1]);
        fail("{}: cannot read the Gmsh file: cannot start a reading process ({})", source,
             std::strerror(errno));
    }
    if (pid == 0) {
        ::close(fds[0]);
        reader_process_main(gmsh, source, file_size, fds[1]);
    }
    ::close(fds[1]);
    ReaderOutcome outcome;
    outcome.bytes = read_to_end(fds[0]);
    ::close(fds[0]);
    while (::waitpid(pid, &outcome.status, 0) < 0 && errno == EINTR) {
    }
    return outcome;
}

GmshFile read_msh_in_child(const GmshModule& gmsh, const std::string& source,
                           std::size_t file_size) {
    const PrivateName private_name(source);
    ReaderOutcome outcome;
    try {
        outcome = (g_runner != nullptr ? g_runner : run_reader_process)(gmsh, private_name.path(), file_size);
    } catch (const Error& e) {
        throw Error(replace_all(e.what(), private_name.path(), source));
    }
    const int status = outcome.status;
    const std::string& bytes = outcome.bytes;
    if (WIFSIGNALED(status))
        fail("{}: cannot read the Gmsh file: Gmsh's reader died of signal {} ({}) on it", source,
             WTERMSIG(status), strsignal(WTERMSIG(status)));
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        fail("{}: cannot read the Gmsh file: Gmsh's reader failed on it ({})", source,
             WIFEXITED(status) && WEXITSTATUS(status) == kReaderException
                 ? "an exception, out of memory most likely"
                 : fmt::format("exit code {}", WIFEXITED(status) ? WEXITSTATUS(status) : -1));

    PipeReader in(bytes, source);
    const auto kind = in.value<std::uint8_t>();
    if (kind == kGmshError) {
        const std::vector<char> message = in.array<char>();
        fail("{}: cannot read the Gmsh file: {}", source,
             replace_all(std::string(message.begin(), message.end()), private_name.path(), source));
    }
    if (kind != kMesh) in.malformed();
    GmshFile file;
    file.node_tags = in.array<std::size_t>();
    file.coords = in.array<double>();
    if (file.coords.size() != 3 * file.node_tags.size()) in.malformed();
    const auto types = in.value<std::uint64_t>();
    for (std::uint64_t t = 0; t < types; ++t) {
        GmshFile::Elements block;
        block.type = in.value<int>();
        block.dim = in.value<int>();
        const std::vector<char> name = in.array<char>();
        block.name.assign(name.begin(), name.end());
        block.tags = in.array<std::size_t>();
        block.node_tags = in.array<std::size_t>();
        file.elements.push_back(std::move(block));
    }
    if (!in.done()) in.malformed();
    return file;
}

}  // namespace bcid::mesh::io::detail

// Output files that are never half-written: write to a temporary name beside, flush, rename.
#include <bcid/core/atomic_file.hpp>

#include <bcid/core/error.hpp>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <system_error>
#include <thread>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

namespace bcid {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kTemporaryTag = ".tmp-";
// Test hook (documented in the README as test-only): a write of a file with this name pauses
// for kTestPause between the complete temporary and the rename, so a test can kill it there.
constexpr const char* kTestPauseVariable = "BCID_TEST_PAUSE_BEFORE_RENAME";
constexpr auto kTestPause = std::chrono::seconds(30);
// A writer that fails with less than this left on the device ran out of space: writers report
// it in their own words (VTK: "returned failure for request"), the free space says it plainly.
constexpr unsigned long long kFullDeviceBytes = 64 * 1024;

std::string temporary_prefix(const fs::path& path) {
    std::string prefix(1, '.');  // built by appends: "." + string trips GCC 12's -Wrestrict
    prefix.append(path.filename().string());
    prefix.append(kTemporaryTag);
    return prefix;
}

// The extension a temporary keeps: the last one, or the last two for a compressed file
// ("x.nii.gz": ".nii.gz"), since writers (ITK) choose the format by them.
std::string kept_extension(const fs::path& path) {
    const std::string last = path.extension().string();
    if (last == ".gz" && !path.stem().extension().empty())
        return path.stem().extension().string() + last;
    return last;
}

// The process id in a temporary's name, or -1 when the name is not one of `path`'s temporaries.
long temporary_pid(const fs::path& file, const fs::path& path) {
    const std::string name = file.filename().string();
    const std::string prefix = temporary_prefix(path);
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) return -1;
    size_t i = prefix.size();
    long pid = 0;
    const size_t digits = i;
    while (i < name.size() && name[i] >= '0' && name[i] <= '9' && i - digits < 10)
        pid = pid * 10 + (name[i++] - '0');
    if (i == digits || i >= name.size() || name[i] != '-') return -1;
    const size_t counter = ++i;
    while (i < name.size() && name[i] >= '0' && name[i] <= '9') ++i;
    if (i == counter || name.substr(i) != kept_extension(path)) return -1;
    return pid;
}

std::string errno_text() {
    return std::strerror(errno);
}

// fsync of a file's data, and a check that the writer left some.
void flush_to_disk(const fs::path& temporary, const fs::path& path) {
    const int fd = ::open(temporary.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) fail("{}: the writer left no file ({})", path.string(), errno_text());
    struct stat status {};
    const bool empty = ::fstat(fd, &status) == 0 && status.st_size == 0;
    const bool synced = ::fsync(fd) == 0;
    const std::string reason = synced ? "" : errno_text();
    ::close(fd);
    if (empty) fail("{}: the writer produced no output", path.string());
    if (!synced) fail("{}: cannot flush the file to disk ({})", path.string(), reason);
}

// Best effort: the rename itself reaches the disk.
void sync_directory(const fs::path& directory) {
    const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return;
    ::fsync(fd);
    ::close(fd);
}

bool device_is_full(const fs::path& directory) {
    struct statvfs s {};
    if (::statvfs(directory.c_str(), &s) != 0) return false;
    return static_cast<unsigned long long>(s.f_bavail) * s.f_frsize < kFullDeviceBytes;
}

void pause_if_testing(const fs::path& path) {
    const char* name = std::getenv(kTestPauseVariable);
    if (name && path.filename() == name) std::this_thread::sleep_for(kTestPause);
}

}  // namespace

fs::path temporary_path(const fs::path& path) {
    static std::atomic<unsigned> counter{0};
    return path.parent_path() / (temporary_prefix(path) + std::to_string(::getpid()) + "-" +
                                 std::to_string(counter++) + kept_extension(path));
}

bool is_temporary_of(const fs::path& file, const fs::path& path) {
    return temporary_pid(file, path) >= 0;
}

int remove_dead_temporaries(const fs::path& path) {
    const fs::path directory = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    std::error_code ec;
    int removed = 0;
    for (const auto& entry : fs::directory_iterator(directory, ec)) {
        const long pid = temporary_pid(entry.path(), path);
        if (pid <= 0 || pid == ::getpid()) continue;
        if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // still running
        std::error_code remove_ec;
        if (fs::remove(entry.path(), remove_ec)) ++removed;
    }
    return removed;
}

void check_destination(const fs::path& path) {
    const fs::path directory = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    std::error_code ec;
    if (!fs::is_directory(directory, ec))
        fail("{}: cannot write, directory '{}' does not exist", path.string(), directory.string());
    if (fs::is_directory(path, ec)) fail("{}: cannot write, it is a directory", path.string());
}

void write_atomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
    const fs::path directory = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    std::error_code ec;
    check_destination(path);
    remove_dead_temporaries(path);

    const fs::path temporary = temporary_path(path);
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0)
        fail("{}: cannot write, directory '{}' is not writable ({})", path.string(),
             directory.string(), errno_text());
    ::close(fd);
    try {
        write(temporary);
        flush_to_disk(temporary, path);
        pause_if_testing(path);
        fs::rename(temporary, path, ec);
        if (ec) fail("{}: cannot replace the file ({})", path.string(), ec.message());
    } catch (const Error&) {
        const bool full = device_is_full(directory);
        fs::remove(temporary, ec);
        if (full) fail("{}: cannot write, no space left on the device", path.string());
        throw;
    } catch (...) {
        fs::remove(temporary, ec);
        throw;
    }
    sync_directory(directory);
}

void write_file_atomically(const fs::path& path, std::string_view content) {
    write_atomically(path, [&](const fs::path& temporary) {
        const int fd = ::open(temporary.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
        if (fd < 0) fail("{}: cannot open for writing ({})", path.string(), errno_text());
        size_t written = 0;
        while (written < content.size()) {
            const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) {
                const std::string reason = n < 0 ? errno_text() : "nothing written";
                ::close(fd);
                fail("{}: write failed after {} of {} bytes ({})", path.string(), written,
                     content.size(), reason);
            }
            written += static_cast<size_t>(n);
        }
        if (::close(fd) != 0) fail("{}: write failed ({})", path.string(), errno_text());
    });
}

}  // namespace bcid

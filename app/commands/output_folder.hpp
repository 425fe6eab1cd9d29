// The output directory of one command run: what earlier bcid runs left there goes first.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace bcid::app {

/// Name of the manifest in an output directory: the files bcid wrote there (JSON).
inline constexpr const char* kManifestName = ".bcid-outputs.json";

/// An output directory that never mixes two runs. `begin()` removes the files an earlier bcid
/// run recorded in the manifest and the files this command writes (and their temporaries), then
/// records this run's files in the manifest before any is written; the command writes
/// summary.json last. Files bcid did not write are never touched, nor the run's inputs.
class OutputFolder {
public:
    /// `outputs`: the file names this command may write there, summary.json included.
    OutputFolder(std::filesystem::path dir, std::vector<std::string> outputs);

    /// Marks an input of this run: never removed, even when an earlier run wrote it there.
    void protect(const std::filesystem::path& input);

    /// Creates the directory, removes the earlier outputs (summary.json first) and records this
    /// run's files. Throws bcid::Error naming the directory or the file that cannot be removed.
    void begin();

    /// After a failed run: removes what `begin()` would, so that no result of an earlier run
    /// stays beside the failure; errors are ignored (the run already reports one).
    void clear_after_failure() noexcept;

    /// The path of output `name`, one of the names given to the constructor.
    std::filesystem::path path(const std::string& name) const;

    const std::filesystem::path& dir() const { return m_dir; }

private:
    // Removes earlier outputs; returns the recorded names kept (protected inputs).
    std::vector<std::string> remove_earlier_outputs(bool strict) const;
    bool is_protected(const std::filesystem::path& file) const;

    std::filesystem::path m_dir;
    std::vector<std::string> m_outputs;
    std::vector<std::filesystem::path> m_protected;
};

}  // namespace bcid::app

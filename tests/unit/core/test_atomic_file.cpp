#include <bcid/core/atomic_file.hpp>
#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;

namespace {

// No process has this id (Linux's pid_max is at most 2^22).
constexpr long kDeadPid = 99999999;

class AtomicFile : public ::testing::Test {
protected:
    void SetUp() override {
        m_dir = fs::temp_directory_path() /
                ("bcid_atomic_" + std::to_string(::getpid()) + "_" +
                 ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(m_dir);
        fs::create_directories(m_dir);
    }
    void TearDown() override { fs::remove_all(m_dir); }

    std::string read(const fs::path& p) const {
        std::ifstream in(p, std::ios::binary);
        return {std::istreambuf_iterator<char>(in), {}};
    }
    // Every name in the directory.
    std::vector<std::string> names() const {
        std::vector<std::string> out;
        for (const auto& e : fs::directory_iterator(m_dir)) out.push_back(e.path().filename());
        std::sort(out.begin(), out.end());
        return out;
    }

    fs::path m_dir;
};

TEST_F(AtomicFile, WritesAndReplacesLeavingNoTemporary) {
    const fs::path p = m_dir / "summary.json";
    bcid::write_file_atomically(p, "first\n");
    EXPECT_EQ(read(p), "first\n");
    bcid::write_file_atomically(p, "second, longer\n");
    EXPECT_EQ(read(p), "second, longer\n");
    EXPECT_EQ(names(), std::vector<std::string>{"summary.json"});
}

TEST_F(AtomicFile, TemporaryIsHiddenBesideAndKeepsTheExtension) {
    const fs::path p = m_dir / "deformed.vtu";
    const fs::path t = bcid::temporary_path(p);
    EXPECT_EQ(t.parent_path(), m_dir);
    EXPECT_EQ(
        t.filename().string().rfind(".deformed.vtu.tmp-" + std::to_string(::getpid()) + "-", 0),
        0u);
    EXPECT_EQ(t.extension(), ".vtu");
    EXPECT_NE(bcid::temporary_path(p), t);  // unique per call
    EXPECT_TRUE(bcid::is_temporary_of(t, p));
    EXPECT_FALSE(bcid::is_temporary_of(m_dir / "deformed.vtu", p));
    EXPECT_FALSE(bcid::is_temporary_of(m_dir / ".deformed.vtu.tmp-12-x.vtu", p));
    EXPECT_FALSE(bcid::is_temporary_of(m_dir / ".other.vtu.tmp-12-0.vtu", p));
    // A compressed image keeps both extensions: ITK picks NIfTI by ".nii.gz".
    const fs::path image = m_dir / "labels.nii.gz";
    const std::string name = bcid::temporary_path(image).filename().string();
    EXPECT_EQ(name.substr(name.size() - 7), ".nii.gz") << name;
    EXPECT_TRUE(bcid::is_temporary_of(m_dir / name, image));
    EXPECT_FALSE(bcid::is_temporary_of(m_dir / ".labels.nii.gz.tmp-12-0.gz", image));
}

TEST_F(AtomicFile, FailingWriterLeavesTheOldFileAndNoTemporary) {
    const fs::path p = m_dir / "registered.vtu";
    bcid::write_file_atomically(p, "old");
    EXPECT_THROW(bcid::write_atomically(p,
                                        [](const fs::path& t) {
                                            std::ofstream(t) << "half of it";
                                            bcid::fail("{}: disk full", t.string());
                                        }),
                 bcid::Error);
    EXPECT_EQ(read(p), "old");
    EXPECT_EQ(names(), std::vector<std::string>{"registered.vtu"});
}

TEST_F(AtomicFile, WriterThatLeavesNothingIsAnError) {
    const fs::path p = m_dir / "surface.stl";
    try {
        bcid::write_atomically(p, [](const fs::path&) {});
        FAIL() << "no error";
    } catch (const bcid::Error& e) {
        EXPECT_NE(std::string(e.what()).find("surface.stl: the writer produced no output"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_TRUE(names().empty());
}

TEST_F(AtomicFile, MissingDirectoryIsNamed) {
    const fs::path p = m_dir / "missing" / "summary.json";
    try {
        bcid::write_file_atomically(p, "x");
        FAIL() << "no error";
    } catch (const bcid::Error& e) {
        EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    }
}

TEST_F(AtomicFile, RemovesOnlyTheTemporariesOfDeadProcesses) {
    const fs::path p = m_dir / "deformed.vtu";
    const std::string dead = ".deformed.vtu.tmp-" + std::to_string(kDeadPid) + "-0.vtu";
    const std::string mine = ".deformed.vtu.tmp-" + std::to_string(::getpid()) + "-7.vtu";
    const std::string parent = ".deformed.vtu.tmp-" + std::to_string(::getppid()) + "-0.vtu";
    for (const auto& n : {dead, mine, parent, std::string("notes.txt")})
        std::ofstream(m_dir / n) << "partial";
    EXPECT_EQ(bcid::remove_dead_temporaries(p), 1);
    auto expected = std::vector<std::string>{mine, parent, "notes.txt"};
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(names(), expected);
}

}  // namespace

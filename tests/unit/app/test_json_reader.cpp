// Tests of read_json_file's limits: size, nesting depth, numbers out of range.
#include "config/json_reader.hpp"

#include <bcid/core/input_limits.hpp>

#include "../mesh/io/io_test_support.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <string>

namespace bcid::app {
namespace {

using mesh::io::test::TempDir;
using mesh::io::test::write_text;

constexpr double kFailFastSeconds = 2.0;  // refusals come before any deep value is built

TEST(JsonReader, RefusesNestingDeeperThanTheLimit) {
    TempDir dir;
    const int depth = kMaxJsonDepth;
    write_text(dir / "ok.json", std::string(depth, '[') + std::string(depth, ']'));
    EXPECT_TRUE(read_json_file((dir / "ok.json").string()).is_array());
    write_text(dir / "deep.json", std::string(depth + 1, '[') + std::string(depth + 1, ']'));
    BCID_EXPECT_IO_ERROR(read_json_file((dir / "deep.json").string()), dir / "deep.json",
                         "nested deeper than 64");
    const auto start = std::chrono::steady_clock::now();
    write_text(dir / "million.json", std::string(1'000'000, '[') + std::string(1'000'000, ']'));
    BCID_EXPECT_IO_ERROR(read_json_file((dir / "million.json").string()), dir / "million.json",
                         "nested deeper");
    const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
    EXPECT_LT(elapsed.count(), kFailFastSeconds);
}

TEST(JsonReader, RefusesAFileLargerThanTheLimit) {
    TempDir dir;
    const auto path = dir / "big.json";
    write_text(path, "{}");
    std::filesystem::resize_file(path, kMaxJsonFileBytes + 1);
    BCID_EXPECT_IO_ERROR(read_json_file(path.string()), path, "larger than a configuration");
}

TEST(JsonReader, RefusesNumbersOutOfRange) {
    TempDir dir;
    write_text(dir / "float.json", "{\"young_modulus\": 1e400}");
    BCID_EXPECT_IO_ERROR(read_json_file((dir / "float.json").string()), dir / "float.json",
                         "invalid JSON");
    write_text(dir / "integer.json", "{\"steps\": 18446744073709551615}");
    const nlohmann::json json = read_json_file((dir / "integer.json").string());
    const JsonReader reader(json, "integer.json");
    BCID_EXPECT_IO_ERROR((void)reader.integer("steps", 1), "integer.json", "must be an integer");
}

TEST(JsonReader, AcceptsCommentsOutsideStrings) {
    TempDir dir;
    write_text(dir / "annotated.json",
               "// a scene kept with its notes\n"
               "{\n"
               "  \"mesh\": \"beam.vtu\",   // relative to this file\n"
               "  /* E in Pa */ \"young_modulus\": 5000,\n"
               "  \"note\": \"// not a comment\"\n"
               "}\n");
    const nlohmann::json json = read_json_file((dir / "annotated.json").string());
    EXPECT_EQ(json.at("mesh"), "beam.vtu");
    EXPECT_EQ(json.at("young_modulus"), 5000);
    EXPECT_EQ(json.at("note"), "// not a comment");
    EXPECT_EQ(json.size(), 3u);
    // An unterminated block comment is still malformed JSON, named as such.
    write_text(dir / "open.json", "{\"mesh\": \"beam.vtu\" /* never closed\n}\n");
    BCID_EXPECT_IO_ERROR(read_json_file((dir / "open.json").string()), dir / "open.json",
                         "invalid JSON");
}

}  // namespace
}  // namespace bcid::app

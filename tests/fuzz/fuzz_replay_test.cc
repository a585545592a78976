// Every input of the fuzzing corpus (tests/fuzz/corpus/<target>) and every crash the fuzzers
// ever found (tests/fuzz/regressions/<target>-*) replayed through the fuzzed entry points in
// the ordinary build: each must return or throw one of the documented errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "tests/fuzz/fuzz_entries.h"

namespace nauplius::fuzz {
namespace {

std::string Read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void Replay(const Target& target, const std::filesystem::path& file) {
  const std::string bytes = Read(file);
  SCOPED_TRACE(file.string());
  EXPECT_NO_FATAL_FAILURE(
      target.run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
}

TEST(FuzzReplayTest, CorpusAndRegressionsAreHandled) {
  const std::filesystem::path root = NAUPLIUS_FUZZ_DIR;
  int replayed = 0;
  for (const Target& target : Targets()) {
    for (const auto& entry : std::filesystem::directory_iterator(root / "corpus" / target.name)) {
      Replay(target, entry.path());
      ++replayed;
    }
    // The folder is in git (its README keeps it there); a missing one would hide regressions.
    ASSERT_TRUE(std::filesystem::is_directory(root / "regressions"));
    for (const auto& entry : std::filesystem::directory_iterator(root / "regressions")) {
      if (entry.path().filename().string().rfind(std::string(target.name) + "-", 0) == 0) {
        Replay(target, entry.path());
        ++replayed;
      }
    }
  }
  // The corpus is in the repository: an empty replay means it was not found.
  EXPECT_GE(replayed, 20);
}

}  // namespace
}  // namespace nauplius::fuzz

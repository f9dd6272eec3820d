#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "molten/core/atomic_file.h"
#include "molten/core/error.h"

namespace fs = std::filesystem;

namespace {
fs::path freshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("molten-test-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}
std::size_t fileCount(const fs::path& dir) {
  return std::distance(fs::directory_iterator(dir), fs::directory_iterator());
}
}  // namespace

TEST(AtomicFile, CommitReplacesTargetAndLeavesNoTemporary) {
  const fs::path dir = freshDir("atomic-commit");
  const fs::path target = dir / "out.vdb";
  std::ofstream(target) << "old";
  {
    molten::AtomicFile out(target);
    EXPECT_EQ(out.tempPath().extension(), ".vdb");
    std::ofstream(out.tempPath()) << "new";
    // Until commit, the old file is untouched.
    std::ifstream in(target);
    std::string s;
    in >> s;
    EXPECT_EQ(s, "old");
    out.commit();
  }
  std::ifstream in(target);
  std::string s;
  in >> s;
  EXPECT_EQ(s, "new");
  EXPECT_EQ(fileCount(dir), 1u);
}

TEST(AtomicFile, AbandonedWriteLeavesNothingBehind) {
  const fs::path dir = freshDir("atomic-abandon");
  {
    molten::AtomicFile out(dir / "out.exr");
    std::ofstream(out.tempPath()) << "half-written";
  }
  EXPECT_EQ(fileCount(dir), 0u);
}

TEST(AtomicFile, UnwritableDirectoryIsAnInputError) {
  EXPECT_THROW(molten::AtomicFile("/nonexistent-dir/out.vdb"), molten::InputError);
}

TEST(AtomicFile, RemoveTemporariesForAbortLeavesTargetsAlone) {
  const auto dir = std::filesystem::temp_directory_path() / "molten_atomic_abort";
  std::filesystem::create_directories(dir);
  const auto target = dir / "out.exr";
  { std::ofstream(target) << "good"; }
  molten::AtomicFile pending(target);
  { std::ofstream(pending.tempPath()) << "half"; }
  ASSERT_TRUE(std::filesystem::exists(pending.tempPath()));
  molten::removeAtomicTemporaries();  // what a second SIGINT does before the process ends
  EXPECT_FALSE(std::filesystem::exists(pending.tempPath()));
  std::ifstream in(target);
  std::string text;
  in >> text;
  EXPECT_EQ(text, "good");
  std::filesystem::remove_all(dir);
}

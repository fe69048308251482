#include "avhmm/io/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace avhmm::io {
namespace {

namespace fs = std::filesystem;

TEST(AtomicFile, WritesReplacesAndLeavesNoTemporaries) {
  const fs::path dir = fs::temp_directory_path() / ("avhmm-atomic-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "out.txt").string();
  ASSERT_TRUE(write_file_atomic(path, "first").ok());
  ASSERT_TRUE(write_file_atomic(path, "second, longer").ok());
  EXPECT_EQ(*read_file(path), "second, longer");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  fs::remove_all(dir);
}

TEST(AtomicFile, ReportsTheMissingFolder) {
  const Status status = write_file_atomic("/nonexistent-avhmm-dir/out.txt", "x");
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("/nonexistent-avhmm-dir/out.txt"), std::string::npos) << status.message();
  auto read = read_file("/nonexistent-avhmm-dir/in.txt");
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.message().find("No such file"), std::string::npos) << read.message();
}

}  // namespace
}  // namespace avhmm::io

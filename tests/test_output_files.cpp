// The atomic writer every output goes through (octrace/image_io.h write_file_atomic), as the
// library API and the tool use it: a new file renamed into place, and never a rename over a
// device, pipe or folder (as root, renaming over /dev/null replaces the device with a file;
// something on the development machine did just that on 2026-12-17).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>

#include "octrace/error.h"
#include "octrace/image_io.h"
#include "test_support.h"

namespace octrace {
namespace {

TEST(WriteFileAtomic, WritesAndReplacesRegularFiles) {
  const auto p = test::scratch_dir() / "out.bin";
  write_file_atomic(p.string(), "first");
  EXPECT_EQ(test::slurp(p), "first");
  write_file_atomic(p.string(), "second");
  EXPECT_EQ(test::slurp(p), "second");
  for (const auto& e : std::filesystem::directory_iterator(p.parent_path()))
    EXPECT_EQ(e.path().extension(), ".bin") << "a temporary was left: " << e.path();
}

TEST(WriteFileAtomic, RefusesDevicesAndFolders) {
  // A pipe stands in for a device: if this check ever regressed, a test on /dev/null itself would
  // replace the machine's /dev/null when run as root (as CI does).
  const auto fifo = test::scratch_dir() / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    write_file_atomic(fifo.string(), "x");
    ADD_FAILURE() << "an output was renamed over a pipe";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(fifo.string() + ": not a regular file"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(std::filesystem::is_fifo(fifo)) << "the pipe was replaced";
  const auto dir = test::scratch_dir() / "folder";
  std::filesystem::create_directories(dir);
  EXPECT_THROW(write_file_atomic(dir.string(), "x"), Error);
  EXPECT_TRUE(std::filesystem::is_directory(dir));
}

}  // namespace
}  // namespace octrace

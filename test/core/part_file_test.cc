// io::PartFile: an output is replaced whole on Commit, and left as it was (with no part beside it)
// when the writer gives up.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "lifelong_mapping/io/part_file.h"
#include "temp_dir.h"

namespace lifelong_mapping {
namespace io {
namespace {

std::string Read(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(PartFile, CommitReplacesTheOutputAndAnUncommittedPartLeavesItAsItWas) {
  const std::string output = testing_files::TempFile("part_file.txt");
  std::ofstream(output) << "before";
  {
    PartFile part(output);
    EXPECT_EQ(part.path(), output + ".part");
    std::ofstream(part.path()) << "half";  // the writer fails before Commit
  }
  EXPECT_EQ(Read(output), "before");
  EXPECT_FALSE(std::filesystem::exists(output + ".part"));
  {
    PartFile part(output);
    std::ofstream(part.path()) << "after";
    part.Commit();
  }
  EXPECT_EQ(Read(output), "after");
  EXPECT_FALSE(std::filesystem::exists(output + ".part"));
  PartFile nothing_written(output);
  EXPECT_THROW(nothing_written.Commit(), std::runtime_error);  // no part to rename: says so
  EXPECT_EQ(Read(output), "after");
  std::filesystem::remove(output);
}

}  // namespace
}  // namespace io
}  // namespace lifelong_mapping

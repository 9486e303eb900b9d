// Where the tests write their files: one fresh directory per test program (mkdtemp, so two runs at
// once never share a file), removed with everything in it when the program ends. A program that
// crashes leaves it behind for a look; a forked child that is killed or _exit()s leaves it to its parent.
#ifndef LIFELONG_MAPPING_TEST_CORE_TEMP_DIR_H_
#define LIFELONG_MAPPING_TEST_CORE_TEMP_DIR_H_

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace lifelong_mapping {
namespace testing_files {

// A directory made on construction and removed, recursively, on destruction.
class ScopedTempDir {
 public:
  explicit ScopedTempDir(const std::string& prefix) {
    std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "XXXXXX")).string();
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    if (::mkdtemp(buffer.data()) == nullptr)
      throw std::runtime_error("cannot make a directory like " + pattern + ": " + std::strerror(errno));
    path_ = buffer.data();
    owner_ = ::getpid();
  }
  ~ScopedTempDir() {
    if (::getpid() != owner_) return;  // a forked child that returns must not take its parent's files
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // `name` inside the directory (not created).
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
  pid_t owner_ = 0;
};

// The test program's own directory, made on first use and removed at exit.
inline const ScopedTempDir& ProgramTempDir() {
  static const ScopedTempDir dir("lm_test_");
  return dir;
}

// A path for `name` in the program's directory: a file (not created), or a directory TempSubdir makes.
inline std::string TempFile(const std::string& name) { return ProgramTempDir().File(name); }
inline std::string TempSubdir(const std::string& name) {
  const std::string path = ProgramTempDir().File(name);
  std::filesystem::create_directories(path);
  return path;
}

}  // namespace testing_files
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_TEST_CORE_TEMP_DIR_H_

#include "lifelong_mapping_ros/huge_page_malloc.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>

namespace lifelong_mapping {
namespace ros_conversions {

void UseHugePageMalloc(char** argv) {
#ifdef __linux__
  constexpr char kTunable[] = "glibc.malloc.hugetlb";
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables != nullptr && std::string(tunables).find(kTunable) != std::string::npos) return;  // done
  const char* wanted = std::getenv("LM_HUGE_PAGE_MALLOC");
  if (wanted != nullptr && std::string(wanted) == "0") return;
  // "always [madvise] never": the brackets mark the mode; with "never" there is nothing to gain.
  std::ifstream thp("/sys/kernel/mm/transparent_hugepage/enabled");
  const std::string mode((std::istreambuf_iterator<char>(thp)), std::istreambuf_iterator<char>());
  if (mode.find("[always]") == std::string::npos && mode.find("[madvise]") == std::string::npos) return;
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error || argv == nullptr || argv[0] == nullptr ||
      self.filename() != std::filesystem::path(argv[0]).filename()) {
    return;  // not our own image (a debugger's or valgrind's): leave it alone
  }
  // Huge pages, and blocks up to 32 MB from the heap, whose freed memory up to 256 MB stays
  // mapped: the fields a run remakes all the time then reuse pages already touched instead of
  // faulting (and zeroing) fresh ones.
  const std::string value = (tunables != nullptr && *tunables != '\0' ? std::string(tunables) + ":" : std::string()) +
                            kTunable + "=1:glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=268435456";
  if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  execv(self.c_str(), argv);  // returns only on failure: go on without huge pages
#else
  (void)argv;
#endif
}

}  // namespace ros_conversions
}  // namespace lifelong_mapping

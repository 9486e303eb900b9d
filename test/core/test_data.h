// Where the tests find real data: the shared datasets (absent on a user's fresh clone, so tests
// that need them skip) and the log Debian's mrpt-common ships (always installed by make test).
#ifndef LIFELONG_MAPPING_TEST_CORE_TEST_DATA_H_
#define LIFELONG_MAPPING_TEST_CORE_TEST_DATA_H_

#include <cstdlib>
#include <filesystem>
#include <string>

namespace lifelong_mapping {
namespace testing_data {

// LM_SHARED_DIR overrides the ../shared beside the checkout.
inline std::string SharedDir() {
  const char* env = std::getenv("LM_SHARED_DIR");
  return env != nullptr && *env != '\0' ? env : LM_DEFAULT_SHARED_DIR;
}
inline std::string DatasetPath(const std::string& relative) { return SharedDir() + "/datasets/" + relative; }
inline bool Exists(const std::string& path) { return std::filesystem::exists(path); }
// Whether the shared datasets are here (CI has them; a user's fresh clone does not). With them
// here, a data file a test names must be there too: a missing one fails instead of skipping, so
// that a moved or renamed dataset cannot turn real-data tests into silent skips.
inline bool HaveSharedDatasets() { return std::filesystem::is_directory(SharedDir() + "/datasets"); }

inline std::string SenaRawlogPath() {
  return "/usr/share/mrpt/datasets/2006-01ENE-21-SENA_Telecom Faculty_one_loop_only.rawlog";
}

}  // namespace testing_data
}  // namespace lifelong_mapping

// Skips the test (with a note) when a data file of the shared datasets is absent because they are;
// fails when they are here without it.
#define LM_REQUIRE_FILE(path)                                                                        \
  do {                                                                                               \
    if (!::lifelong_mapping::testing_data::Exists(path)) {                                           \
      if (::lifelong_mapping::testing_data::HaveSharedDatasets()) {                                  \
        FAIL() << (path) << " is missing, though " << ::lifelong_mapping::testing_data::SharedDir()  \
               << "/datasets is here";                                                               \
      }                                                                                              \
      GTEST_SKIP() << "no " << (path) << " here (no shared datasets; LM_SHARED_DIR sets where they are)"; \
    }                                                                                                \
  } while (0)

// Fails the test when a file a Debian package provides is absent: `make test` installs the
// package (mrpt-common's SENA log, scripts/install_deps.sh), so a missing file is a broken
// environment, reported as a failure, not hidden as a skip.
#define LM_REQUIRE_INSTALLED(path)                                                   \
  ASSERT_TRUE(::lifelong_mapping::testing_data::Exists(path))                        \
      << (path) << " is missing: `make deps` (scripts/install_deps.sh) installs it"

#endif  // LIFELONG_MAPPING_TEST_CORE_TEST_DATA_H_

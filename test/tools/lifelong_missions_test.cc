// lifelong_missions --resume: an interrupted experiment continues where it stopped, with nothing
// lost or run twice, and a CSV or store of another plan, a CSV cut short, or a store a run left
// without its CSV (or without --resume), is refused, never appended to. Runs the tool on Debian
// mrpt-common's SENA log (a few seconds per mission).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "../core/test_data.h"
#include "lifelong_mapping/store/map_store.h"

namespace {

namespace fs = std::filesystem;

class LifelongMissions : public ::testing::Test {
 protected:
  void SetUp() override {
    LM_REQUIRE_INSTALLED(lifelong_mapping::testing_data::SenaRawlogPath());
    dir_ = fs::temp_directory_path() / ("lm_missions_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Exit status of the tool with these extra arguments on the SENA log.
  int Run(const std::string& extra) const {
    const std::string source = LM_SOURCE_DIR;
    const std::string command = std::string("'") + LM_LIFELONG_MISSIONS + "' --store '" + (dir_ / "s.db").string() +
                                "' --csv '" + csv().string() + "' --variant sorted --log '" +
                                lifelong_mapping::testing_data::SenaRawlogPath() + "' --config '" + source +
                                "/config/slam.yaml' --local-maps-config '" + source + "/config/local_maps.yaml' " +
                                extra + " > /dev/null 2>> '" + (dir_ / "stderr.txt").string() + "'";
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  fs::path csv() const { return dir_ / "s.csv"; }
  std::vector<std::string> Lines() const {
    std::ifstream in(csv());
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  }

  fs::path dir_;
};

TEST_F(LifelongMissions, ResumesWhereItStoppedAndRefusesAnotherPlan) {
  // Seed 3, dropout 0.5: missions 1-3 of this plan are not all alike, so a wrong plan shows.
  const std::string plan = "--seed 3 --dropout 0.5 ";
  ASSERT_EQ(Run(plan + "--missions 2"), 0);
  const std::vector<std::string> two = Lines();
  ASSERT_EQ(two.size(), 3u);  // header + 2 missions

  ASSERT_EQ(Run(plan + "--missions 3 --resume"), 0);
  const std::vector<std::string> three = Lines();
  ASSERT_EQ(three.size(), 4u);
  EXPECT_EQ(std::vector<std::string>(three.begin(), three.begin() + 3), two) << "the done missions were rewritten";
  EXPECT_EQ(three[3].rfind("3,", 0), 0u);

  // Another plan (other dropout draws), a CSV that lost a row or one whose last row was cut short:
  // each refused with its reason, the CSV and the store left byte for byte as they were.
  const auto bytes = [](const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string store = bytes(dir_ / "s.db");
  ASSERT_FALSE(store.empty());
  const auto refused = [&](const std::string& arguments, const std::string& reason) {
    fs::remove(dir_ / "stderr.txt");
    const std::vector<std::string> csv_before = Lines();
    EXPECT_NE(Run(arguments), 0) << arguments;
    const std::string errors = bytes(dir_ / "stderr.txt");
    EXPECT_NE(errors.find(reason), std::string::npos) << "stderr: " << errors;
    EXPECT_EQ(Lines(), csv_before);
    EXPECT_TRUE(bytes(dir_ / "s.db") == store) << "the store was written";
  };
  refused("--seed 3 --dropout 1.0 --missions 4 --resume", "another dropout draw");
  const auto write_csv = [&](const std::vector<std::string>& lines) {
    std::ofstream out(csv(), std::ios::trunc);
    for (const std::string& line : lines) out << line << "\n";
  };
  write_csv({three[0], three[1], three[2]});
  refused(plan + "--missions 4 --resume", "the store holds 3 sessions, the CSV 2 missions");
  std::string cut = three[3];
  for (int commas = 0, i = 0; i < static_cast<int>(cut.size()); ++i) {
    if (cut[static_cast<size_t>(i)] == ',' && ++commas == 4) {
      cut.resize(static_cast<size_t>(i));
      break;
    }
  }
  write_csv({three[0], three[1], three[2], cut});
  refused(plan + "--missions 4 --resume", "row 3 has 4 fields");
  // Cut inside its last field: as many fields, but no end of line (appending would join rows).
  {
    std::ofstream out(csv(), std::ios::trunc);
    out << three[0] << "\n" << three[1] << "\n" << three[2] << "\n" << three[3].substr(0, three[3].size() - 2);
  }
  refused(plan + "--missions 4 --resume", "row 3 does not end its line");
  // A new run (no --resume) on the store a run left, or --resume without its CSV: refused, not
  // built on (the first mission would relocalize against missions of another run).
  write_csv(three);
  refused(plan + "--missions 4", "already holds 3 session(s)");
  fs::remove(csv());
  refused(plan + "--missions 4 --resume", "already holds 3 session(s)");
}

// A kill between a mission's save (STORE.next) and its rename over the store: --resume renames
// it when the mission's row reached the CSV, and otherwise drops it and runs the mission again.
// Both states are made by hand from a real run (a kill cannot be timed to land between them).
TEST_F(LifelongMissions, AResumeSettlesAMissionSavedButNotRenamed) {
  const std::string plan = "--seed 3 --dropout 0.5 ";
  ASSERT_EQ(Run(plan + "--missions 2"), 0);
  const fs::path store = dir_ / "s.db", next = dir_ / "s.db.next", two = dir_ / "two.db";
  fs::copy_file(store, two);
  ASSERT_EQ(Run(plan + "--missions 3 --resume"), 0);
  ASSERT_FALSE(fs::exists(next)) << "the mission's store was not renamed over the store";
  const std::vector<std::string> three = Lines();
  ASSERT_EQ(three.size(), 4u);
  const auto sessions = [](const fs::path& path) {
    return lifelong_mapping::store::LoadStore(path.string(), {}).sessions.size();
  };
  ASSERT_EQ(sessions(store), 3u);
  // Row written, rename not done.
  fs::rename(store, next);
  fs::copy_file(two, store);
  ASSERT_EQ(Run(plan + "--missions 3 --resume"), 0);
  EXPECT_FALSE(fs::exists(next));
  EXPECT_EQ(sessions(store), 3u);
  EXPECT_EQ(Lines(), three) << "a row was added or rewritten";
  // Row not written, rename not done: mission 3 runs again.
  fs::rename(store, next);
  fs::copy_file(two, store);
  {
    std::ofstream out(csv(), std::ios::trunc);
    for (size_t i = 0; i < 3; ++i) out << three[i] << "\n";
  }
  ASSERT_EQ(Run(plan + "--missions 3 --resume"), 0);
  EXPECT_FALSE(fs::exists(next));
  EXPECT_EQ(sessions(store), 3u);
  const std::vector<std::string> again = Lines();
  ASSERT_EQ(again.size(), 4u);
  // The same mission on the same store: the same log, dropout, keyframes, graph and local maps
  // (mission,log,relocalization,connected,keyframes,graph_nodes,local_maps,created: the fields
  // before the timings).
  const auto head = [](const std::string& line) {
    size_t end = 0;
    for (int field = 0; field < 8 && end != std::string::npos; ++field) end = line.find(',', end + 1);
    return line.substr(0, end);
  };
  const std::string before = head(three[3]);
  EXPECT_EQ(head(again[3]), before);
  EXPECT_EQ(std::count(before.begin(), before.end(), ','), 7) << three[3];
  // Killed before its save committed: an empty STORE.next is dropped, the store and CSV stay.
  std::ofstream(next).close();
  ASSERT_EQ(Run(plan + "--missions 3 --resume"), 0);
  EXPECT_FALSE(fs::exists(next));
  EXPECT_EQ(sessions(store), 3u);
  EXPECT_EQ(Lines(), again);
}

// A --csv or --store that names one of the logs, or each other, is refused before anything is
// written (the CSV was opened, and truncated, first). The log is a copy in the test's folder.
TEST_F(LifelongMissions, RefusesToWriteOverItsOwnInputs) {
  const fs::path log = dir_ / "sena.rawlog";
  fs::copy_file(lifelong_mapping::testing_data::SenaRawlogPath(), log);
  const auto size = fs::file_size(log);
  const auto run = [&](const std::string& store, const std::string& csv, const fs::path& other_log = {}) {
    const std::string command = std::string("'") + LM_LIFELONG_MISSIONS + "' --store '" + store + "' --csv '" + csv +
                                "' --missions 1 --log '" + log.string() + "'" +
                                (other_log.empty() ? "" : " --log '" + other_log.string() + "'") + " > /dev/null 2> '" +
                                (dir_ / "stderr.txt").string() + "'";
    const int status = std::system(command.c_str());
    std::ifstream in(dir_ / "stderr.txt");
    return std::make_pair(WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                          std::string(std::istreambuf_iterator<char>(in), {}));
  };
  // The log under another spelling of its path.
  const std::string same_log = (dir_ / "." / "sena.rawlog").string();
  auto [code, errors] = run((dir_ / "s.db").string(), same_log);
  EXPECT_EQ(code, 1);
  EXPECT_NE(errors.find("is the log"), std::string::npos) << errors;
  std::tie(code, errors) = run(same_log, (dir_ / "s.csv").string());
  EXPECT_EQ(code, 1);
  EXPECT_NE(errors.find("is the log"), std::string::npos) << errors;
  EXPECT_EQ(fs::file_size(log), size) << "the log was written to";
  std::tie(code, errors) = run((dir_ / "x.db").string(), (dir_ / "sub" / ".." / "x.db").string());
  EXPECT_EQ(code, 1);
  EXPECT_NE(errors.find("name one file"), std::string::npos) << errors;
  std::tie(code, errors) = run((dir_ / "no_such_folder" / "s.db").string(), (dir_ / "s.csv").string());
  EXPECT_EQ(code, 1);
  EXPECT_NE(errors.find("does not exist"), std::string::npos) << errors;
  // A second log no reader takes: refused before mission 1, not when its turn comes.
  const fs::path unknown = dir_ / "sena.xyz";
  fs::copy_file(log, unknown);
  std::tie(code, errors) = run((dir_ / "s.db").string(), (dir_ / "s.csv").string(), unknown);
  EXPECT_EQ(code, 1);
  EXPECT_NE(errors.find("unknown kind of log"), std::string::npos) << errors;
  EXPECT_FALSE(fs::exists(dir_ / "s.csv")) << "a CSV was started for a run that cannot be";
  EXPECT_FALSE(fs::exists(dir_ / "s.db"));
}

}  // namespace

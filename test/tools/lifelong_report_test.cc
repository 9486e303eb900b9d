// lifelong_report on hand-made CSVs with known figures: the line per variant (maps at
// mission 10 and last, the largest occupied / free deviation from the unpruned run), and the
// per-log memory lines that compare a log's relocalized missions with each other.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "../core/temp_dir.h"

namespace {

namespace fs = std::filesystem;

// The key=value tokens of the first stdout line starting with `prefix` and holding `has`.
std::map<std::string, std::string> Line(const std::string& out, const std::string& prefix, const std::string& has) {
  std::stringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(prefix + " ", 0) != 0 || line.find(has) == std::string::npos) continue;
    std::map<std::string, std::string> fields;
    std::stringstream tokens(line.substr(prefix.size()));
    for (std::string t; tokens >> t;) {
      const size_t eq = t.find('=');
      if (eq != std::string::npos) fields[t.substr(0, eq)] = t.substr(eq + 1);
    }
    return fields;
  }
  ADD_FAILURE() << "no line " << prefix << " with " << has << " in:\n" << out;
  return {};
}

TEST(LifelongReport, ReportsTheMeasuredFiguresOfEveryVariant) {
  const fs::path dir = lifelong_mapping::testing_files::TempSubdir("report");
  // 12 missions alternating two logs; mission 5 (log b) is a dropout. `maps(m)`, `occupied(m)`
  // and `rss(m)` per variant.
  auto write = [&](const std::string& variant, auto maps, auto occupied, auto rss) {
    std::ofstream csv(dir / (variant + ".csv"));
    csv << "mission,log,relocalization,connected,keyframes,graph_nodes,local_maps,created,pruned,occupied,free,"
           "render_ms,store_mb,rss_mb,prune_s,mission_s,stored_nodes,stored_edges\n";
    for (int m = 1; m <= 12; ++m) {
      const bool dropout = m == 5;
      csv << m << "," << (m % 2 ? "b" : "a") << "," << (dropout ? 0 : 1) << "," << (dropout ? 0 : 1) << ",100,200,"
          << maps(m) << ",0,0," << occupied(m) << ",50000,10.0,1.5," << rss(m) << "," << 0.01 * m << ",3.0,100,120\n";
    }
  };
  write("none", [](int m) { return 10 * m; }, [](int) { return 1000; }, [](int m) { return 300 + 10 * m; });
  write("naive", [](int m) { return 20 + m; }, [](int m) { return m == 7 ? 970 : 1000; }, [](int) { return 300; });
  write("sorted", [](int m) { return 15 + (m > 8 ? 3 : 0); }, [](int m) { return m == 3 ? 1010 : 1000; },
        [](int m) { return m == 5 ? 250 : 300 + m; });
  const std::string command = std::string("'") + LM_LIFELONG_REPORT + "' --none '" + (dir / "none.csv").string() +
                              "' --naive '" + (dir / "naive.csv").string() + "' --sorted '" +
                              (dir / "sorted.csv").string() + "' --out '" + (dir / "out").string() + "'";
  FILE* pipe = ::popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buffer[4096];
  for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  ASSERT_EQ(::pclose(pipe), 0) << out;

  // Each line's expected fields: (line prefix, what identifies the line, {key, value}...).
  const std::vector<std::tuple<std::string, std::string, std::map<std::string, std::string>>> expected = {
      {"lifelong", "variant=none", {{"maps_m10", "100"}, {"maps_last", "120"}, {"occ_dev_max_pct", "0.00"}}},
      {"lifelong", "variant=naive", {{"maps_m10", "30"}, {"occ_dev_max_pct", "3.00"}}},
      {"lifelong", "variant=sorted",
       {{"maps_m10", "18"}, {"maps_last", "18"}, {"occ_dev_max_pct", "1.00"}, {"free_dev_max_pct", "0.00"},
        {"prune_s_max", "0.120"}}},
      // Log a from mission 10: missions 10 and 12, both relocalized (rss 310, 312).
      {"lifelong_log_relocalized", "variant=sorted log=a ",
       {{"missions", "2"}, {"rss_mb_first", "310"}, {"rss_mb_max", "312"}, {"rss_growth_pct", "0.6"}}},
      // The unpruned run's log a: 400 at mission 10, 420 at 12.
      {"lifelong_log_relocalized", "variant=none log=a ", {{"rss_growth_pct", "5.0"}}},
  };
  for (const auto& [prefix, has, fields] : expected) {
    auto line = Line(out, prefix, has);
    for (const auto& [key, value] : fields) EXPECT_EQ(line[key], value) << prefix << " " << has << ": " << key;
  }
  EXPECT_TRUE(fs::exists(dir / "out" / "local_maps.png"));
  EXPECT_TRUE(fs::exists(dir / "out" / "occupied.png"));

  // A CSV without a column the report reads is refused, naming the file and the column.
  {
    std::ofstream csv(dir / "short.csv");
    csv << "mission,log,local_maps,occupied,free,render_ms,store_mb,prune_s,mission_s\n1,a,5,100,1000,10.0,1.5,0.01,3.0\n";
  }
  const std::string refused = std::string("'") + LM_LIFELONG_REPORT + "' --none '" + (dir / "short.csv").string() +
                              "' --out '" + (dir / "out2").string() + "' 2>&1";
  pipe = ::popen(refused.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  out.clear();
  for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  EXPECT_NE(::pclose(pipe), 0) << out;
  EXPECT_NE(out.find("short.csv: no column 'rss_mb'"), std::string::npos) << out;

  // A misspelt name in --local-maps-config is refused as lifelong_missions refuses it (the sweep
  // would otherwise run under another combination than the missions).
  std::ofstream(dir / "misspelt.yaml") << "newest_evidnce: true\n";
  pipe = ::popen((command + " --local-maps-config '" + (dir / "misspelt.yaml").string() + "' 2>&1").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  out.clear();
  for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  EXPECT_NE(::pclose(pipe), 0) << out;
  EXPECT_NE(out.find("unknown parameter 'newest_evidnce'"), std::string::npos) << out;

  // Variants of other missions (here a sorted run of 11 missions against 12) are refused: the
  // deviations would compare unrelated missions.
  write("sorted", [](int) { return 15; }, [](int) { return 1000; }, [](int) { return 300; });
  {
    std::ifstream in(dir / "sorted.csv");
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    std::ofstream cut(dir / "sorted.csv", std::ios::trunc);
    for (size_t i = 0; i + 1 < lines.size(); ++i) cut << lines[i] << "\n";
  }
  pipe = ::popen((command + " 2>&1").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  out.clear();
  for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  EXPECT_NE(::pclose(pipe), 0) << out;
  EXPECT_NE(out.find("holds other missions than"), std::string::npos) << out;
  fs::remove_all(dir);
}

}  // namespace

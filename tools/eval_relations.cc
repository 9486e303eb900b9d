// eval_relations --trajectory FILE --relations FILE --name NAME [--data-seconds X --wall-seconds X]
// Scores a trajectory ("stamp x y theta" per line) against the ground-truth relations of the
// Freiburg SLAM benchmark (Kümmerle et al. 2009) and prints one line:
//   dataset=NAME trans_mean_m=X trans_std_m=X rot_mean_deg=X rot_std_deg=X relations=N data_s=X wall_s=X
// Errors go to stderr with exit status 2.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>

#include "lifelong_mapping/evaluation/relations_metric.h"
#include "lifelong_mapping/io/relations.h"
#include "tool_arguments.h"

namespace {

int Usage(const char* why) {
  std::fprintf(stderr, "eval_relations: %s\nusage: eval_relations --trajectory FILE --relations FILE --name NAME "
                       "[--data-seconds X --wall-seconds X]\n", why);
  return 2;
}

bool ParseValue(const std::string& option, const char* text, double* value) {
  try {
    *value = lifelong_mapping::tools::ParseNumber(option, text);
    return true;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace lifelong_mapping;
  if (tools::HelpRequested(argc, argv)) {
    std::printf("eval_relations: scores a trajectory (\"stamp x y theta\" per line) against ground-truth relations\n"
                "(Kuemmerle et al. 2009) and prints one line: dataset=NAME trans_mean_m=X trans_std_m=X rot_mean_deg=X\n"
                "rot_std_deg=X relations=N data_s=X wall_s=X\n"
                "usage: eval_relations --trajectory FILE --relations FILE --name NAME [--data-seconds X --wall-seconds X]\n"
                "                      [--min-matched-pct P]\n"
                "Fewer than P %% (default 95) of the relations matched to the trajectory's stamps: the line is still\n"
                "printed, but the exit status is 3 (a run that lost part of its poses is not scored as if whole).\n");
    return 0;
  }
  std::string trajectory_path, relations_path, name;
  double data_seconds = 0.0, wall_seconds = 0.0, min_matched_pct = 95.0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const std::string problem = tools::OptionProblem(
        arg, {"--trajectory", "--relations", "--name", "--data-seconds", "--wall-seconds", "--min-matched-pct"}, i + 1 < argc);
    if (!problem.empty()) return Usage(problem.c_str());
    const char* value = argv[++i];
    if (arg == "--trajectory") {
      trajectory_path = value;
    } else if (arg == "--relations") {
      relations_path = value;
    } else if (arg == "--name") {
      name = value;
    } else if (arg == "--data-seconds") {
      if (!ParseValue(arg, value, &data_seconds)) return Usage("--data-seconds needs a number");
    } else if (arg == "--wall-seconds") {
      if (!ParseValue(arg, value, &wall_seconds)) return Usage("--wall-seconds needs a number");
    } else if (arg == "--min-matched-pct") {
      if (!ParseValue(arg, value, &min_matched_pct) || min_matched_pct < 0.0 || min_matched_pct > 100.0) {
        return Usage("--min-matched-pct needs a number in [0, 100]");
      }
    } else {
      return Usage(("unknown argument " + arg).c_str());
    }
  }
  if (trajectory_path.empty() || relations_path.empty() || name.empty()) {
    return Usage("--trajectory, --relations and --name are required");
  }
  try {
    const evaluation::Trajectory trajectory = evaluation::ReadTrajectory(trajectory_path);
    const std::vector<io::Relation> relations = io::ReadRelations(relations_path);
    if (relations.empty()) {
      std::fprintf(stderr, "eval_relations: %s holds no relation\n", relations_path.c_str());
      return 2;
    }
    const evaluation::RelationsMetric m = evaluation::EvaluateRelations(trajectory, relations);
    if (m.relations_missing > 0) {
      std::fprintf(stderr, "eval_relations: %zu of %zu relations have a stamp not in the trajectory (left out)\n",
                   m.relations_missing, relations.size());
    }
    if (m.relations_used == 0) {
      std::fprintf(stderr, "eval_relations: no relation matches the trajectory's stamps\n");
      return 2;
    }
    if (!std::isfinite(m.trans_mean) || !std::isfinite(m.trans_std) || !std::isfinite(m.rot_mean_deg) ||
        !std::isfinite(m.rot_std_deg)) {
      std::fprintf(stderr, "eval_relations: the errors are not finite (poses in %s too far out to compose?)\n",
                   trajectory_path.c_str());
      return 2;
    }
    std::printf("dataset=%s trans_mean_m=%.4f trans_std_m=%.4f rot_mean_deg=%.3f rot_std_deg=%.3f relations=%zu "
                "data_s=%.1f wall_s=%.1f\n",
                name.c_str(), m.trans_mean, m.trans_std, m.rot_mean_deg, m.rot_std_deg, m.relations_used,
                data_seconds, wall_seconds);
    const double matched_pct = 100.0 * static_cast<double>(m.relations_used) / static_cast<double>(relations.size());
    if (matched_pct < min_matched_pct) {
      std::fprintf(stderr, "eval_relations: only %.1f %% of the relations matched (--min-matched-pct %.1f)\n", matched_pct,
                   min_matched_pct);
      return 3;
    }
  } catch (const std::exception& error) {
    std::fprintf(stderr, "eval_relations: %s\n", error.what());
    return 2;
  }
  return 0;
}

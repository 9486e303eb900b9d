#include "lifelong_mapping/evaluation/relations_metric.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "lifelong_mapping/io/parse_error.h"

namespace lifelong_mapping {
namespace evaluation {
namespace {

struct MeanStd {
  double mean = 0.0;
  double std = 0.0;
};

MeanStd Statistics(const std::vector<double>& values) {
  MeanStd s;
  if (values.empty()) return s;
  double sum = 0.0;
  for (double v : values) sum += v;
  s.mean = sum / values.size();
  double sq = 0.0;
  for (double v : values) sq += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(sq / values.size());
  return s;
}

}  // namespace

StampIndex::StampIndex(const Trajectory& trajectory, double tolerance) : tolerance_(tolerance) {
  sorted_.reserve(trajectory.size());
  for (size_t i = 0; i < trajectory.size(); ++i) sorted_.emplace_back(trajectory[i].stamp, i);
  std::sort(sorted_.begin(), sorted_.end());  // ties: lower trajectory index first
}

long StampIndex::Find(double stamp) const {
  if (sorted_.empty() || !std::isfinite(stamp)) return -1;
  auto it = std::lower_bound(sorted_.begin(), sorted_.end(), std::make_pair(stamp, size_t{0}));
  long best = -1;
  double best_diff = tolerance_;
  if (it != sorted_.end() && std::abs(it->first - stamp) <= best_diff) {
    best = static_cast<long>(it->second);
    best_diff = std::abs(it->first - stamp);
  }
  if (it != sorted_.begin()) {
    // The first entry of the run of equal stamps just below `stamp`.
    auto prev = std::prev(it);
    const double value = prev->first;
    prev = std::lower_bound(sorted_.begin(), it, std::make_pair(value, size_t{0}));
    if (std::abs(value - stamp) < best_diff || (best < 0 && std::abs(value - stamp) <= tolerance_)) {
      best = static_cast<long>(prev->second);
    }
  }
  return best;
}

RelationsMetric EvaluateRelations(const Trajectory& trajectory, const std::vector<io::Relation>& relations,
                                  const RelationsMetricOptions& options) {
  const StampIndex index(trajectory, options.stamp_tolerance);
  std::vector<double> trans, rot, trans_sq, rot_sq;
  RelationsMetric metric;
  for (const io::Relation& relation : relations) {
    const long a = index.Find(relation.t1);
    const long b = index.Find(relation.t2);
    if (a < 0 || b < 0) {
      ++metric.relations_missing;
      continue;
    }
    const geometry::Pose2 estimated = geometry::Between(trajectory[a].pose, trajectory[b].pose);
    const double dt = (estimated.translation() - relation.relative.translation()).norm();
    const double dr = std::abs(geometry::NormalizeAngle(estimated.theta - relation.relative.theta)) * 180.0 / M_PI;
    trans.push_back(dt);
    rot.push_back(dr);
    trans_sq.push_back(dt * dt);
    rot_sq.push_back(dr * dr);
  }
  metric.relations_used = trans.size();
  const MeanStd t = Statistics(trans), r = Statistics(rot), t2 = Statistics(trans_sq), r2 = Statistics(rot_sq);
  metric.trans_mean = t.mean;
  metric.trans_std = t.std;
  metric.rot_mean_deg = r.mean;
  metric.rot_std_deg = r.std;
  metric.trans_sq_mean = t2.mean;
  metric.trans_sq_std = t2.std;
  metric.rot_sq_mean_deg2 = r2.mean;
  metric.rot_sq_std_deg2 = r2.std;
  return metric;
}

void WriteTrajectory(const std::string& path, const Trajectory& trajectory) {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (out == nullptr) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  std::fprintf(out, "# stamp x y theta\n");
  for (const StampedPose& p : trajectory) {
    std::fprintf(out, "%.6f %.9g %.9g %.9g\n", p.stamp, p.pose.x, p.pose.y, p.pose.theta);
  }
  const bool failed = std::ferror(out) != 0;
  if (std::fclose(out) != 0 || failed) throw std::runtime_error(path + ": write failed");
}

Trajectory ReadTrajectory(const std::string& path) {
  io::RequireNotDirectory(path);
  std::ifstream in(path);
  if (!in) throw io::ParseError(path, 0, std::string("cannot open: ") + std::strerror(errno));
  Trajectory trajectory;
  std::string line;
  size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    const auto fields = io::SplitFields(line);
    if (fields.empty() || fields[0].front() == '#') continue;
    if (fields.size() != 4) {
      throw io::ParseError(path, n, "trajectory: expected 4 fields (stamp x y theta), got " +
                                        std::to_string(fields.size()));
    }
    StampedPose p;
    p.stamp = io::ParseDouble(fields[0], path, n, "trajectory: stamp");
    p.pose = geometry::Pose2(io::ParseDouble(fields[1], path, n, "trajectory: x"),
                             io::ParseDouble(fields[2], path, n, "trajectory: y"),
                             io::ParseDouble(fields[3], path, n, "trajectory: theta"));
    trajectory.push_back(p);
  }
  return trajectory;
}

}  // namespace evaluation
}  // namespace lifelong_mapping

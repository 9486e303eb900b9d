// Relations reader, the Kümmerle et al. 2009 metric (exact errors on a synthetic trajectory, stamp
// matching) and trajectory text I/O; on real data, the raw Intel odometry against intel.relations.
#include <gtest/gtest.h>

#include "test_data.h"
#include "temp_dir.h"
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "lifelong_mapping/evaluation/relations_metric.h"
#include "lifelong_mapping/io/carmen_log.h"
#include "lifelong_mapping/io/relations.h"

namespace lifelong_mapping {
namespace evaluation {
namespace {

using geometry::Pose2;

using testing_data::DatasetPath;

std::string TempPath(const std::string& name) {
  return testing_files::TempFile("relations_" + name);
}

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(Relations, ReadsLinesSkippingCommentsAndBlanks) {
  const std::string path = TempPath("a.relations");
  WriteText(path,
            "# t1 t2 x y z roll pitch yaw\n"
            "976052905.167303 976052911.885496 -0.056990 -0.128430 0.000000 0.000000 0.000000 -1.682210\n"
            "\n"
            "  10.5 11.25 1 2 0 0 0 0.5  \r\n");
  const auto relations = io::ReadRelations(path);
  ASSERT_EQ(relations.size(), 2u);
  EXPECT_DOUBLE_EQ(relations[0].t1, 976052905.167303);
  EXPECT_DOUBLE_EQ(relations[0].t2, 976052911.885496);
  EXPECT_DOUBLE_EQ(relations[0].relative.x, -0.056990);
  EXPECT_DOUBLE_EQ(relations[0].relative.y, -0.128430);
  EXPECT_DOUBLE_EQ(relations[0].relative.theta, -1.682210);
  EXPECT_DOUBLE_EQ(relations[1].t1, 10.5);
  EXPECT_DOUBLE_EQ(relations[1].relative.theta, 0.5);
  std::remove(path.c_str());
}

TEST(Relations, MalformedLinesNameTheLine) {
  const std::string path = TempPath("bad.relations");
  for (const char* bad : {"10 11 1 2 0 0 0", "10 11 1 2 0 0 0 0.5 9", "10 11 1 y 0 0 0 0.5", "10 nan 1 2 0 0 0 0.5",
                          "10 11 1 2 0 0 0 0.5x", "10"}) {
    WriteText(path, std::string("# header\n1 2 0 0 0 0 0 0\n") + bad + "\n");
    try {
      io::ReadRelations(path);
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const io::ParseError& error) {
      EXPECT_EQ(error.line(), 3u) << bad;
      EXPECT_NE(std::string(error.what()).find(path + ":3: relation"), std::string::npos) << error.what();
    }
  }
  EXPECT_THROW(io::ReadRelations(TempPath("missing.relations")), io::ParseError);
  std::remove(path.c_str());
  // A directory opens as a stream that reads nothing: each reader says what it is instead of
  // "no relation" or "no scans".
  const std::string dir = testing_files::ProgramTempDir().path().string();
  const auto refused = [&](const auto& read, const char* reader) {
    try {
      read();
      ADD_FAILURE() << reader << " read a directory";
    } catch (const io::ParseError& e) {
      EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << reader << ": " << e.what();
    }
  };
  refused([&] { io::ReadRelations(dir); }, "ReadRelations");
  refused([&] { io::ReadCarmenLog(dir); }, "ReadCarmenLog");
  refused([&] { evaluation::ReadTrajectory(dir); }, "ReadTrajectory");
}

TEST(RelationsMetric, SyntheticTrajectoryGivesTheExactErrors) {
  // Ground truth: a robot driving 1 m per step and turning 0.1 rad; stamps out of order.
  Trajectory truth;
  Pose2 pose;
  const double stamps[] = {5.0, 1.0, 2.0, 3.0, 4.0};
  for (double stamp : stamps) truth.push_back({stamp, Pose2()});
  for (int k = 1; k <= 5; ++k) {
    truth[k % 5].pose = pose;  // stamp k -> pose after k-1 steps
    pose = geometry::Compose(pose, Pose2(1.0, 0.0, 0.1));
  }
  auto at = [&](double stamp) {
    for (const StampedPose& p : truth) if (p.stamp == stamp) return p.pose;
    return Pose2();
  };
  std::vector<io::Relation> relations;
  for (auto [a, b] : {std::pair<double, double>{1, 2}, {2, 4}, {1, 5}, {3, 4}}) {
    relations.push_back({a, b, geometry::Between(at(a), at(b))});
  }
  relations.push_back({1.0, 99.0, Pose2()});  // not in the trajectory

  RelationsMetric exact = EvaluateRelations(truth, relations);
  EXPECT_EQ(exact.relations_used, 4u);
  EXPECT_EQ(exact.relations_missing, 1u);
  EXPECT_NEAR(exact.trans_mean, 0.0, 1e-12);
  EXPECT_NEAR(exact.rot_mean_deg, 0.0, 1e-9);

  // Perturb the relations by known amounts: translations by (0.3, 0.4) = 0.5 m and (0, -2) = 2 m,
  // rotations by +2 and -4 degrees (the error is |Δθ| whatever the translation part does).
  std::vector<io::Relation> perturbed(relations.begin(), relations.begin() + 4);
  const double d2r = M_PI / 180.0;
  perturbed[0].relative = Pose2(perturbed[0].relative.x + 0.3, perturbed[0].relative.y + 0.4, perturbed[0].relative.theta);
  perturbed[1].relative = Pose2(perturbed[1].relative.x, perturbed[1].relative.y - 2.0, perturbed[1].relative.theta);
  perturbed[2].relative = Pose2(perturbed[2].relative.x, perturbed[2].relative.y, perturbed[2].relative.theta + 2 * d2r);
  perturbed[3].relative = Pose2(perturbed[3].relative.x, perturbed[3].relative.y, perturbed[3].relative.theta - 4 * d2r);
  const RelationsMetric m = EvaluateRelations(truth, perturbed);
  EXPECT_EQ(m.relations_used, 4u);
  EXPECT_EQ(m.relations_missing, 0u);
  // Translational errors {0.5, 2, 0, 0}: mean 0.625, population std sqrt(mean(e²) − 0.625²).
  EXPECT_NEAR(m.trans_mean, 0.625, 1e-9);
  EXPECT_NEAR(m.trans_std, std::sqrt((0.25 + 4.0) / 4 - 0.625 * 0.625), 1e-9);
  EXPECT_NEAR(m.trans_sq_mean, (0.25 + 4.0) / 4, 1e-9);
  EXPECT_NEAR(m.trans_sq_std, std::sqrt((0.0625 + 16.0) / 4 - std::pow(4.25 / 4, 2)), 1e-9);
  // Rotational errors {0, 0, 2, 4} degrees.
  EXPECT_NEAR(m.rot_mean_deg, 1.5, 1e-9);
  EXPECT_NEAR(m.rot_std_deg, std::sqrt((4.0 + 16.0) / 4 - 2.25), 1e-9);
  EXPECT_NEAR(m.rot_sq_mean_deg2, 5.0, 1e-8);
  EXPECT_NEAR(m.rot_sq_std_deg2, std::sqrt((16.0 + 256.0) / 4 - 25.0), 1e-7);
}

TEST(RelationsMetric, RotationalErrorWrapsAroundPi) {
  Trajectory t = {{1.0, Pose2(0, 0, 0)}, {2.0, Pose2(0, 0, M_PI - 0.01)}};
  const RelationsMetric m = EvaluateRelations(t, {{1.0, 2.0, Pose2(0, 0, -M_PI + 0.01)}});
  EXPECT_NEAR(m.rot_mean_deg, 0.02 * 180 / M_PI, 1e-9);
}

TEST(RelationsMetric, StampsMatchTheNearestWithinOneMillisecond) {
  const Trajectory t = {{10.0004, Pose2(1, 0, 0)}, {9.0, Pose2(2, 0, 0)}, {10.0011, Pose2(3, 0, 0)},
                        {9.0, Pose2(4, 0, 0)}, {20.0, Pose2(5, 0, 0)}};
  const StampIndex index(t, 1e-3);
  EXPECT_EQ(index.Find(10.0), 0);
  EXPECT_EQ(index.Find(10.0009), 2);   // nearer to 10.0011 than to 10.0004
  EXPECT_EQ(index.Find(10.0007), 0);   // nearer to 10.0004
  EXPECT_EQ(index.Find(9.0), 1);       // repeated stamp: the first in trajectory order
  EXPECT_EQ(index.Find(9.0005), 1);
  EXPECT_EQ(index.Find(8.9995), 1);
  EXPECT_EQ(index.Find(8.998), -1);
  EXPECT_EQ(index.Find(10.003), -1);
  EXPECT_EQ(index.Find(20.0), 4);
  EXPECT_EQ(index.Find(21.0), -1);
  EXPECT_EQ(index.Find(NAN), -1);
  EXPECT_EQ(StampIndex({}, 1e-3).Find(1.0), -1);
}

TEST(RelationsMetric, TrajectoryRoundTrips) {
  const std::string path = TempPath("traj.txt");
  const Trajectory t = {{976052857.337916, Pose2(1.23456789, -2.5, 0.1234567)}, {5.5, Pose2(0, 0, -3.0)}};
  WriteTrajectory(path, t);
  const Trajectory back = ReadTrajectory(path);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_NEAR(back[0].stamp, 976052857.337916, 1e-6);
  EXPECT_NEAR(back[0].pose.x, 1.23456789, 1e-8);
  EXPECT_NEAR(back[0].pose.y, -2.5, 1e-8);
  EXPECT_NEAR(back[0].pose.theta, 0.1234567, 1e-8);
  EXPECT_NEAR(back[1].stamp, 5.5, 1e-6);
  EXPECT_NEAR(back[1].pose.x, 0.0, 1e-8);
  EXPECT_NEAR(back[1].pose.y, 0.0, 1e-8);
  EXPECT_NEAR(back[1].pose.theta, -3.0, 1e-8);
  WriteText(path, "# comment\n1 2 3 4\n\n1 2 3\n");
  try {
    ReadTrajectory(path);
    ADD_FAILURE();
  } catch (const io::ParseError& error) {
    EXPECT_EQ(error.line(), 4u);
  }
  WriteText(path, "1 2 3 abc\n");
  EXPECT_THROW(ReadTrajectory(path), io::ParseError);
  std::remove(path.c_str());
}

TEST(RelationsMetric, RawIntelOdometryAgainstIntelRelations) {
  const std::string log_path = DatasetPath("intel-lab/intel.clf.bz2");
  const std::string relations_path = DatasetPath("intel-lab/intel.relations");
  LM_REQUIRE_FILE(log_path);
  LM_REQUIRE_FILE(relations_path);
  const io::CarmenLog log = io::ReadCarmenLog(log_path);
  Trajectory odometry;
  for (const sensor::LaserScan& scan : log.scans) odometry.push_back({scan.stamp, scan.odometry});
  const auto relations = io::ReadRelations(relations_path);
  ASSERT_EQ(relations.size(), 2984u);
  const RelationsMetric m = EvaluateRelations(odometry, relations);
  std::printf("intel raw odometry: %.4f +- %.4f m, %.3f +- %.3f deg, %zu relations\n", m.trans_mean, m.trans_std,
              m.rot_mean_deg, m.rot_std_deg, m.relations_used);
  EXPECT_EQ(m.relations_used, 2984u);
  EXPECT_EQ(m.relations_missing, 0u);
  // The figures issue 2 gives for raw odometry (measured outside this code), to their rounding;
  // a review's own script over the same files got 7.3702 / 14.3491 m, 39.166 / 53.791 deg.
  EXPECT_NEAR(m.trans_mean, 7.37, 0.005);
  EXPECT_NEAR(m.trans_std, 14.35, 0.005);
  EXPECT_NEAR(m.rot_mean_deg, 39.2, 0.05);
  EXPECT_NEAR(m.rot_std_deg, 53.8, 0.05);
}

}  // namespace
}  // namespace evaluation
}  // namespace lifelong_mapping

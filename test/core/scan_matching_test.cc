// Scan matchers: branch and bound finds the exhaustive optimum, real scans recover known offsets,
// the covariance reflects the geometry (a corridor is uncertain along its axis).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "lifelong_mapping/io/carmen_log.h"
#include "lifelong_mapping/io/relations.h"
#include "lifelong_mapping/scan_matching/branch_and_bound_matcher.h"
#include "lifelong_mapping/scan_matching/ceres_scan_matcher.h"
#include "lifelong_mapping/scan_matching/correlative_scan_matcher.h"
#include "lifelong_mapping/scan_matching/discrete_scan.h"
#include "lifelong_mapping/scan_matching/likelihood_field.h"
#include "test_data.h"
#ifdef LM_HAVE_MRPT
#include "lifelong_mapping/mrpt/rawlog_reader.h"
#endif

namespace lifelong_mapping {
namespace scan_matching {
namespace {

using geometry::Pose2;

std::vector<Eigen::Vector2d> Transform(const Pose2& t, const std::vector<Eigen::Vector2d>& points) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : points) out.push_back(t * p);
  return out;
}

// A room with a few boxes: a scan-like set of wall points.
std::vector<Eigen::Vector2d> SyntheticRoom() {
  std::vector<Eigen::Vector2d> points;
  for (double s = -4.0; s <= 4.0; s += 0.02) {
    points.emplace_back(s, -3.0);
    points.emplace_back(s, 3.0);
    if (s > -3.0 && s < 3.0) {
      points.emplace_back(-4.0, s);
      points.emplace_back(4.0, s);
    }
  }
  for (double s = 0.0; s <= 1.0; s += 0.02) {
    points.emplace_back(1.0 + s, 1.0);
    points.emplace_back(1.0, 1.0 + s);
    points.emplace_back(-2.0, -1.5 + s * 0.7);
  }
  return points;
}

TEST(ScanMatching, LikelihoodFieldHoldsExactDistances) {
  // Margin 0.525 puts the point (0, 0) on a cell centre.
  const LikelihoodField field({{0.0, 0.0}, {1.0, 0.0}}, 0.05, 0.05, 0.525);
  EXPECT_NEAR(field.At(0.001, 0.001), 1.0, 1e-6);
  EXPECT_NEAR(field.At(1.001, 0.001), 1.0, 1e-6);
  EXPECT_NEAR(field.At(0.051, 0.001), std::exp(-0.5), 1e-5);  // one cell = one σ
  EXPECT_NEAR(field.At(0.051, 0.051), std::exp(-1.0), 1e-5);
  EXPECT_EQ(field.At(0.5, 0.0), 0.0f);  // beyond 3σ
  EXPECT_EQ(field.At(100.0, 0.0), 0.0f);
  const int c = static_cast<int>(field.ColOf(0.05) + 0.5), r = static_cast<int>(field.RowOf(0.05) + 0.5);
  EXPECT_NEAR(field.distances().at<float>(r, c), 0.05 * std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(field.distances().at<float>(0, 0), field.max_distance(), 1e-6);
  // A point off the cell centres: the value is from its true position.
  const LikelihoodField off({{0.0, 0.0}, {0.513, 0.0}}, 0.05, 0.05, 0.525);
  EXPECT_NEAR(off.At(0.501, 0.001), std::exp(-0.013 * 0.013 / (2 * 0.05 * 0.05)), 1e-5);
}

// Every cell of the field against a direct computation: the least d² over the points whose 3σ
// stamp (a square of cells) covers it, its exp and its distance. Scattered points make rows whose
// covered columns grow left, right and across gaps (the field fills and reads only those spans).
TEST(ScanMatching, TheFieldHoldsTheLeastDistanceOfEveryCoveredCell) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(0.0, 3.0), uy(0.0, 2.0);
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 60; ++i) points.emplace_back(ux(rng), uy(rng));
  const double res = 0.05, sigma = 0.05;
  const LikelihoodField field(points, res, sigma, 0.3);
  const int radius = static_cast<int>(std::ceil(3.0 * sigma / res));  // as the field spells it: 4 here
  cv::Mat nearest(field.values().size(), CV_64F, cv::Scalar(std::numeric_limits<double>::infinity()));
  for (const auto& p : points) {
    const double pc = field.ColOf(p.x()), pr = field.RowOf(p.y());
    const int c0 = static_cast<int>(std::lround(pc)), r0 = static_cast<int>(std::lround(pr));
    for (int r = std::max(0, r0 - radius); r <= std::min(nearest.rows - 1, r0 + radius); ++r) {
      for (int c = std::max(0, c0 - radius); c <= std::min(nearest.cols - 1, c0 + radius); ++c) {
        const double dx = (c - pc) * res, dy = (r - pr) * res;
        nearest.at<double>(r, c) = std::min(nearest.at<double>(r, c), dx * dx + dy * dy);
      }
    }
  }
  int covered = 0, differing = 0;
  for (int r = 0; r < nearest.rows; ++r) {
    for (int c = 0; c < nearest.cols; ++c) {
      const double d2 = nearest.at<double>(r, c);
      float value = 0.0f, distance = static_cast<float>(field.max_distance());
      if (std::isfinite(d2)) {
        ++covered;
        value = std::exp(static_cast<float>(-d2 * (1.0 / (2.0 * sigma * sigma))));
        distance = static_cast<float>(std::min(std::sqrt(d2), field.max_distance()));
      }
      differing += field.values().at<float>(r, c) != value || field.distances().at<float>(r, c) != distance;
    }
  }
  EXPECT_GT(covered, 1000);
  EXPECT_EQ(differing, 0);
  // Made without distances: the same likelihoods, no distances, and the distance residuals refuse it.
  const LikelihoodField likelihoods_only(points, res, sigma, 0.3, false);
  EXPECT_TRUE(likelihoods_only.distances().empty());
  ASSERT_EQ(likelihoods_only.values().size(), field.values().size());
  EXPECT_EQ(cv::norm(likelihoods_only.values(), field.values(), cv::NORM_INF), 0.0);
  CeresScanMatcherOptions distance;
  distance.distance_residuals = true;
  EXPECT_THROW(CeresRefine(likelihoods_only, points, Pose2(), distance), std::invalid_argument);
  // Without distance residuals only the likelihoods count: the same refinement as the full field's.
  EXPECT_EQ(CeresRefine(likelihoods_only, points, Pose2(), CeresScanMatcherOptions()).pose.vector(),
            CeresRefine(field, points, Pose2(), CeresScanMatcherOptions()).pose.vector());
}

TEST(ScanMatching, BranchAndBoundFindsTheExhaustiveOptimum) {
  const std::vector<Eigen::Vector2d> room = SyntheticRoom();
  auto field = std::make_shared<LikelihoodField>(room, 0.05, 0.05, 1.0);
  const Pose2 truth(0.43, -0.27, 0.12);
  const std::vector<Eigen::Vector2d> scan = Transform(geometry::Inverse(truth), room);
  std::vector<Eigen::Vector2d> sparse;
  for (size_t i = 0; i < scan.size(); i += 7) sparse.push_back(scan[i]);
  const SearchWindow window{0.6, 0.2};
  const ScanMatchResult exhaustive = CorrelativeMatch(*field, sparse, Pose2(), window);
  BranchAndBoundMatcher matcher(field, 5);
  const ScanMatchResult bnb = matcher.Match(sparse, Pose2(), window, 0.1);
  ASSERT_TRUE(bnb.success);
  EXPECT_NEAR(bnb.score, exhaustive.score, 1e-9);
  EXPECT_LT((bnb.pose.translation() - truth.translation()).norm(), 0.06);
  EXPECT_LT(std::abs(bnb.pose.theta - truth.theta), 0.02);
  // Above the best achievable score there is no answer.
  EXPECT_FALSE(matcher.Match(sparse, Pose2(), window, exhaustive.score + 1e-6).success);
  // Ceres takes it below a cell: exactly with distance residuals, within 2 cm with the default
  // likelihood residuals (whose flat optimum lets the prior toward the guess pull).
  CeresScanMatcherOptions exact;
  exact.distance_residuals = true;
  const ScanMatchResult fine = CeresRefine(*field, sparse, bnb.pose, exact);
  EXPECT_LT((fine.pose.translation() - truth.translation()).norm(), 0.003);
  EXPECT_LT(std::abs(fine.pose.theta - truth.theta), 0.001);
  const ScanMatchResult near = CeresRefine(*field, sparse, bnb.pose, CeresScanMatcherOptions());
  EXPECT_LT((near.pose.translation() - truth.translation()).norm(), 0.02);
  EXPECT_LT(std::abs(near.pose.theta - truth.theta), 0.003);
}

// The coarse levels are 8-bit upper bounds: on any raster, the quantized score of a shift is at
// least the exact one and at most one step above it.
TEST(ScanMatching, QuantizedScoreBoundsTheExactScoreFromAbove) {
  std::mt19937 random(7);
  std::uniform_real_distribution<float> value(0.0f, 0.93f);
  cv::Mat raster(60, 80, CV_32F);
  for (int r = 0; r < raster.rows; ++r) {
    for (int c = 0; c < raster.cols; ++c) raster.at<float>(r, c) = (r * c) % 5 == 0 ? 0.0f : value(random);
  }
  raster.at<float>(10, 10) = 0.93f;  // the largest value
  double unit = 0.0;
  const cv::Mat quantized = QuantizeUpward(raster, 0.93, &unit);
  EXPECT_EQ(quantized.at<uint8_t>(10, 10), 255);
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 200; ++i) points.emplace_back(0.05 * (i % 37) + 0.3, 0.037 * (i % 23) + 0.2);
  const DiscreteScan scan = Discretize(points, Pose2(0.1, 0.2, 0.3), Eigen::Vector2d::Zero(), 0.05, raster.cols, 0);
  for (int dy = -12; dy <= 12; dy += 3) {
    for (int dx = -12; dx <= 12; dx += 3) {
      const double exact = ScoreShifted(raster, scan, dx, dy);
      const double bound = ScoreShiftedAboveQuantized(quantized, scan, dx, dy, -1.0, unit);
      EXPECT_GE(bound, exact) << dx << " " << dy;
      EXPECT_LE(bound, exact + unit * (1.0 + 1e-6)) << dx << " " << dy;
      // Given up below a floor it cannot reach, kept above one it can.
      EXPECT_LT(ScoreShiftedAboveQuantized(quantized, scan, dx, dy, bound + 0.05, unit), bound + 0.05);
      EXPECT_EQ(ScoreShiftedAboveQuantized(quantized, scan, dx, dy, bound - 0.05, unit), bound);
    }
  }
}

// With its coarse levels rounded up, branch and bound still finds the exhaustive optimum from
// many starting guesses, and a floor just below that optimum still finds it (a bound rounded
// below a leaf would cut it there).
TEST(ScanMatching, BranchAndBoundWithQuantizedLevelsFindsTheOptimumFromEveryGuess) {
  const std::vector<Eigen::Vector2d> room = SyntheticRoom();
  auto field = std::make_shared<LikelihoodField>(room, 0.05, 0.05, 1.0);
  const std::vector<Eigen::Vector2d> scan = Transform(geometry::Inverse(Pose2(0.2, -0.1, 0.05)), room);
  std::vector<Eigen::Vector2d> sparse;
  for (size_t i = 0; i < scan.size(); i += 5) sparse.push_back(scan[i]);
  const BranchAndBoundMatcher matcher(field, 6);
  const SearchWindow window{0.5, 0.1};
  std::mt19937 random(3);
  std::uniform_real_distribution<double> offset(-0.3, 0.3);
  for (int trial = 0; trial < 12; ++trial) {
    const Pose2 guess(offset(random), offset(random), 0.2 * offset(random));
    const ScanMatchResult exhaustive = CorrelativeMatch(*field, sparse, guess, window);
    const ScanMatchResult bnb = matcher.Match(sparse, guess, window, 0.1);
    ASSERT_TRUE(bnb.success) << trial;
    EXPECT_NEAR(bnb.score, exhaustive.score, 1e-9) << trial;
    const ScanMatchResult tight = matcher.Match(sparse, guess, window, exhaustive.score - 1e-7);
    ASSERT_TRUE(tight.success) << trial;
    EXPECT_NEAR(tight.score, exhaustive.score, 1e-9) << trial;
  }
}

// The rival search (a match's uniqueness test): in a corridor whose doors repeat every 2 m the
// best pose away from the true one is a door period along it and scores as well; in a room of
// distinct walls nothing 1 m away comes near the optimum.
TEST(ScanMatching, BranchAndBoundFindsTheRivalOfAMatchOnlyWhereTheMapRepeats) {
  std::vector<Eigen::Vector2d> corridor, corridor_scan;
  for (double x = -12.0; x <= 12.0; x += 0.02) {
    const double phase = std::fmod(x + 100.0, 2.0);
    if (phase > 0.8) corridor.emplace_back(x, -1.0);  // doors on one side only
    corridor.emplace_back(x, 1.0);
    if (std::abs(x) < 4.0) {
      if (phase > 0.8) corridor_scan.emplace_back(x, -1.0);
      corridor_scan.emplace_back(x, 1.0);
    }
  }
  const std::vector<Eigen::Vector2d> room = SyntheticRoom();
  const Pose2 truth(0.13, -0.07, 0.02);
  const SearchWindow window{3.0, 0.1};
  struct World {
    std::vector<Eigen::Vector2d> map, scan;
    bool repeats;
  };
  for (const World& world : {World{corridor, corridor_scan, true}, World{room, room, false}}) {
    const auto field = std::make_shared<LikelihoodField>(world.map, 0.05, 0.05, 0.5);
    const BranchAndBoundMatcher matcher(field, 6);
    const std::vector<Eigen::Vector2d> scan = Transform(geometry::Inverse(truth), world.scan);
    const ScanMatchResult best = matcher.Match(scan, Pose2(), window, 0.3);
    ASSERT_TRUE(best.success);
    // In the corridor any door period along it is as good as the truth.
    const double periods = world.repeats ? std::round((best.pose.x - truth.x) / 2.0) : 0.0;
    EXPECT_LT((best.pose.translation() - truth.translation() - Eigen::Vector2d(2.0 * periods, 0.0)).norm(), 0.05)
        << "repeats " << world.repeats;
    const ScanMatchResult rival = matcher.Match(scan, Pose2(), window, 0.95 * best.score, &best.pose, 1.0);
    EXPECT_EQ(rival.success, world.repeats);
    if (world.repeats && rival.success) {
      EXPECT_GT((rival.pose.translation() - best.pose.translation()).norm(), 1.0);
      const double shift = std::abs(rival.pose.x - best.pose.x);  // whole door periods along the corridor
      EXPECT_NEAR(shift, 2.0 * std::max(1.0, std::round(shift / 2.0)), 0.1);
      EXPECT_NEAR(rival.pose.y, best.pose.y, 0.1);
    }
    // Without the exclusion the same call returns the optimum itself.
    const ScanMatchResult again = matcher.Match(scan, Pose2(), window, 0.95 * best.score);
    ASSERT_TRUE(again.success);
    EXPECT_EQ(again.score, best.score);
  }
}

// The matchers skip the per-point bounds test for the chunks of a rotated scan that a shift keeps
// inside the field. Against a direct search that tests every point (AtCell): the same best score,
// bit for bit, at the same pose, on a field with a wide margin (no chunk across the border) and on
// one whose margin is narrower than the window (chunks across it, tested point by point).
TEST(ScanMatching, MatchersScoreLikeADirectSearchInsideAndAtTheEdgeOfTheField) {
  const std::vector<Eigen::Vector2d> room = SyntheticRoom();
  const Pose2 truth(0.43, -0.27, 0.12);
  const std::vector<Eigen::Vector2d> scan = Transform(geometry::Inverse(truth), room);
  std::vector<Eigen::Vector2d> sparse;
  for (size_t i = 0; i < scan.size(); i += 5) sparse.push_back(scan[i]);
  const SearchWindow window{0.6, 0.15};
  for (const double margin : {3.0, 0.2}) {
    auto field = std::make_shared<LikelihoodField>(room, 0.05, 0.05, margin);
    double max_range = 0.0;
    for (const auto& p : sparse) max_range = std::max(max_range, p.norm());
    const double res = field->resolution(), step = AngularStep(res, max_range);
    const int n_angles = static_cast<int>(std::ceil(window.angular / step));
    const int n_lin = static_cast<int>(std::ceil(window.linear / res));
    double best = -1.0;
    Pose2 best_pose;
    for (int a = -n_angles; a <= n_angles; ++a) {
      const double theta = a * step, c = std::cos(theta), s = std::sin(theta);
      std::vector<Eigen::Vector2i> cells;
      for (const auto& p : sparse) {
        cells.emplace_back(static_cast<int>(std::floor((c * p.x() - s * p.y() - field->origin().x()) / res)),
                           static_cast<int>(std::floor((s * p.x() + c * p.y() - field->origin().y()) / res)));
      }
      for (int dy = -n_lin; dy <= n_lin; ++dy) {
        for (int dx = -n_lin; dx <= n_lin; ++dx) {
          double sum = 0.0;
          for (const auto& cell : cells) sum += field->AtCell(cell.x() + dx, cell.y() + dy);
          const double score = sum / static_cast<double>(sparse.size());
          if (score > best) best = score, best_pose = Pose2(dx * res, dy * res, theta);
        }
      }
    }
    const ScanMatchResult exhaustive = CorrelativeMatch(*field, sparse, Pose2(), window);
    EXPECT_EQ(exhaustive.score, best) << "margin " << margin;
    EXPECT_LT((exhaustive.pose.translation() - best_pose.translation()).norm(), 1e-9) << "margin " << margin;
    EXPECT_NEAR(exhaustive.pose.theta, best_pose.theta, 1e-12) << "margin " << margin;
    const ScanMatchResult bnb = BranchAndBoundMatcher(field, 5).Match(sparse, Pose2(), window, 0.1);
    ASSERT_TRUE(bnb.success) << "margin " << margin;
    EXPECT_NEAR(bnb.score, best, 1e-12) << "margin " << margin;
    EXPECT_LT((bnb.pose.translation() - best_pose.translation()).norm(), 1e-9) << "margin " << margin;
    EXPECT_NEAR(bnb.pose.theta, best_pose.theta, 1e-12) << "margin " << margin;
  }
}

TEST(ScanMatching, CorridorCovarianceIsLongAlongTheCorridor) {
  std::vector<Eigen::Vector2d> corridor;
  for (double x = -10.0; x <= 10.0; x += 0.02) {
    corridor.emplace_back(x, -1.0);
    corridor.emplace_back(x, 1.0);
  }
  const LikelihoodField field(corridor, 0.05, 0.05, 1.0);
  std::vector<Eigen::Vector2d> scan;
  for (double x = -4.0; x <= 4.0; x += 0.05) {
    scan.emplace_back(x, -1.0);
    scan.emplace_back(x, 1.0);
  }
  const ScanMatchResult r = CorrelativeMatch(field, scan, Pose2(), {0.3, 0.05});
  EXPECT_GT(r.covariance(0, 0), 20.0 * r.covariance(1, 1));
}

// The covariance of a match from its normal matrix JᵀJ: in a corridor JᵀJ is nearly singular
// along it (condition 1e13, beyond what a double's plain inverse keeps positive definite) or
// singular. Whatever JᵀJ's orientation the result must be a covariance, and must keep the
// directions that were observed: there it is σ²/λ.
TEST(ScanMatching, AMatchCovarianceIsPositiveDefiniteAndKeepsTheObservedDirections) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  const double variance = 4e-4;
  int plain_not_positive = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Matrix3d rotation = (Eigen::AngleAxisd(angle(random), Eigen::Vector3d::UnitZ()) *
                                      Eigen::AngleAxisd(angle(random), Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(angle(random), Eigen::Vector3d::UnitX())).toRotationMatrix();
    const double unobserved = trial % 2 == 0 ? 1e-10 : 0.0;  // nearly singular, or singular
    const Eigen::Matrix3d jtj = rotation * Eigen::Vector3d(1e3, 200.0, unobserved).asDiagonal() * rotation.transpose();
    const Eigen::Matrix3d plain = variance * jtj.inverse();
    plain_not_positive += !plain.allFinite() || Eigen::LLT<Eigen::Matrix3d>(0.5 * (plain + plain.transpose())).info() != Eigen::Success;
    const Eigen::Matrix3d covariance = MatchCovariance(jtj, variance);
    SCOPED_TRACE("trial " + std::to_string(trial));
    ASSERT_TRUE(covariance.allFinite());
    ASSERT_EQ(Eigen::LLT<Eigen::Matrix3d>(0.5 * (covariance + covariance.transpose())).info(), Eigen::Success) << covariance;
    const Eigen::Vector3d well = rotation.col(0), fair = rotation.col(1), loose = rotation.col(2);
    EXPECT_NEAR(well.dot(covariance * well), variance / 1e3, 1e-3 * variance / 1e3);
    EXPECT_NEAR(fair.dot(covariance * fair), variance / 200.0, 1e-3 * variance / 200.0);
    EXPECT_GT(loose.dot(covariance * loose), 1e3 * variance);
    EXPECT_LE(loose.dot(covariance * loose), 1.0 + 1e-9);  // no looser than the identity of nothing observed
  }
  EXPECT_GT(plain_not_positive, 0) << "the test's matrices never broke the plain inverse";
  EXPECT_EQ(MatchCovariance(Eigen::Matrix3d::Zero(), variance), Eigen::Matrix3d::Identity());  // nothing observed
  const Eigen::Matrix3d regular = Eigen::Vector3d(4.0, 2.0, 1.0).asDiagonal();
  EXPECT_TRUE(MatchCovariance(regular, variance).isApprox(variance * regular.inverse()));
}

// A scan discretized for a window keeps a point exactly when some shift of the window puts it on
// the raster: at the limits, on a 10 × 8 raster padded by 2 and a window of ±3 (reach 5), the
// points in columns −5 and 14 and rows −5 and 12 stay, those one cell farther go. Each kept point
// scores its raster value over the count of all points at the shift that brings it on, like the
// whole scan does.
TEST(ScanMatching, AScanForAWindowKeepsExactlyThePointsItsShiftsReach) {
  const int cols = 10, rows = 8, pad = 2, window = 3;
  std::vector<Eigen::Vector2d> points;  // cell centres at 1 m resolution
  for (const int c : {-6, -5, 14, 15}) points.emplace_back(c + 0.5, 4.5);
  for (const int r : {-6, -5, 12, 13}) points.emplace_back(5.5, r + 0.5);
  cv::Mat raster(rows + 2 * pad, cols + 2 * pad, CV_32F);
  for (int r = 0; r < raster.rows; ++r) {
    for (int c = 0; c < raster.cols; ++c) raster.at<float>(r, c) = static_cast<float>(1 + 100 * r + c);
  }
  const DiscreteScan windowed =
      DiscretizeForWindow(points, Pose2(), Eigen::Vector2d::Zero(), 1.0, cols, rows, pad, window);
  const DiscreteScan whole = Discretize(points, Pose2(), Eigen::Vector2d::Zero(), 1.0, cols, pad);
  ASSERT_EQ(windowed.count, 8u);
  EXPECT_TRUE(windowed.cells == std::vector<Eigen::Vector2i>({{-5, 4}, {14, 4}, {5, -5}, {5, 12}}));
  // (dx, dy) and the one raster element (row, col) a kept point reaches there.
  const std::vector<std::array<int, 4>> reached = {{3, 0, 4 + pad, 0},            // column −5 + 2 + 3
                                                   {-3, 0, 4 + pad, cols + 2 * pad - 1},  // column 14 + 2 − 3
                                                   {0, 3, 0, 5 + pad},            // row −5 + 2 + 3
                                                   {0, -3, rows + 2 * pad - 1, 5 + pad}};  // row 12 + 2 − 3
  for (const auto& [dx, dy, r, c] : reached) {
    const double expected = raster.at<float>(r, c) / 8.0;
    EXPECT_EQ(ScoreShifted(raster, windowed, dx, dy), expected) << dx << ", " << dy;
    EXPECT_EQ(ScoreShifted(raster, whole, dx, dy), expected) << dx << ", " << dy;
    EXPECT_EQ(ScoreShiftedAbove(raster, windowed, dx, dy, 0.5 * expected, 2000.0), expected) << dx << ", " << dy;
  }
  EXPECT_EQ(ScoreShifted(raster, windowed, 0, 0), 0.0) << "no point is on the raster unshifted";
}

#ifdef LM_HAVE_MRPT
// The returns (up to 20 m) of scan 50 of the SENA log, in the robot frame; empty if the log is short.
std::vector<Eigen::Vector2d> SenaScan50Points() {
  const io::RawlogData log = io::ReadRawlog(testing_data::SenaRawlogPath(), 60);
  if (log.scans.size() < 60) return {};
  return sensor::ScanToPoints(log.scans[50], 20.0);
}

// A real scan on the field's cells: every shift scores the plain mean over the points, also where
// the scan leaves the field, and the same on a padded raster.
TEST(ScanMatching, ADiscreteScanScoresTheMeanOverItsPoints) {
  LM_REQUIRE_INSTALLED(testing_data::SenaRawlogPath());
  const std::vector<Eigen::Vector2d> points = SenaScan50Points();
  ASSERT_GT(points.size(), 100u);
  const LikelihoodField field(points, 0.05, 0.05, 0.5);
  const Pose2 pose(0.1, -0.05, 0.03);
  const int pad = 4;
  cv::Mat padded;
  cv::copyMakeBorder(field.values(), padded, pad, pad, pad, pad, cv::BORDER_CONSTANT, cv::Scalar(0));
  const DiscreteScan plain = Discretize(points, pose, field.origin(), field.resolution(), field.width(), 0);
  const DiscreteScan padded_scan = Discretize(points, pose, field.origin(), field.resolution(), field.width(), pad);
  ASSERT_EQ(plain.cells.size(), points.size());
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  for (const int shift : {0, 3, -7, 40, -400}) {
    for (const auto& [dx, dy] : {std::pair<int, int>{shift, 0}, {0, shift}, {shift, -shift}}) {
      double sum = 0.0;
      for (const auto& p : points) {
        const double x = c * p.x() - s * p.y() + pose.x, y = s * p.x() + c * p.y() + pose.y;
        sum += field.AtCell(static_cast<int>(std::floor((x - field.origin().x()) / field.resolution())) + dx,
                            static_cast<int>(std::floor((y - field.origin().y()) / field.resolution())) + dy);
      }
      const double direct = sum / static_cast<double>(points.size());
      // The same floats summed in the same order: equal to the last bit.
      EXPECT_EQ(ScoreShifted(field.values(), plain, dx, dy), direct) << dx << ", " << dy;
      EXPECT_EQ(ScoreShifted(padded, padded_scan, dx, dy), direct) << dx << ", " << dy << " padded";
    }
  }
  EXPECT_GT(ScoreShifted(field.values(), plain, 0, 0), 0.3) << "the scan should lie on its own field";
}

// ScoreShiftedAbove is ScoreShifted, bit for bit, wherever the score exceeds the floor, and
// below the floor wherever it does not; over a range of shifts and floors of a real scan on its own
// field it gives some scores up early (it is what lets branch and bound skip points).
TEST(ScanMatching, AScoreAboveAFloorIsExactAboveItAndGivenUpBelowIt) {
  LM_REQUIRE_INSTALLED(testing_data::SenaRawlogPath());
  const std::vector<Eigen::Vector2d> points = SenaScan50Points();
  ASSERT_GT(points.size(), 100u);
  const LikelihoodField field(points, 0.05, 0.05, 1.0);
  double max_value = 0.0;
  cv::minMaxLoc(field.values(), nullptr, &max_value);
  const DiscreteScan scan = Discretize(points, Pose2(0.02, -0.03, 0.01), field.origin(), field.resolution(), field.width(), 0);
  int above = 0, given_up = 0;
  for (int dx = -6; dx <= 6; dx += 2) {
    for (int dy = -6; dy <= 6; dy += 3) {
      const double score = ScoreShifted(field.values(), scan, dx, dy);
      // Floors far from the score, and at it and just below it (branch and bound's floor is the
      // best score so far: the rounding margin must never give up a score that beats it).
      for (const double floor : {0.05, 0.2, 0.4, 0.6, 0.9, score, std::nextafter(score, -1.0)}) {
        const double early = ScoreShiftedAbove(field.values(), scan, dx, dy, floor, max_value);
        if (score > floor) {
          EXPECT_EQ(early, score) << dx << ", " << dy << ", floor " << floor;
          ++above;
        } else {
          EXPECT_LE(early, floor) << dx << ", " << dy << ", floor " << floor;
          given_up += early != score;
        }
      }
    }
  }
  EXPECT_GT(above, 5);
  EXPECT_GT(given_up, 20);
  // Where every point sits on the largest value the bound has no slack: a floor just below the
  // score, and the floor at it, still get the exact score (the rounding margin errs towards
  // summing on).
  std::vector<Eigen::Vector2d> grid_points;
  for (int i = 0; i < 200; ++i) grid_points.emplace_back(0.5 + 0.2 * (i % 20), 0.5 + 0.2 * (i / 20));
  const cv::Mat flat(100, 100, CV_32F, cv::Scalar(0.75));
  const DiscreteScan on_flat = Discretize(grid_points, Pose2(), Eigen::Vector2d::Zero(), 0.05, 100, 0);
  ASSERT_EQ(ScoreShifted(flat, on_flat, 0, 0), 0.75);
  EXPECT_EQ(ScoreShiftedAbove(flat, on_flat, 0, 0, std::nextafter(0.75, 0.0), 0.75), 0.75);
  EXPECT_EQ(ScoreShiftedAbove(flat, on_flat, 0, 0, 0.75, 0.75), 0.75);
  EXPECT_LT(ScoreShiftedAbove(flat, on_flat, 0, 0, 0.8, 0.75), 0.75);  // hopeless from the first test on
  // A shift that takes some of the points outside the raster: exact above the floor, given up
  // below it, as inside.
  const int out = (scan.bounds.max_col - scan.bounds.min_col) / 3;
  ASSERT_GT(out, 10);
  const int across = -scan.bounds.min_col - out;
  const double partly = ScoreShifted(field.values(), scan, across, 0);
  ASSERT_GT(partly, 0.0);
  ASSERT_LT(partly, 0.9);
  EXPECT_EQ(ScoreShiftedAbove(field.values(), scan, across, 0, 0.5 * partly, max_value), partly);
  EXPECT_EQ(ScoreShiftedAbove(field.values(), scan, across, 0, std::nextafter(partly, -1.0), max_value), partly);
  const double hopeless = ScoreShiftedAbove(field.values(), scan, across, 0, 0.9, max_value);
  EXPECT_LT(hopeless, 0.9);
  EXPECT_NE(hopeless, partly) << "a hopeless score across the border should be given up, not summed to the end";
}

// A scan discretized for one search window leaves out the points outside the raster at every
// shift of it, and scores every shift of the window exactly as the whole scan does, bit for bit:
// with and without padding, with the scan partly off the field, in and across the raster's border.
TEST(ScanMatching, AScanForAWindowScoresItsShiftsLikeTheWholeScan) {
  LM_REQUIRE_INSTALLED(testing_data::SenaRawlogPath());
  const std::vector<Eigen::Vector2d> points = SenaScan50Points();
  ASSERT_GT(points.size(), 100u);
  // The field of a third of the scan: the rest of it lies off the field, some of it far off.
  const std::vector<Eigen::Vector2d> part(points.begin(), points.begin() + static_cast<long>(points.size() / 3));
  const LikelihoodField field(part, 0.05, 0.05, 0.0);  // no margin: the raster's border holds likelihoods
  const Pose2 pose(0.1, -0.05, 0.03);
  double max_value = 0.0;
  cv::minMaxLoc(field.values(), nullptr, &max_value);
  for (const int pad : {0, 8}) {
    cv::Mat raster;
    cv::copyMakeBorder(field.values(), raster, pad, pad, pad, pad, cv::BORDER_CONSTANT, cv::Scalar(0));
    const DiscreteScan whole = Discretize(points, pose, field.origin(), field.resolution(), field.width(), pad);
    const int window = 12;
    const DiscreteScan windowed = DiscretizeForWindow(points, pose, field.origin(), field.resolution(), field.width(),
                                                      field.height(), pad, window);
    ASSERT_EQ(whole.cells.size(), points.size());
    EXPECT_EQ(windowed.count, points.size());
    EXPECT_LT(windowed.cells.size(), whole.cells.size() * 9 / 10) << "most of the scan is off the field";
    EXPECT_GT(windowed.cells.size(), part.size() / 2);
    // Kept: exactly the points some shift of the window puts on the raster, in their order.
    std::vector<Eigen::Vector2i> reachable;
    for (const Eigen::Vector2i& cell : whole.cells) {
      const auto reaches = [&](int c, int size) { return c + pad + window >= 0 && c + pad - window < size; };
      if (reaches(cell.x(), raster.cols) && reaches(cell.y(), raster.rows)) reachable.push_back(cell);
    }
    EXPECT_TRUE(windowed.cells == reachable);
    int inside = 0, across = 0, outside = 0;  // chunks at the shifts scored
    for (int dy = -window; dy <= window; dy += 3) {
      for (int dx = -window; dx <= window; dx += 2) {
        const double score = ScoreShifted(raster, whole, dx, dy);
        EXPECT_EQ(ScoreShifted(raster, windowed, dx, dy), score) << dx << ", " << dy << " pad " << pad;
        EXPECT_EQ(ScoreShiftedAbove(raster, windowed, dx, dy, 0.5 * score, max_value), score) << dx << ", " << dy;
        for (const DiscreteScan::Box& box : windowed.chunks) {
          if (FitsInside(raster, box, pad, dx, dy)) {
            ++inside;
          } else if (BoxOutside(raster, box, pad, dx, dy)) {
            ++outside;
          } else {
            ++across;
          }
        }
      }
    }
    // Every way a chunk is scored was taken: summed, tested point by point, skipped.
    EXPECT_GT(inside, 0);
    EXPECT_GT(across, 0);
    EXPECT_GT(outside, 0);
  }
}

TEST(ScanMatching, RealScanRecoversAKnownOffset) {
  LM_REQUIRE_INSTALLED(testing_data::SenaRawlogPath());
  const std::vector<Eigen::Vector2d> points = SenaScan50Points();
  ASSERT_GT(points.size(), 150u);
  auto field = std::make_shared<LikelihoodField>(points, 0.05, 0.05, 1.0);
  BranchAndBoundMatcher matcher(field, 6);
  for (const Pose2& truth : {Pose2(0.35, -0.2, 0.15), Pose2(-0.5, 0.4, -0.3), Pose2(0.05, 0.6, 0.02)}) {
    const std::vector<Eigen::Vector2d> moved = Transform(geometry::Inverse(truth), points);
    const ScanMatchResult coarse = matcher.Match(moved, Pose2(), {1.0, 0.4}, 0.3);
    ASSERT_TRUE(coarse.success) << truth.ToString();
    const ScanMatchResult fine = CeresRefine(*field, moved, coarse.pose, CeresScanMatcherOptions());
    EXPECT_LT((fine.pose.translation() - truth.translation()).norm(), 0.01) << fine.pose.ToString();
    EXPECT_LT(std::abs(fine.pose.theta - truth.theta), 0.004) << fine.pose.ToString();
    EXPECT_GT(fine.score, 0.9);
  }
}

// A field laid with branch and bound's zero border in its own block: the same likelihoods, bit
// for bit, a border of zeros, and the same results from all three matchers as the plain field,
// whose matcher copies it into a padded raster — on a real scan, from several displaced guesses.
TEST(ScanMatching, APaddedFieldServesTheMatchersInPlaceWithTheSameResults) {
  LM_REQUIRE_INSTALLED(testing_data::SenaRawlogPath());
  const std::vector<Eigen::Vector2d> points = SenaScan50Points();
  ASSERT_GT(points.size(), 150u);
  const int depth = 6, pad = BranchAndBoundMatcher::Padding(depth);
  EXPECT_EQ(pad, 32);
  auto plain = std::make_shared<LikelihoodField>(points, 0.05, 0.05, 0.5, false);
  auto padded = std::make_shared<LikelihoodField>(points, 0.05, 0.05, 0.5, false, pad);
  ASSERT_EQ(padded->padding(), pad);
  ASSERT_EQ(padded->width(), plain->width());
  ASSERT_EQ(padded->height(), plain->height());
  EXPECT_FALSE(padded->values().isContinuous()) << "a view into the padded block";
  EXPECT_EQ(cv::norm(padded->values(), plain->values(), cv::NORM_INF), 0.0);
  const cv::Mat& block = padded->padded_values();
  ASSERT_EQ(block.rows, plain->height() + 2 * pad);
  EXPECT_EQ(cv::sum(block)[0], cv::sum(plain->values())[0]) << "nothing but zeros around the field";
  EXPECT_EQ(cv::norm(block(cv::Rect(pad, pad, plain->width(), plain->height())), plain->values(), cv::NORM_INF), 0.0);
  const BranchAndBoundMatcher with_copy(plain, depth), in_place(padded, depth);
  for (const Pose2& truth : {Pose2(0.35, -0.2, 0.15), Pose2(-0.5, 0.4, -0.3), Pose2(0.9, 0.6, 0.02)}) {
    const std::vector<Eigen::Vector2d> moved = Transform(geometry::Inverse(truth), points);
    const ScanMatchResult a = with_copy.Match(moved, Pose2(), {1.2, 0.4}, 0.3);
    const ScanMatchResult b = in_place.Match(moved, Pose2(), {1.2, 0.4}, 0.3);
    ASSERT_TRUE(a.success && b.success) << truth.ToString();
    EXPECT_EQ(a.score, b.score);
    EXPECT_EQ(a.pose.vector(), b.pose.vector());
    const ScanMatchResult fine_a = CeresRefine(*plain, moved, a.pose, CeresScanMatcherOptions());
    const ScanMatchResult fine_b = CeresRefine(*padded, moved, b.pose, CeresScanMatcherOptions());
    EXPECT_EQ(fine_a.pose.vector(), fine_b.pose.vector());
    EXPECT_EQ(fine_a.covariance, fine_b.covariance);
    EXPECT_LT((fine_b.pose.translation() - truth.translation()).norm(), 0.01) << fine_b.pose.ToString();
    // The correlative matcher over a window that runs off the field's edge (±2 m around a guess
    // 1 m out): scores read from the border.
    const SearchWindow window{2.0, 0.1, 0.02};
    const ScanMatchResult c = CorrelativeMatch(*plain, moved, Pose2(1.0, 0.0, truth.theta), window);
    const ScanMatchResult d = CorrelativeMatch(*padded, moved, Pose2(1.0, 0.0, truth.theta), window);
    EXPECT_EQ(c.score, d.score);
    EXPECT_EQ(c.pose.vector(), d.pose.vector());
    EXPECT_EQ(c.covariance, d.covariance);
  }
}

TEST(ScanMatching, ConsecutiveRealScansConvergeToOnePoseFromPerturbedGuesses) {
  LM_REQUIRE_INSTALLED(testing_data::SenaRawlogPath());
  const io::RawlogData log = io::ReadRawlog(testing_data::SenaRawlogPath(), 40);
  ASSERT_GE(log.scans.size(), 31u);
  const auto& a = log.scans[30 - 1];
  const auto& b = log.scans[30];
  const LikelihoodField field(sensor::ScanToRobotFramePoints(a, 20.0), 0.05, 0.05, 1.0);
  const std::vector<Eigen::Vector2d> points = sensor::ScanToRobotFramePoints(b, 20.0);
  const Pose2 odometry = geometry::Between(a.odometry, b.odometry);
  const ScanMatchResult anchor =
      CeresRefine(field, points, CorrelativeMatch(field, points, odometry, {0.3, 0.15}).pose, CeresScanMatcherOptions());
  EXPECT_GT(anchor.score, 0.5);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> dt(-0.1, 0.1), da(-0.05, 0.05);
  for (int i = 0; i < 8; ++i) {
    const Pose2 guess(anchor.pose.x + dt(rng), anchor.pose.y + dt(rng), anchor.pose.theta + da(rng));
    const ScanMatchResult r =
        CeresRefine(field, points, CorrelativeMatch(field, points, guess, {0.2, 0.1}).pose, CeresScanMatcherOptions());
    EXPECT_LT((r.pose.translation() - anchor.pose.translation()).norm(), 0.01);
    EXPECT_LT(std::abs(geometry::NormalizeAngle(r.pose.theta - anchor.pose.theta)), 0.005);
  }
}
#endif

TEST(ScanMatching, IntelScanPairsReproduceTheirGroundTruthRelations) {
  const std::string log_path = testing_data::DatasetPath("intel-lab/intel.clf.bz2");
  const std::string relations_path = testing_data::DatasetPath("intel-lab/intel.relations");
  LM_REQUIRE_FILE(log_path);
  LM_REQUIRE_FILE(relations_path);
  io::CarmenReadOptions options;
  options.max_scans = 3000;
  const io::CarmenLog log = io::ReadCarmenLog(log_path, options);
  std::map<long long, const sensor::LaserScan*> by_stamp;  // ms → scan
  for (const auto& s : log.scans) by_stamp.emplace(std::llround(s.stamp * 1000.0), &s);
  // Single scan pairs (often in corridors, so weakly constrained along them) from guesses 10 cm
  // and 2.3° off: the matcher must land close to the manually verified relation.
  std::vector<double> trans_errors, rot_errors;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> dt(-0.1, 0.1), da(-0.04, 0.04);
  for (const io::Relation& rel : io::ReadRelations(relations_path)) {
    auto a = by_stamp.find(std::llround(rel.t1 * 1000.0));
    auto b = by_stamp.find(std::llround(rel.t2 * 1000.0));
    if (a == by_stamp.end() || b == by_stamp.end() || rel.relative.translation().norm() > 1.5) continue;
    const LikelihoodField field(sensor::ScanToRobotFramePoints(*a->second, 20.0), 0.05, 0.05, 1.0);
    const std::vector<Eigen::Vector2d> points = sensor::ScanToRobotFramePoints(*b->second, 20.0);
    const Pose2 guess(rel.relative.x + dt(rng), rel.relative.y + dt(rng), rel.relative.theta + da(rng));
    const ScanMatchResult r =
        CeresRefine(field, points, CorrelativeMatch(field, points, guess, {0.2, 0.1}).pose, CeresScanMatcherOptions());
    trans_errors.push_back((r.pose.translation() - rel.relative.translation()).norm());
    rot_errors.push_back(std::abs(geometry::NormalizeAngle(r.pose.theta - rel.relative.theta)));
    if (trans_errors.size() == 200) break;
  }
  ASSERT_GE(trans_errors.size(), 100u);
  const double n = static_cast<double>(trans_errors.size());
  const double trans_mean = std::accumulate(trans_errors.begin(), trans_errors.end(), 0.0) / n;
  const double rot_mean = std::accumulate(rot_errors.begin(), rot_errors.end(), 0.0) / n;
  const double within_5cm = std::count_if(trans_errors.begin(), trans_errors.end(), [](double e) { return e < 0.05; }) / n;
  std::printf("intel scan pairs: %zu, mean error %.4f m %.3f deg, %.0f %% within 5 cm\n", trans_errors.size(), trans_mean,
              rot_mean * 180 / M_PI, 100 * within_5cm);
  EXPECT_LT(trans_mean, 0.03);
  EXPECT_LT(rot_mean, 0.0065);
  EXPECT_GT(within_5cm, 0.85);
}

}  // namespace
}  // namespace scan_matching
}  // namespace lifelong_mapping

// Pose-graph files: g2o and TORO parsing (information order, FIX, EQUIV, missing vertices chained
// from the odometry), malformed lines as ParseErrors naming the line, the g2o round trip, a square
// with a loop closure optimized to its known answer, chordal initialization, and on real data the
// published SE-Sync optima of intel and CSAIL (which checks our SE-Sync cost definition).
#include "lifelong_mapping/io/graph_file.h"

#include <gtest/gtest.h>

#include "test_data.h"
#include "temp_dir.h"
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "lifelong_mapping/pose_graph/initialization.h"
#include "lifelong_mapping/pose_graph/optimizer.h"

namespace lifelong_mapping {
namespace io {
namespace {

using geometry::Pose2;
using pose_graph::EdgeType;
using pose_graph::PoseGraph;

using testing_data::DatasetPath;

std::string TempPath(const std::string& name) {
  return testing_files::TempFile("graph_file_" + name);
}

PoseGraph Parse(const std::string& text, GraphFileInfo* info = nullptr) {
  std::istringstream in(text);
  return ReadPoseGraph(in, "test.g2o", info);
}

void ExpectNear(const Pose2& a, const Pose2& b, double tolerance) {
  EXPECT_NEAR(a.x, b.x, tolerance);
  EXPECT_NEAR(a.y, b.y, tolerance);
  EXPECT_NEAR(geometry::NormalizeAngle(a.theta - b.theta), 0.0, tolerance);
}

// The symmetric information matrix the g2o and TORO samples below both encode, in their own orders.
Eigen::Matrix3d ExpectedInformation() {
  Eigen::Matrix3d info;
  info << 10, 1, 2,  //
      1, 20, 3,      //
      2, 3, 30;
  return info;
}

TEST(GraphFile, ReadsG2o) {
  GraphFileInfo info;
  const PoseGraph g = Parse(
      "VERTEX_SE2 0 0 0 0\n"
      "VERTEX_SE2 1 1 0 0.1\n"
      "VERTEX_SE2 2 2 0.5 0.2\n"
      "FIX 2\n"
      "EDGE_SE2 0 1 1 0 0.1 10 1 2 20 3 30\n"
      "EDGE_SE2 0 2 2 0.5 0.2 10 0 0 10 0 5\n",
      &info);
  EXPECT_EQ(info.format, GraphFormat::kG2o);
  EXPECT_EQ(info.vertices_read, 3u);
  EXPECT_EQ(info.edges_read, 2u);
  ASSERT_EQ(g.nodes().size(), 3u);
  ASSERT_EQ(g.edges().size(), 2u);
  EXPECT_TRUE(g.node(0).fixed);
  EXPECT_FALSE(g.node(1).fixed);
  EXPECT_TRUE(g.node(2).fixed);
  ExpectNear(g.node(2).pose, Pose2(2, 0.5, 0.2), 1e-15);
  EXPECT_EQ(g.edges()[0].information, ExpectedInformation());
  EXPECT_EQ(g.edges()[0].type, EdgeType::kOdometry);
  EXPECT_EQ(g.edges()[1].type, EdgeType::kLoopClosure);
}

TEST(GraphFile, ReadsToroWithItsInformationOrder) {
  GraphFileInfo info;
  const PoseGraph g = Parse(
      "VERTEX2 0 0 0 0\n"
      "VERTEX2 1 1 0 0\n"
      "EDGE2 0 1 1 0 0 10 1 20 30 2 3\n"  // xx xy yy tt xt yt
      "EQUIV 0 1\n",
      &info);
  EXPECT_EQ(info.format, GraphFormat::kToro);
  EXPECT_EQ(info.ignored_equiv, 1u);
  EXPECT_FALSE(info.warnings.empty());
  EXPECT_EQ(g.edges()[0].information, ExpectedInformation());
}

TEST(GraphFile, MissingVerticesAreChainedFromTheOdometry) {
  GraphFileInfo info;
  // No vertices at all (like SE-Sync's CSAIL and manhattan); ids start at 3; an edge written
  // backwards (4 -> 3 is still odometry).
  const PoseGraph g = Parse(
      "EDGE_SE2 4 3 -1 0 0 1 0 0 1 0 1\n"
      "EDGE_SE2 4 5 1 0 1.5707963267948966 1 0 0 1 0 1\n"
      "EDGE_SE2 5 6 1 0 1.5707963267948966 1 0 0 1 0 1\n"
      "EDGE_SE2 3 6 0.5 0.5 0 1 0 0 1 0 1\n",
      &info);
  EXPECT_EQ(info.vertices_read, 0u);
  EXPECT_EQ(info.initialized_from_edges, 4u);
  ASSERT_EQ(g.nodes().size(), 4u);
  EXPECT_TRUE(g.node(3).fixed);
  EXPECT_FALSE(g.node(4).fixed);
  ExpectNear(g.node(3).pose, Pose2(0, 0, 0), 1e-12);
  ExpectNear(g.node(4).pose, Pose2(1, 0, 0), 1e-12);
  ExpectNear(g.node(5).pose, Pose2(2, 0, M_PI / 2), 1e-12);
  ExpectNear(g.node(6).pose, Pose2(2, 1, M_PI), 1e-12);  // along the odometry, not the closure
  EXPECT_EQ(g.NumLoopClosures(), 1u);

  // Some vertices present: only the missing one is chained, from its predecessor.
  const PoseGraph h = Parse(
      "VERTEX_SE2 0 5 5 0\n"
      "VERTEX_SE2 2 0 0 0\n"
      "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n"
      "EDGE_SE2 1 2 1 0 0 1 0 0 1 0 1\n");
  ExpectNear(h.node(1).pose, Pose2(6, 5, 0), 1e-12);
  ExpectNear(h.node(2).pose, Pose2(0, 0, 0), 1e-12);
}

void ExpectParseErrorOnLine(const std::string& text, size_t line, const std::string& expected = "") {
  try {
    Parse(text);
    ADD_FAILURE() << "accepted:\n" << text;
  } catch (const ParseError& error) {
    EXPECT_EQ(error.line(), line) << error.what();
    EXPECT_NE(std::string(error.what()).find("test.g2o:" + std::to_string(line) + ": "), std::string::npos)
        << error.what();
    if (!expected.empty()) {
      EXPECT_NE(std::string(error.what()).find(expected), std::string::npos) << error.what();
    }
  }
}

TEST(GraphFile, MalformedLinesThrowParseErrorNamingTheLine) {
  const std::string ok = "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\n";
  ExpectParseErrorOnLine(ok + "EDGE_SE2 0 1 1 0 0 1 0 0 1 0\n", 3, "expected 12 fields");
  ExpectParseErrorOnLine(ok + "EDGE_SE2 0 1 1 0\n", 3);
  ExpectParseErrorOnLine(ok + "EDGE_SE2\n", 3);
  ExpectParseErrorOnLine(ok + "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1 7\n", 3);
  ExpectParseErrorOnLine(ok + "EDGE_SE2 0 1 1 zero 0 1 0 0 1 0 1\n", 3, "'zero' is not a number");
  ExpectParseErrorOnLine(ok + "EDGE_SE2 0 1 1 0 nan 1 0 0 1 0 1\n", 3, "not a finite number");
  ExpectParseErrorOnLine(ok + "EDGE_SE2 0 1.5 1 0 0 1 0 0 1 0 1\n", 3, "not an integer");
  ExpectParseErrorOnLine(ok + "EDGE_SE2 0 1 1 0 0 1 0 0 -1 0 1\n", 3, "positive definite");
  ExpectParseErrorOnLine(ok + "EDGE_SE2 1 1 1 0 0 1 0 0 1 0 1\n", 3, "self edge");
  ExpectParseErrorOnLine(ok + "VERTEX_SE2 1 2 0 0\n", 3, "defined twice");
  ExpectParseErrorOnLine(ok + "VERTEX_SE2 2 2 0\n", 3);
  ExpectParseErrorOnLine(ok + "VERTEX2 2 2 0 inf\n", 3);
  ExpectParseErrorOnLine(ok + "EDGE2 0 1 1 0 0 1 0 1 1 0\n", 3);
  ExpectParseErrorOnLine(ok + "FIX x\n", 3);
  ExpectParseErrorOnLine(ok + "FIX 1\nFIX 99\n", 4, "unknown vertex 99");
  // Nodes 7 and 8 have no vertex line and no path to one.
  ExpectParseErrorOnLine(ok + "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 7 8 1 0 0 1 0 0 1 0 1\n", 4, "vertex 7");
  // Every truncation of a valid line is rejected without crashing.
  const std::string edge = "EDGE_SE2 0 1 1.000000 0.000000 0.000000 1.000000 0.000000 0.000000 1.000000 0.000000 1.000000";
  for (size_t cut = 1; cut < edge.size(); ++cut) {
    if (edge[cut - 1] == ' ' || edge[cut] != ' ') continue;  // cut after complete fields only
    EXPECT_THROW(Parse(ok + edge.substr(0, cut) + "\n"), ParseError) << edge.substr(0, cut);
  }
  // A cut anywhere after the tag and before the last field leaves too few fields; inside the tag
  // or the last field, it may parse: either way no crash.
  const size_t tag_end = edge.find(' '), last_field = edge.rfind(' ') + 1;
  for (size_t cut = 1; cut < edge.size(); ++cut) {
    if (cut >= tag_end && cut < last_field) {
      EXPECT_THROW(Parse(ok + edge.substr(0, cut) + "\n"), ParseError) << edge.substr(0, cut);
    } else {
      try {
        Parse(ok + edge.substr(0, cut) + "\n");
      } catch (const ParseError&) {
      }
    }
  }
  EXPECT_THROW(ReadPoseGraph(TempPath("missing.g2o")), ParseError);
}

PoseGraph FourNodeGraph() {
  PoseGraph g;
  const Pose2 poses[] = {{0, 0, 0}, {1.25, 0.1, 0.3}, {2.0, 1.0 / 3.0, -2.9}, {-0.7, 1e-7, M_PI}};
  for (int i = 0; i < 4; ++i) {
    pose_graph::Node n;
    n.id = i;
    n.pose = poses[i];
    n.fixed = i == 0;
    g.AddNode(n);
  }
  Eigen::Matrix3d info;
  info << 100.5, 0.25, 1e-3, 0.25, 80.0, -0.125, 1e-3, -0.125, 1234.5678;
  for (auto [a, b] : {std::pair<int, int>{0, 1}, {1, 2}, {2, 3}, {3, 0}}) {
    pose_graph::Edge e;
    e.from = a;
    e.to = b;
    e.measurement = geometry::Between(poses[a], poses[b]);
    e.information = info;
    e.type = std::abs(a - b) == 1 ? EdgeType::kOdometry : EdgeType::kLoopClosure;
    g.AddEdge(e);
  }
  return g;
}

TEST(GraphFile, G2oRoundTrip) {
  const std::string path = TempPath("four.g2o");
  const PoseGraph g = FourNodeGraph();
  WriteG2o(path, g);
  GraphFileInfo info;
  const PoseGraph back = ReadPoseGraph(path, &info);
  EXPECT_EQ(info.format, GraphFormat::kG2o);
  ASSERT_EQ(back.nodes().size(), g.nodes().size());
  ASSERT_EQ(back.edges().size(), g.edges().size());
  for (const auto& [id, node] : g.nodes()) {
    EXPECT_EQ(back.node(id).pose.x, node.pose.x);
    EXPECT_EQ(back.node(id).pose.y, node.pose.y);
    EXPECT_EQ(back.node(id).pose.theta, node.pose.theta);
    EXPECT_EQ(back.node(id).fixed, node.fixed);
  }
  for (size_t k = 0; k < g.edges().size(); ++k) {
    EXPECT_EQ(back.edges()[k].from, g.edges()[k].from);
    EXPECT_EQ(back.edges()[k].to, g.edges()[k].to);
    EXPECT_EQ(back.edges()[k].measurement.x, g.edges()[k].measurement.x);
    EXPECT_EQ(back.edges()[k].measurement.y, g.edges()[k].measurement.y);
    EXPECT_EQ(back.edges()[k].measurement.theta, g.edges()[k].measurement.theta);
    EXPECT_EQ(back.edges()[k].information, g.edges()[k].information);
    EXPECT_EQ(back.edges()[k].type, g.edges()[k].type);
  }
  std::remove(path.c_str());
}

// A 2 m square driven counter-clockwise: four odometry edges and a loop closure 3 -> 0, all
// consistent, with the vertices perturbed; the optimum is the exact square with zero cost.
const char kSquare[] =
    "# square with a loop closure\n"
    "VERTEX_SE2 0 0 0 0\n"
    "VERTEX_SE2 1 2.2 0.3 1.4\n"
    "VERTEX_SE2 2 2.5 1.7 3.3\n"
    "VERTEX_SE2 3 0.4 2.4 -1.2\n"
    "EDGE_SE2 0 1 2 0 1.5707963267948966 100 0 0 100 0 1000\n"
    "EDGE_SE2 1 2 2 0 1.5707963267948966 100 0 0 100 0 1000\n"
    "EDGE_SE2 2 3 2 0 1.5707963267948966 100 0 0 100 0 1000\n"
    "EDGE_SE2 3 0 2 0 1.5707963267948966 100 0 0 100 0 1000\n";

TEST(GraphFile, SquareWithLoopClosureOptimizesToItsKnownAnswer) {
  for (auto model : {pose_graph::CostModel::kMahalanobis, pose_graph::CostModel::kSeSync}) {
    PoseGraph g = Parse(kSquare);
    EXPECT_EQ(g.NumLoopClosures(), 1u);
    pose_graph::OptimizerOptions options;
    options.cost_model = model;
    options.loop_closure_huber_scale = 0.0;
    const auto summary = pose_graph::Optimize(options, &g);
    EXPECT_GT(summary.initial_cost, 1.0);
    EXPECT_LT(summary.final_cost, 1e-12);
    ExpectNear(g.node(0).pose, Pose2(0, 0, 0), 1e-12);
    ExpectNear(g.node(1).pose, Pose2(2, 0, M_PI / 2), 1e-6);
    ExpectNear(g.node(2).pose, Pose2(2, 2, M_PI), 1e-6);
    ExpectNear(g.node(3).pose, Pose2(0, 2, -M_PI / 2), 1e-6);
  }
}

TEST(GraphFile, InconsistentLoopClosureSpreadsTheErrorEvenly) {
  // Two 1 m odometry steps along x and a closure saying 2.3 m: with equal weights the optimum
  // stretches each step to 1.1 m (residuals 0.1, 0.1, -0.1), with τ = 2 / tr(Ω_t⁻¹) = 100.
  PoseGraph g = Parse(
      "VERTEX_SE2 0 0 0 0\n"
      "VERTEX_SE2 1 0.8 0.2 0.1\n"
      "VERTEX_SE2 2 2.5 -0.1 -0.1\n"
      "EDGE_SE2 0 1 1 0 0 100 0 0 100 0 1000\n"
      "EDGE_SE2 1 2 1 0 0 100 0 0 100 0 1000\n"
      "EDGE_SE2 0 2 2.3 0 0 100 0 0 100 0 1000\n");
  pose_graph::OptimizerOptions options;
  options.cost_model = pose_graph::CostModel::kSeSync;
  options.loop_closure_huber_scale = 0.0;
  const auto summary = pose_graph::Optimize(options, &g);
  ExpectNear(g.node(1).pose, Pose2(1.1, 0, 0), 1e-6);
  ExpectNear(g.node(2).pose, Pose2(2.2, 0, 0), 1e-6);
  EXPECT_NEAR(summary.final_cost, 100 * 3 * 0.01, 1e-6);
  EXPECT_NEAR(pose_graph::EvaluateCost(pose_graph::CostModel::kSeSync, g), 3.0, 1e-6);
}

TEST(ChordalInitialization, RecoversAConsistentGraphExactly) {
  PoseGraph g = Parse(kSquare);
  ASSERT_TRUE(pose_graph::InitializeChordal(&g));
  ExpectNear(g.node(1).pose, Pose2(2, 0, M_PI / 2), 1e-9);
  ExpectNear(g.node(2).pose, Pose2(2, 2, M_PI), 1e-9);
  ExpectNear(g.node(3).pose, Pose2(0, 2, -M_PI / 2), 1e-9);
  EXPECT_LT(pose_graph::EvaluateCost(pose_graph::CostModel::kSeSync, g), 1e-15);
  PoseGraph r = Parse(kSquare);
  ASSERT_TRUE(pose_graph::InitializeChordalRotations(&r));
  EXPECT_NEAR(r.node(2).pose.theta, M_PI, 1e-9);
  EXPECT_EQ(r.node(2).pose.x, 2.5);  // translations untouched
}

struct Published {
  const char* file;
  size_t nodes;
  size_t edges;
  double optimum;  // Rosen et al. 2019, Table 1
};

TEST(GraphFile, RealSeSyncGraphsReachThePublishedOptimum) {
  const std::vector<Published> graphs = {{"intel.g2o", 1728, 2512, 52.35}, {"CSAIL.g2o", 1045, 1172, 31.70}};
  for (const Published& p : graphs) LM_REQUIRE_FILE(DatasetPath(std::string("posegraph-2d-g2o-sesync/") + p.file));
  for (const Published& p : graphs) {
    const std::string path = DatasetPath(std::string("posegraph-2d-g2o-sesync/") + p.file);
    PoseGraph g = ReadPoseGraph(path);
    EXPECT_EQ(g.nodes().size(), p.nodes);
    EXPECT_EQ(g.edges().size(), p.edges);
    ASSERT_TRUE(pose_graph::InitializeChordal(&g));
    pose_graph::OptimizerOptions options;
    options.cost_model = pose_graph::CostModel::kSeSync;
    options.loop_closure_huber_scale = 0.0;
    options.max_iterations = 200;
    const auto summary = pose_graph::Optimize(options, &g);
    // The table gives 4 significant digits.
    EXPECT_NEAR(summary.final_cost, p.optimum, 0.001 * p.optimum) << p.file;
  }
}

TEST(GraphFile, RealToroGraphMatchesItsG2oTwin) {
  const std::string toro = DatasetPath("posegraph-2d-toro/CSAIL_P_toro.graph");
  LM_REQUIRE_FILE(toro);
  GraphFileInfo info;
  PoseGraph g = ReadPoseGraph(toro, &info);
  EXPECT_EQ(info.format, GraphFormat::kToro);
  EXPECT_EQ(g.nodes().size(), 1045u);
  EXPECT_EQ(g.edges().size(), 1172u);
  pose_graph::OptimizerOptions options;
  options.cost_model = pose_graph::CostModel::kSeSync;
  options.loop_closure_huber_scale = 0.0;
  EXPECT_NEAR(pose_graph::Optimize(options, &g).final_cost, 31.70, 0.03);
}

}  // namespace
}  // namespace io
}  // namespace lifelong_mapping

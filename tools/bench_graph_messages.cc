// bench_graph_messages [N...]: what slam_graph_node's graph costs its followers per keyframe, the
// whole graph (~graph, as every keyframe sent it before ~graph_updates) against the delta
// (~graph_updates, pose_graph/graph_delta.h), on synthetic graphs of N nodes (default 1000 10000
// 50000 144000: 144,000 is a 24-hour session at 0.5 m/s and 0.3 m keyframes). Each side is timed
// end to end without a master: build the message, serialize it as roscpp does, deserialize it,
// rebuild the graph (whole) or apply the change to a replica (delta). Prints per N:
//   graph_messages nodes=N whole_bytes=X whole_ms=X keyframe_bytes=X keyframe_ms=X
//                  optimized_bytes=X optimized_ms=X
// keyframe: one node and its odometry edge added (the mean of 100 in a row); optimized: every pose moved (after an
// optimization), which the delta sends as poses only.
#include <ros/serialization.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "lifelong_mapping/pose_graph/graph_delta.h"
#include "lifelong_mapping_ros/conversions.h"

namespace {

using namespace lifelong_mapping;
namespace conv = lifelong_mapping::ros_conversions;
using Clock = std::chrono::steady_clock;

// A corridor walked to and fro: node k at 0.3 m steps, a loop closure every 20 nodes back to a
// node 200 before (as the ring corridor of docs/design.md's review).
void AddNode(pose_graph::PoseGraph* g, pose_graph::NodeId id) {
  pose_graph::Node node;
  node.id = id;
  node.session = 1;
  node.stamp = 0.6 * static_cast<double>(id);
  node.pose = geometry::Pose2(0.3 * static_cast<double>(id % 1000), 0.01 * static_cast<double>(id / 1000), 0.0);
  g->AddNode(node);
  auto edge = [&](pose_graph::NodeId from, pose_graph::EdgeType type) {
    pose_graph::Edge e;
    e.from = from;
    e.to = id;
    e.measurement = geometry::Between(g->node(from).pose, node.pose);
    e.information = Eigen::Vector3d(400.0, 400.0, 10000.0).asDiagonal();
    e.type = type;
    g->AddEdge(e);
  };
  if (id > 0) edge(id - 1, pose_graph::EdgeType::kOdometry);
  if (id >= 200 && id % 20 == 0) edge(id - 200, pose_graph::EdgeType::kLoopClosure);
}

template <typename Message>
Message RoundTrip(const Message& message, size_t* bytes) {
  const uint32_t size = ros::serialization::serializationLength(message);
  std::vector<uint8_t> buffer(size);
  ros::serialization::OStream out(buffer.data(), size);
  ros::serialization::serialize(out, message);
  Message back;
  ros::serialization::IStream in(buffer.data(), size);
  ros::serialization::deserialize(in, back);
  *bytes = size;
  return back;
}

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "-h" || std::string(argv[i]) == "--help") {
      std::printf("bench_graph_messages: times the SLAM graph's messages (whole graph and changes) for graphs of N nodes\n"
                  "usage: bench_graph_messages [N...]   (default 1000 10000 50000 144000)\n");
      return 0;
    }
  }
  std::vector<long> sizes;
  for (int i = 1; i < argc; ++i) {
    char* end = nullptr;
    const long n = std::strtol(argv[i], &end, 10);
    if (end == argv[i] || *end != '\0' || n < 2 || n > 10000000) {
      std::fprintf(stderr, "bench_graph_messages: '%s' is not a node count in [2, 10000000]\nusage: bench_graph_messages [N...]\n", argv[i]);
      return 2;
    }
    sizes.push_back(n);
  }
  if (sizes.empty()) sizes = {1000, 10000, 50000, 144000};
  for (long n : sizes) {
    pose_graph::PoseGraph graph;
    for (pose_graph::NodeId id = 0; id < n; ++id) AddNode(&graph, id);
    // The whole graph, as one keyframe sent it: built, sent, rebuilt.
    size_t whole_bytes = 0;
    Clock::time_point start = Clock::now();
    const pose_graph::PoseGraph rebuilt =
        conv::FromPoseGraphMsg(RoundTrip(conv::ToPoseGraphMsg(graph, "map", ros::Time(1)), &whole_bytes));
    const double whole_ms = MsSince(start);
    if (rebuilt.NumNodes() != graph.NumNodes()) return 1;
    // A follower in step with the writer.
    pose_graph::GraphDeltaWriter writer(1);
    pose_graph::GraphReplica replica;
    size_t bytes = 0;
    replica.Apply(conv::FromPoseGraphUpdateMsg(RoundTrip(conv::ToPoseGraphUpdateMsg(writer.Next(graph), "map", ros::Time(1), false), &bytes)));
    // Keyframes, one message each: the mean of kKeyframes (one alone would time a reallocation of
    // the graph's arrays now and then, not the message).
    constexpr int kKeyframes = 100;
    size_t keyframe_bytes = 0;
    auto applied = pose_graph::GraphReplica::Result::kApplied;
    double keyframe_ms = 0.0;
    for (int k = 0; k < kKeyframes && applied == pose_graph::GraphReplica::Result::kApplied; ++k) {
      AddNode(&graph, n + k);
      start = Clock::now();
      applied = replica.Apply(conv::FromPoseGraphUpdateMsg(
          RoundTrip(conv::ToPoseGraphUpdateMsg(writer.Next(graph), "map", ros::Time(1), false), &keyframe_bytes)));
      keyframe_ms += MsSince(start) / kKeyframes;
    }
    // An optimization that moved every pose.
    for (const auto& entry : graph.nodes()) graph.mutable_node(entry.first).pose.y += 0.001;
    size_t optimized_bytes = 0;
    start = Clock::now();
    const auto moved = replica.Apply(conv::FromPoseGraphUpdateMsg(
        RoundTrip(conv::ToPoseGraphUpdateMsg(writer.Next(graph), "map", ros::Time(1), false), &optimized_bytes)));
    const double optimized_ms = MsSince(start);
    if (applied != pose_graph::GraphReplica::Result::kApplied || moved != pose_graph::GraphReplica::Result::kApplied ||
        replica.graph().NumNodes() != graph.NumNodes() ||
        replica.graph().node(n + kKeyframes - 1).pose.y != graph.node(n + kKeyframes - 1).pose.y) {
      std::fprintf(stderr, "bench_graph_messages: the replica does not follow the graph\n");
      return 1;
    }
    std::printf("graph_messages nodes=%ld whole_bytes=%zu whole_ms=%.2f keyframe_bytes=%zu keyframe_ms=%.3f "
                "optimized_bytes=%zu optimized_ms=%.2f\n",
                n, whole_bytes, whole_ms, keyframe_bytes, keyframe_ms, optimized_bytes, optimized_ms);
    std::fflush(stdout);
  }
  return 0;
}

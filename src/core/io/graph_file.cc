#include "lifelong_mapping/io/graph_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

namespace lifelong_mapping {
namespace io {
namespace {

using pose_graph::NodeId;

struct RawVertex {
  geometry::Pose2 pose;
  size_t line = 0;
};

struct RawEdge {
  pose_graph::Edge edge;
  size_t line = 0;
};

constexpr size_t kMaxWarnings = 20;

void Warn(GraphFileInfo* info, const std::string& warning) {
  if (info->warnings.size() < kMaxWarnings) info->warnings.push_back(warning);
}

void Expect(const std::vector<std::string_view>& f, size_t count, const std::string& name, size_t line,
            const char* layout) {
  if (f.size() != count) {
    throw ParseError(name, line, std::string(f[0]) + ": expected " + std::to_string(count) + " fields (" + layout +
                                     "), got " + std::to_string(f.size()));
  }
}

}  // namespace

const char* GraphFormatName(GraphFormat format) {
  switch (format) {
    case GraphFormat::kG2o: return "g2o";
    case GraphFormat::kToro: return "toro";
    case GraphFormat::kUnknown: break;
  }
  return "unknown";
}

pose_graph::PoseGraph ReadPoseGraph(std::istream& in, const std::string& name, GraphFileInfo* info_out) {
  GraphFileInfo local_info;
  GraphFileInfo* info = info_out != nullptr ? info_out : &local_info;
  *info = GraphFileInfo();
  std::map<NodeId, RawVertex> vertices;
  std::vector<RawEdge> edges;
  std::map<NodeId, size_t> fixed;  // id → the line of its (first) FIX
  std::string line;
  size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    const auto f = SplitFields(line);
    if (f.empty() || f[0].front() == '#') continue;
    const std::string_view tag = f[0];
    const std::string what(tag);
    const bool g2o_vertex = tag == "VERTEX_SE2", toro_vertex = tag == "VERTEX2";
    const bool g2o_edge = tag == "EDGE_SE2", toro_edge = tag == "EDGE2";
    if (g2o_vertex || toro_vertex) {
      Expect(f, 5, name, n, "id x y theta");
      const NodeId id = ParseInt(f[1], name, n, what + ": id");
      RawVertex v;
      v.pose = geometry::Pose2(ParseDouble(f[2], name, n, what + ": x"), ParseDouble(f[3], name, n, what + ": y"),
                               ParseDouble(f[4], name, n, what + ": theta"));
      v.line = n;
      if (!vertices.emplace(id, v).second) {
        throw ParseError(name, n, what + ": vertex " + std::to_string(id) + " defined twice (first on line " +
                                      std::to_string(vertices[id].line) + ")");
      }
      ++info->vertices_read;
      if (info->format == GraphFormat::kUnknown) info->format = g2o_vertex ? GraphFormat::kG2o : GraphFormat::kToro;
    } else if (g2o_edge || toro_edge) {
      Expect(f, 12, name, n,
             g2o_edge ? "i j dx dy dtheta I11 I12 I13 I22 I23 I33" : "i j dx dy dtheta Ixx Ixy Iyy Itt Ixt Iyt");
      RawEdge e;
      e.line = n;
      e.edge.from = ParseInt(f[1], name, n, what + ": from id");
      e.edge.to = ParseInt(f[2], name, n, what + ": to id");
      if (e.edge.from == e.edge.to) throw ParseError(name, n, what + ": self edge on vertex " + std::to_string(e.edge.from));
      e.edge.measurement = geometry::Pose2(ParseDouble(f[3], name, n, what + ": dx"),
                                           ParseDouble(f[4], name, n, what + ": dy"),
                                           ParseDouble(f[5], name, n, what + ": dtheta"));
      double v[6];
      for (int k = 0; k < 6; ++k) v[k] = ParseDouble(f[6 + k], name, n, what + ": information");
      Eigen::Matrix3d& I = e.edge.information;
      if (g2o_edge) {
        I << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
      } else {  // xx xy yy tt xt yt
        I << v[0], v[1], v[4], v[1], v[2], v[5], v[4], v[5], v[3];
      }
      const NodeId d = e.edge.from - e.edge.to;
      e.edge.type = (d == 1 || d == -1) ? pose_graph::EdgeType::kOdometry : pose_graph::EdgeType::kLoopClosure;
      edges.push_back(e);
      ++info->edges_read;
      if (info->format == GraphFormat::kUnknown) info->format = g2o_edge ? GraphFormat::kG2o : GraphFormat::kToro;
    } else if (tag == "FIX") {
      if (f.size() < 2) throw ParseError(name, n, "FIX: expected at least one vertex id");
      for (size_t k = 1; k < f.size(); ++k) fixed.emplace(ParseInt(f[k], name, n, "FIX: id"), n);
    } else if (tag == "EQUIV") {
      ++info->ignored_equiv;
    } else {
      if (info->ignored_other == 0) Warn(info, name + ":" + std::to_string(n) + ": ignored record type " + what);
      ++info->ignored_other;
    }
  }
  if (in.bad()) throw ParseError(name, n, "read error");
  if (info->ignored_equiv > 0) {
    Warn(info, name + ": ignored " + std::to_string(info->ignored_equiv) + " EQUIV lines (not supported)");
  }

  // Initial poses: the vertex lines, then chained edges for the nodes that have none.
  std::map<NodeId, geometry::Pose2> poses;
  for (const auto& [id, v] : vertices) poses[id] = v.pose;
  std::map<NodeId, std::vector<size_t>> adjacency;
  for (size_t k = 0; k < edges.size(); ++k) {
    adjacency[edges[k].edge.from].push_back(k);
    adjacency[edges[k].edge.to].push_back(k);
  }
  for (const auto& [id, v] : vertices) adjacency[id];
  if (adjacency.empty()) return pose_graph::PoseGraph();
  if (poses.empty()) poses[adjacency.begin()->first] = geometry::Pose2();
  // Places the other end of edge k from a node with a pose; returns that node (or the from/to
  // already placed).
  auto place_other = [&](size_t k, NodeId known) {
    const pose_graph::Edge& e = edges[k].edge;
    if (known == e.from) {
      poses[e.to] = geometry::Compose(poses[e.from], e.measurement);
      return e.to;
    }
    poses[e.from] = geometry::Compose(poses[e.to], geometry::Inverse(e.measurement));
    return e.from;
  };
  const size_t known_before = poses.size();
  // 1. Odometry chain along consecutive ids.
  for (const auto& [id, incident] : adjacency) {
    if (poses.count(id) || !poses.count(id - 1)) continue;
    for (size_t k : incident) {
      const pose_graph::Edge& e = edges[k].edge;
      if ((e.from == id - 1 && e.to == id) || (e.from == id && e.to == id - 1)) {
        place_other(k, id - 1);
        break;
      }
    }
  }
  // 2. Breadth-first over all edges for what is left.
  std::deque<NodeId> queue;
  for (const auto& [id, pose] : poses) queue.push_back(id);
  while (!queue.empty()) {
    const NodeId id = queue.front();
    queue.pop_front();
    for (size_t k : adjacency[id]) {
      const pose_graph::Edge& e = edges[k].edge;
      const NodeId other = e.from == id ? e.to : e.from;
      if (poses.count(other)) continue;
      place_other(k, id);
      queue.push_back(other);
    }
  }
  info->initialized_from_edges = poses.size() - known_before + (vertices.empty() ? 1 : 0);
  for (const RawEdge& e : edges) {
    for (NodeId id : {e.edge.from, e.edge.to}) {
      if (!poses.count(id)) {
        throw ParseError(name, e.line, "edge names vertex " + std::to_string(id) +
                                           ", which has no vertex line and is not connected to any vertex");
      }
    }
  }
  for (const auto& [id, line] : fixed) {
    if (!poses.count(id)) throw ParseError(name, line, "FIX names unknown vertex " + std::to_string(id));
  }

  pose_graph::PoseGraph graph;
  bool first = true;
  for (const auto& [id, pose] : poses) {
    pose_graph::Node node;
    node.id = id;
    node.pose = pose;
    node.fixed = first || fixed.count(id) > 0;
    first = false;
    graph.AddNode(node);
  }
  for (const RawEdge& e : edges) {
    try {
      graph.AddEdge(e.edge);
    } catch (const std::invalid_argument& error) {
      throw ParseError(name, e.line, error.what());
    }
  }
  return graph;
}

pose_graph::PoseGraph ReadPoseGraph(const std::string& path, GraphFileInfo* info) {
  RequireNotDirectory(path);
  std::ifstream in(path);
  if (!in) throw ParseError(path, 0, std::string("cannot open: ") + std::strerror(errno));
  return ReadPoseGraph(in, path, info);
}

void WriteG2o(const std::string& path, const pose_graph::PoseGraph& graph) {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (out == nullptr) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  for (const auto& [id, node] : graph.nodes()) {
    std::fprintf(out, "VERTEX_SE2 %lld %.17g %.17g %.17g\n", static_cast<long long>(id), node.pose.x, node.pose.y,
                 node.pose.theta);
  }
  for (const auto& [id, node] : graph.nodes()) {
    if (node.fixed) std::fprintf(out, "FIX %lld\n", static_cast<long long>(id));
  }
  for (const pose_graph::Edge& e : graph.edges()) {
    const Eigen::Matrix3d& I = e.information;
    std::fprintf(out, "EDGE_SE2 %lld %lld %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                 static_cast<long long>(e.from), static_cast<long long>(e.to), e.measurement.x, e.measurement.y,
                 e.measurement.theta, I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2));
  }
  const bool failed = std::ferror(out) != 0;
  if (std::fclose(out) != 0 || failed) throw std::runtime_error(path + ": write failed");
}

}  // namespace io
}  // namespace lifelong_mapping

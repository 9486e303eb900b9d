// Readers of 2D pose-graph files into pose_graph::PoseGraph, and a g2o writer: g2o
// (VERTEX_SE2 / EDGE_SE2 / FIX) and TORO (VERTEX2 / EDGE2 / EQUIV), the formats of the public
// benchmark graphs (SE-Sync, Carlone, HOG-Man/TORO) the optimizer is measured on.
#ifndef LIFELONG_MAPPING_IO_GRAPH_FILE_H_
#define LIFELONG_MAPPING_IO_GRAPH_FILE_H_

#include <cstddef>
#include <istream>
#include <string>
#include <vector>

#include "lifelong_mapping/io/parse_error.h"
#include "lifelong_mapping/pose_graph/pose_graph.h"

namespace lifelong_mapping {
namespace io {

enum class GraphFormat { kUnknown, kG2o, kToro };
const char* GraphFormatName(GraphFormat format);

// What a read found besides the graph itself.
struct GraphFileInfo {
  GraphFormat format = GraphFormat::kUnknown;  // from the first vertex/edge record
  size_t vertices_read = 0;                    // VERTEX_SE2 / VERTEX2 lines
  size_t edges_read = 0;
  size_t initialized_from_edges = 0;           // nodes without a vertex line, placed by chaining edges
  size_t ignored_equiv = 0;                    // TORO EQUIV lines (not supported, ignored)
  size_t ignored_other = 0;                    // lines of other record types (e.g. landmarks)
  std::vector<std::string> warnings;
};

// Reads a g2o or TORO file (detected from its records; both kinds of lines may even be mixed).
//   g2o:  VERTEX_SE2 id x y theta;  EDGE_SE2 i j dx dy dtheta I11 I12 I13 I22 I23 I33 (upper
//         triangle of the information, row-major);  FIX id.
//   TORO: VERTEX2 id x y theta;  EDGE2 i j dx dy dtheta Ixx Ixy Iyy Itt Ixt Iyt;  EQUIV (ignored).
// Nodes named only by edges (files without vertices, like SE-Sync's CSAIL and manhattan) are
// initialized by chaining edges from the nodes that have a pose: first along consecutive ids
// (odometry), then breadth-first over all edges; in a file without any vertex line the smallest
// id is put at the origin. Edge type: kOdometry if |i - j| == 1, else kLoopClosure. The smallest id and
// every FIX id are fixed. Throws ParseError naming the line for a malformed line, a duplicate
// vertex, a self edge or an information matrix that is not positive definite, and for an edge
// whose nodes cannot be given a pose (a component without any vertex line).
pose_graph::PoseGraph ReadPoseGraph(const std::string& path, GraphFileInfo* info = nullptr);
// The same from a stream; `name` is used in error messages.
pose_graph::PoseGraph ReadPoseGraph(std::istream& in, const std::string& name, GraphFileInfo* info = nullptr);

// Writes the graph as g2o (VERTEX_SE2, FIX for fixed nodes, EDGE_SE2) with round-trip precision.
// Throws std::runtime_error if the file cannot be written.
void WriteG2o(const std::string& path, const pose_graph::PoseGraph& graph);

}  // namespace io
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_IO_GRAPH_FILE_H_

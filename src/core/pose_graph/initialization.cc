#include "lifelong_mapping/pose_graph/initialization.h"

#include <Eigen/LU>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <cmath>
#include <map>
#include <vector>

namespace lifelong_mapping {
namespace pose_graph {
namespace {

// Column block (2 columns) of every non-fixed node; fixed nodes (or the smallest id, if none is
// fixed) are constants.
struct Unknowns {
  std::map<NodeId, int> block;  // node -> first column
  int columns = 0;
  bool IsKnown(NodeId id) const { return block.count(id) == 0; }
};

Unknowns MakeUnknowns(const PoseGraph& graph) {
  Unknowns u;
  bool any_fixed = false;
  for (const auto& [id, node] : graph.nodes()) any_fixed |= node.fixed;
  bool first = true;
  for (const auto& [id, node] : graph.nodes()) {
    const bool anchor = node.fixed || (!any_fixed && first);
    first = false;
    if (anchor) continue;
    u.block[id] = u.columns;
    u.columns += 2;
  }
  return u;
}

// Solves min Σ_e w_e ‖x_j − M_e x_i − c_e‖² over the unknown 2-vectors x (known ones are given by
// `known`). Returns false if the normal equations are singular.
struct LinearTerm {
  NodeId i, j;
  Eigen::Matrix2d M;
  Eigen::Vector2d c;
  double w;
};

bool SolveLinear(const Unknowns& u, const std::vector<LinearTerm>& terms,
                 const std::map<NodeId, Eigen::Vector2d>& known, std::map<NodeId, Eigen::Vector2d>* solution) {
  if (u.columns == 0) return true;
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(terms.size()) * 2);
  triplets.reserve(terms.size() * 6);
  for (size_t k = 0; k < terms.size(); ++k) {
    const LinearTerm& t = terms[k];
    const double s = std::sqrt(t.w);
    const int row = static_cast<int>(2 * k);
    // residual = A x − b with A x = s (x_j − M x_i) over the unknowns.
    Eigen::Vector2d rhs = s * t.c;
    if (u.IsKnown(t.j)) {
      rhs -= s * known.at(t.j);
    } else {
      const int col = u.block.at(t.j);
      triplets.emplace_back(row, col, s);
      triplets.emplace_back(row + 1, col + 1, s);
    }
    if (u.IsKnown(t.i)) {
      rhs += s * t.M * known.at(t.i);
    } else {
      const int col = u.block.at(t.i);
      for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 2; ++c) triplets.emplace_back(row + r, col + c, -s * t.M(r, c));
    }
    b.segment<2>(row) = rhs;
  }
  Eigen::SparseMatrix<double> A(static_cast<Eigen::Index>(terms.size()) * 2, u.columns);
  A.setFromTriplets(triplets.begin(), triplets.end());
  const Eigen::SparseMatrix<double> H = A.transpose() * A;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(H);
  if (solver.info() != Eigen::Success) return false;
  const Eigen::VectorXd x = solver.solve(A.transpose() * b);
  if (solver.info() != Eigen::Success || !x.allFinite()) return false;
  for (const auto& [id, col] : u.block) (*solution)[id] = x.segment<2>(col);
  return true;
}

Eigen::Matrix2d Rotation(double theta) {
  Eigen::Matrix2d r;
  r << std::cos(theta), -std::sin(theta), std::sin(theta), std::cos(theta);
  return r;
}

// Rotations by the chordal relaxation: unit complex numbers r = (cos θ, sin θ) with
// r_j ≈ r_i · e^{iθ_ij}, i.e. r_j ≈ Rot(θ_ij) r_i, then projected onto the unit circle.
bool SolveRotations(const PoseGraph& graph, const Unknowns& u, std::map<NodeId, double>* thetas) {
  std::map<NodeId, Eigen::Vector2d> known, solution;
  for (const auto& [id, node] : graph.nodes()) {
    if (u.IsKnown(id)) known[id] = Eigen::Vector2d(std::cos(node.pose.theta), std::sin(node.pose.theta));
  }
  std::vector<LinearTerm> terms;
  terms.reserve(graph.edges().size());
  for (const Edge& e : graph.edges()) {
    terms.push_back({e.from, e.to, Rotation(e.measurement.theta), Eigen::Vector2d::Zero(), e.information(2, 2)});
  }
  if (!SolveLinear(u, terms, known, &solution)) return false;
  for (const auto& [id, node] : graph.nodes()) (*thetas)[id] = node.pose.theta;
  for (const auto& [id, r] : solution) {
    if (r.norm() < 1e-12) return false;
    (*thetas)[id] = std::atan2(r.y(), r.x());
  }
  return true;
}

bool SolveTranslations(const PoseGraph& graph, const Unknowns& u, const std::map<NodeId, double>& thetas,
                       std::map<NodeId, Eigen::Vector2d>* translations) {
  std::map<NodeId, Eigen::Vector2d> known;
  for (const auto& [id, node] : graph.nodes()) {
    if (u.IsKnown(id)) known[id] = node.pose.translation();
  }
  std::vector<LinearTerm> terms;
  terms.reserve(graph.edges().size());
  for (const Edge& e : graph.edges()) {
    const double tau = 2.0 / e.information.topLeftCorner<2, 2>().inverse().trace();
    terms.push_back({e.from, e.to, Eigen::Matrix2d::Identity(),
                     Rotation(thetas.at(e.from)) * e.measurement.translation(), tau});
  }
  *translations = known;
  return SolveLinear(u, terms, known, translations);
}

}  // namespace

bool InitializeChordalRotations(PoseGraph* graph) {
  const Unknowns u = MakeUnknowns(*graph);
  std::map<NodeId, double> thetas;
  if (!SolveRotations(*graph, u, &thetas)) return false;
  for (const auto& [id, theta] : thetas) {
    Node& node = graph->mutable_node(id);
    node.pose = geometry::Pose2(node.pose.x, node.pose.y, theta);
  }
  return true;
}

bool InitializeChordal(PoseGraph* graph) {
  const Unknowns u = MakeUnknowns(*graph);
  std::map<NodeId, double> thetas;
  if (!SolveRotations(*graph, u, &thetas)) return false;
  std::map<NodeId, Eigen::Vector2d> translations;
  if (!SolveTranslations(*graph, u, thetas, &translations)) return false;
  for (const auto& [id, theta] : thetas) {
    const Eigen::Vector2d& t = translations.at(id);
    graph->mutable_node(id).pose = geometry::Pose2(t.x(), t.y(), theta);
  }
  return true;
}

}  // namespace pose_graph
}  // namespace lifelong_mapping

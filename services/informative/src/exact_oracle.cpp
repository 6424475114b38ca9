#include "rimp/informative/exact_oracle.hpp"

#include "rimp/estimation/spd.hpp"

#include <limits>

namespace rimp::informative {
namespace {

struct OracleNode {
  int cell;
  double cost;
  double det;
  Eigen::MatrixXd sigma;  // the component covariance (2x2 on the fast path)
  int depth;
  bool dominated{false};
};

bool dominates(const OracleNode& a, const OracleNode& b) {
  return a.cost <= b.cost + 1e-12 &&
         estimation::isLoewnerLessEqual(a.sigma, b.sigma, 1e-12 * std::max(1e-300, b.sigma.trace()));
}

}  // namespace

OracleResult solveExactly(const PlanningContext& context, long max_nodes) {
  OracleResult result;
  if (!context.infeasibility().empty()) return result;
  const Lattice& lattice = context.lattice();
  const double eps = context.request().eps;
  const int inputs = context.request().params.allow_stay ? 9 : 8;
  double best = std::numeric_limits<double>::infinity();

  const auto bound = [&](const OracleNode& n) { return context.lowerBound(n.cell, n.cost, n.det); };

  std::vector<OracleNode> nodes;
  std::vector<std::vector<int>> archive(static_cast<std::size_t>(lattice.cellCount()));
  const auto insert = [&](OracleNode&& n) -> int {
    for (int m : archive[n.cell])
      if (!nodes[m].dominated && dominates(nodes[m], n)) return -1;
    for (int m : archive[n.cell])
      if (!nodes[m].dominated && dominates(n, nodes[m])) nodes[m].dominated = true;
    nodes.push_back(std::move(n));
    archive[nodes.back().cell].push_back(static_cast<int>(nodes.size()) - 1);
    return static_cast<int>(nodes.size()) - 1;
  };

  OracleNode root{lattice.originIndex(), 0.0, 0.0, context.rootCovariance(), 0};
  root.det = root.sigma.topLeftCorner<2, 2>().determinant();
  root.cost = root.det;
  if (root.det <= eps) {
    result.feasible = true;
    result.cost = root.cost;
    result.nodes = 1;
    return result;
  }
  std::vector<int> frontier{insert(std::move(root))};
  while (!frontier.empty()) {
    std::vector<int> next;
    for (int id : frontier) {
      if (nodes[id].dominated || bound(nodes[id]) >= best - 1e-12) continue;
      const int cell = nodes[id].cell;
      for (int u = 0; u < inputs; ++u) {
        if (!lattice.isMoveFree(cell, u)) continue;
        const int to = lattice.neighbour(cell, u);
        OracleNode child{to, 0.0, 0.0, {}, nodes[id].depth + 1};
        if (context.blockPath()) {
          child.sigma = context.stepBlock(to, nodes[id].sigma.topLeftCorner<2, 2>());
        } else {
          child.sigma = context.stepComponent(to, nodes[id].sigma);
        }
        child.det = child.sigma.topLeftCorner<2, 2>().determinant();
        child.cost = nodes[id].cost + child.det;
        ++result.nodes;
        if (child.det <= eps) {
          if (child.cost < best) {
            best = child.cost;
            result.moves = child.depth;
          }
          continue;
        }
        if (bound(child) >= best - 1e-12) continue;
        const int added = insert(std::move(child));
        if (added >= 0) next.push_back(added);
      }
      if (result.nodes > max_nodes) {
        result.complete = false;
        next.clear();
        break;
      }
    }
    frontier.swap(next);
  }
  result.feasible = best < std::numeric_limits<double>::infinity();
  result.cost = best;
  return result;
}

}  // namespace rimp::informative

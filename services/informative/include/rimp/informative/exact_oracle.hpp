// Exact optimum of problem (2) on the lattice, by exhaustive layered search over (cell, Sigma)
// with the same exact pruning as the tree (dominance within a cell across all layers, branch and
// bound). Exponential in the worst case: for small maps, tests and benchmarks only.
#pragma once

#include "rimp/informative/planning_context.hpp"

namespace rimp::informative {

struct OracleResult {
  bool feasible{false};   ///< a solution exists (within the node cap)
  bool complete{true};    ///< false when max_nodes was hit: then `cost` is only an upper bound
  double cost{0.0};       ///< J* (when feasible)
  int moves{0};           ///< F of the optimal path
  long nodes{0};          ///< nodes generated
};

OracleResult solveExactly(const PlanningContext& context, long max_nodes = 2'000'000);

}  // namespace rimp::informative

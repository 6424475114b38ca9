// The informative planner's interface: PlanRequest -> PlanResult (STYLE.md: the service's
// main.cpp only wires DDS to this).
#pragma once

#include "rimp/informative/information_tree.hpp"
#include "rimp/informative/plan_request.hpp"

#include <atomic>
#include <memory>

namespace rimp::informative {

/// Routes OMPL's log output into spdlog (idempotent).
void installOmplSpdlogHandler();

class InformativePlanner {
 public:
  InformativePlanner();

  /// Plans for request.object_id. Returns found, infeasible (fail-fast checks, an exhausted
  /// tree, or no solution within the budget: the reason says which), invalid_request (with
  /// every problem), or interrupted (by interrupt() or *external_stop; the best path so far, if
  /// any, is still returned). Never throws for a bad request.
  PlanResult plan(const PlanRequest& request, const std::atomic<bool>* external_stop = nullptr);

  /// Asks a running plan() to stop at its next iteration (thread-safe): a newer request.
  void interrupt() { stop_.store(true); }

  /// The tree of the last call (for export), or nullptr.
  std::shared_ptr<const InformationTree> lastTree() const { return tree_; }

 private:
  std::atomic<bool> stop_{false};
  std::shared_ptr<InformationTree> tree_;
};

}  // namespace rimp::informative

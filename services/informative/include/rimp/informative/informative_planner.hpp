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

  /// A map update (rt/rimp/map): the collision map kept between requests is grown to it (new
  /// obstacles only; the clearance tiles near them are marked stale) or rebuilt. `precompute`
  /// also computes every clearance tile now; by default they are computed when a request needs
  /// them (measured on the rotation: pre-computing on every update of the reactive layer's map
  /// cost rimp-informative about 90 us of CPU per sim step, more than it saves).
  /// Not thread-safe against plan(): call it from the planning thread. Returns false (keeping
  /// nothing) for a map with non-finite numbers, a polygon of fewer than 3 vertices or a
  /// non-positive disk radius.
  bool updateMap(const PlanningMap& map, bool precompute = false);
  /// The collision map for `map`: the kept one when it holds the same map, grown when `map`
  /// extends it, else a new one (kept from then on).
  std::shared_ptr<CollisionMap> collisionMapFor(const PlanningMap& map);

  /// Of the last plan(): set-up (validation, planning context, tree set-up) and search [s].
  double lastSetupSeconds() const { return setup_seconds_; }
  double lastSearchSeconds() const { return search_seconds_; }

 private:
  std::atomic<bool> stop_{false};
  std::shared_ptr<InformationTree> tree_;
  std::shared_ptr<CollisionMap> map_;
  double setup_seconds_{0.0};
  double search_seconds_{0.0};
};

}  // namespace rimp::informative

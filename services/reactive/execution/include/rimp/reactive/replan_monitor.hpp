// The replanning conditions of paper §V-B, checked at each informative waypoint w(k) after the
// Kalman update, and ours (no progress, not localized at x*): each firing carries the values and
// thresholds it compared, and is logged with them.
#pragma once

#include "rimp/plan/plan_request.hpp"
#include "rimp/reactive/belief_tracker.hpp"
#include "rimp/reactive/execution_types.hpp"

#include <functional>
#include <optional>
#include <string>

namespace rimp::reactive {

struct ReplanFiring {
  PlanReason reason{PlanReason::Initial};
  double value{0.0};      ///< what was measured (det Sigma, |mu - mu_offline|, skipped waypoints, ...)
  double threshold{0.0};  ///< what it was compared against
  std::string message;    ///< the comparison in words, as logged
};

class ReplanMonitor {
 public:
  explicit ReplanMonitor(const scenario::Thresholds& thresholds) : th_(thresholds) {}

  /// At w(k) (index k of the plan): (ii) |mu_online - mu_offline| > eps_mu is checked first
  /// (when the mean has left the plan's, the plan's covariance was predicted at the wrong place
  /// too, so (ii) is the cause of both), then (i) det Sigma_online > det Sigma_offline + eps_sigma,
  /// then (iii) w(k+1) inside an obstacle sensed since the plan (`next_in_obstacle`, asked only
  /// when (i) and (ii) hold back and w(k+1) is a waypoint, not x*).
  std::optional<ReplanFiring> atWaypoint(std::size_t k, const ObjectBeliefState& online,
                                         const plan::PlannedWaypoint& w, const Vec2& next, bool next_is_waypoint,
                                         const std::function<bool(const Vec2&)>& next_in_obstacle) const;

  /// At x*: grasping is unsafe while det Sigma_i > eps (paper §II-B).
  std::optional<ReplanFiring> atGraspPoint(const ObjectBeliefState& online) const;

  /// More than `limit` waypoints skipped as unreachable since the last plan.
  std::optional<ReplanFiring> afterSkipping(int skipped, int limit, double stall_time) const;

 private:
  scenario::Thresholds th_;
};

}  // namespace rimp::reactive

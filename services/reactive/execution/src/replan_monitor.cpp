#include "rimp/reactive/replan_monitor.hpp"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

namespace rimp::reactive {

std::optional<ReplanFiring> ReplanMonitor::atWaypoint(std::size_t k, const ObjectBeliefState& online,
                                                      const plan::PlannedWaypoint& w, const Vec2& next,
                                                      bool next_is_waypoint,
                                                      const std::function<bool(const Vec2&)>& next_in_obstacle) const {
  const double det_online = online.covariance.determinant();
  const double deviation = (online.mean - w.mu_offline).norm();
  ReplanFiring f;
  if (deviation > th_.eps_mu) {
    f = {PlanReason::MeanDeviation, deviation, th_.eps_mu,
         fmt::format("replan (ii) at w({}): |mu_online - mu_offline| = {:.3f} m > eps_mu = {:.2f} m", k, deviation,
                     th_.eps_mu)};
  } else if (det_online > w.det_sigma_offline + th_.eps_sigma) {
    f = {PlanReason::Uncertainty, det_online, w.det_sigma_offline + th_.eps_sigma,
         fmt::format("replan (i) at w({}): det Sigma_online = {:.4g} > det Sigma_offline = {:.4g} + {:.1g}", k,
                     det_online, w.det_sigma_offline, th_.eps_sigma)};
  } else if (next_is_waypoint && next_in_obstacle && next_in_obstacle(next)) {
    f = {PlanReason::WaypointInObstacle, 1.0, 0.0,
         fmt::format("replan (iii) at w({}): w({}) = {} lies in an obstacle sensed since the plan", k, k + 1,
                     geometry::toString(next))};
  } else {
    return std::nullopt;
  }
  spdlog::info("reactive: {}", f.message);
  return f;
}

std::optional<ReplanFiring> ReplanMonitor::atGraspPoint(const ObjectBeliefState& online) const {
  const double det = online.covariance.determinant();
  if (det <= th_.eps) return std::nullopt;
  ReplanFiring f{PlanReason::Uncertainty, det, th_.eps,
                 fmt::format("at x* with det Sigma_{} = {:.3g} > eps = {:.3g}: replanning", online.id, det, th_.eps)};
  spdlog::info("reactive: {}", f.message);
  return f;
}

std::optional<ReplanFiring> ReplanMonitor::afterSkipping(int skipped, int limit, double stall_time) const {
  if (skipped <= limit) return std::nullopt;
  ReplanFiring f{PlanReason::Stalled, static_cast<double>(skipped), static_cast<double>(limit),
                 fmt::format("no progress for {:.0f} s at {} waypoints (more than {} skipped): replanning", stall_time,
                             skipped, limit)};
  spdlog::info("reactive: {}", f.message);
  return f;
}

}  // namespace rimp::reactive

#include "convert.hpp"

#include "rimp/dds/convert.hpp"

namespace rimp::informative_app {

informative::PlanRequest fromMsg(const msg::PlanRequest& m, const scenario::Knowledge& knowledge) {
  informative::PlanRequest r;
  r.object_id = m.object_id();
  r.start.position = dds::fromMsg(m.start());
  r.start.psi = 0.0;
  for (const auto& p : m.priors()) {
    informative::PriorObject o;
    o.id = p.object_id();
    o.radius = p.radius();
    o.mean = dds::fromMsg(p.mean());
    o.covariance = dds::fromRowMajor(p.covariance());
    r.objects.push_back(o);
  }
  r.map = fromMsg(m.world_map());
  r.robot_radius = m.robot_radius();
  r.sensor = knowledge.sensor;
  r.eps = knowledge.thresholds.eps;
  r.params = knowledge.planner;
  // A distinct, reproducible stream per request: the same run replans the same way.
  r.params.seed = knowledge.planner.seed + m.request_id();
  return r;
}

informative::PlanningMap fromMsg(const msg::MapSnapshot& m) {
  informative::PlanningMap map;
  map.boundary = dds::fromMsg(m.boundary());
  for (const auto& poly : m.polygons()) map.polygons.push_back(dds::fromMsg(poly));
  for (const auto& disk : m.disks()) map.disks.push_back(dds::fromMsg(disk));
  return map;
}

msg::WaypointBundle toMsg(std::uint64_t request_id, int object_id, const informative::PlanResult& result,
                          double setup_seconds) {
  msg::WaypointBundle b;
  b.request_id(request_id);
  b.object_id(object_id);
  switch (result.outcome) {
    case informative::PlanOutcome::found: b.outcome(msg::PLAN_FOUND); break;
    case informative::PlanOutcome::infeasible: b.outcome(msg::PLAN_INFEASIBLE); break;
    case informative::PlanOutcome::invalid_request: b.outcome(msg::PLAN_INVALID_REQUEST); break;
    case informative::PlanOutcome::interrupted: b.outcome(msg::PLAN_INTERRUPTED); break;
  }
  b.reason(result.reason);
  for (const auto& w : result.waypoints) {
    if (w.is_grasp_point) continue;  // x* travels in grasp_point
    msg::Waypoint m;
    m.position(dds::toMsg(w.position));
    m.mu_offline(dds::toMsg(w.mu_offline));
    m.sigma_offline(dds::toRowMajor(w.sigma_offline));
    m.det_sigma_offline(w.det_sigma_offline);
    b.waypoints().push_back(m);
  }
  b.grasp_point(dds::toMsg(result.grasp_point));
  auto& s = b.statistics();
  s.iterations(static_cast<uint64_t>(std::max(0L, result.stats.iterations)));
  s.nodes(static_cast<uint64_t>(std::max(0L, result.stats.nodes)));
  s.time_to_first_solution(result.stats.time_to_first_solution);
  s.planning_time(result.stats.elapsed);
  s.setup_time(setup_seconds);
  s.cost(result.stats.cost);
  return b;
}

}  // namespace rimp::informative_app

#include "convert.hpp"

#include "rimp/dds/convert.hpp"

#include <cmath>

namespace rimp::reactive_app {

std::string checkAction(const msg::SymbolicAction& m, const scenario::Knowledge& knowledge) {
  if (m.action_id() == 0) return "action_id 0 is invalid";
  if (knowledge.object(m.object_id()) == nullptr) {
    return "object " + std::to_string(m.object_id()) + " is not in the scenario";
  }
  if (m.kind() == msg::ACTION_RELEASE_OBJECT) {
    if (knowledge.region(m.region()) == nullptr) return "region '" + m.region() + "' is not in the scenario";
    if (!dds::allFinite(m.target())) return "release target is not finite";
  } else if (m.kind() != msg::ACTION_GRASP_OBJECT) {
    return "unknown action kind " + std::to_string(static_cast<int>(m.kind()));
  }
  return "";
}

reactive::Action fromMsg(const msg::SymbolicAction& m) {
  reactive::Action a;
  a.id = m.action_id();
  a.kind = m.kind() == msg::ACTION_GRASP_OBJECT ? reactive::ActionKind::Grasp : reactive::ActionKind::Release;
  a.object = m.object_id();
  a.region = m.region();
  a.target = dds::fromMsg(m.target());
  return a;
}

plan::PlanResult fromMsg(const msg::WaypointBundle& m) {
  plan::PlanResult r;
  switch (m.outcome()) {
    case msg::PLAN_FOUND: r.outcome = plan::PlanOutcome::found; break;
    case msg::PLAN_INFEASIBLE: r.outcome = plan::PlanOutcome::infeasible; break;
    case msg::PLAN_INVALID_REQUEST: r.outcome = plan::PlanOutcome::invalid_request; break;
    case msg::PLAN_INTERRUPTED: r.outcome = plan::PlanOutcome::interrupted; break;
  }
  r.reason = m.reason();
  for (const auto& w : m.waypoints()) {
    plan::PlannedWaypoint p;
    p.position = dds::fromMsg(w.position());
    p.mu_offline = dds::fromMsg(w.mu_offline());
    p.sigma_offline = dds::fromRowMajor(w.sigma_offline());
    p.det_sigma_offline = w.det_sigma_offline();
    r.waypoints.push_back(p);
  }
  r.grasp_point = dds::fromMsg(m.grasp_point());
  if (r.outcome == plan::PlanOutcome::found) {
    // The contract carries x* apart; the executor expects it as the last waypoint.
    plan::PlannedWaypoint x_star;
    if (!r.waypoints.empty()) x_star = r.waypoints.back();
    x_star.position = r.grasp_point;
    x_star.is_grasp_point = true;
    r.waypoints.push_back(x_star);
  }
  // A bundle with non-finite numbers is a broken planner: refuse it rather than drive on it.
  for (const auto& w : r.waypoints) {
    if (!w.position.allFinite() || !w.mu_offline.allFinite() || !w.sigma_offline.allFinite()) {
      r.outcome = plan::PlanOutcome::invalid_request;
      r.reason = "waypoint bundle holds non-finite numbers";
      r.waypoints.clear();
      break;
    }
  }
  r.stats.cost = m.statistics().cost();
  r.stats.elapsed = m.statistics().planning_time();
  return r;
}

reactive::StepInput stepInput(const msg::RobotState& state, const msg::LaserScan* scan,
                              const msg::ObjectMeasurements* objects, const msg::ObstacleDetections* obstacles) {
  reactive::StepInput in;
  in.time = state.header().stamp();
  in.pose = dds::fromMsg(state.pose());
  in.held_object = state.held_object();
  if (scan != nullptr && !scan->ranges().empty()) {
    reactive::Scan s;
    s.range_max = scan->range_max();
    s.ranges.reserve(scan->ranges().size());
    s.angles.reserve(scan->ranges().size());
    for (std::size_t j = 0; j < scan->ranges().size(); ++j) {
      s.ranges.push_back(scan->ranges()[j]);
      s.angles.push_back(static_cast<double>(scan->angle_min()) + static_cast<double>(j) * scan->angle_increment());
    }
    in.scan = s;
  }
  // A frame of another step was taken from another pose: its silence is no miss.
  in.camera_frame = objects != nullptr && objects->step() == state.step();
  if (objects != nullptr) {
    for (const auto& m : objects->measurements()) {
      if (!dds::allFinite(m.y()) || !dds::allFinite(m.covariance())) continue;  // never fuse NaN
      in.camera.push_back({m.object_id(), dds::fromMsg(m.y()), dds::fromRowMajor(m.covariance())});
    }
  }
  if (obstacles != nullptr) {
    for (const auto& p : obstacles->polygons()) in.recognized.push_back({p.name(), dds::fromMsg(p)});
  }
  return in;
}

msg::PlanRequest toMsg(const reactive::PlanRequestOut& r) {
  msg::PlanRequest m;
  m.request_id(r.request_id);
  m.object_id(r.request.object_id);
  m.start(dds::toMsg(r.request.start.position));
  m.robot_radius(r.request.robot_radius);
  for (const auto& o : r.request.objects) {
    msg::ObjectPrior p;
    p.object_id(o.id);
    p.radius(o.radius);
    p.mean(dds::toMsg(o.mean));
    p.covariance(dds::toRowMajor(o.covariance));
    m.priors().push_back(p);
  }
  m.world_map(toMsg(r.request.map, 0).world_map());
  switch (r.reason) {
    case reactive::PlanReason::Initial: m.reason(msg::PLAN_INITIAL); break;
    case reactive::PlanReason::Uncertainty: m.reason(msg::PLAN_UNCERTAINTY); break;
    case reactive::PlanReason::MeanDeviation: m.reason(msg::PLAN_MEAN_DEVIATION); break;
    case reactive::PlanReason::WaypointInObstacle: m.reason(msg::PLAN_WAYPOINT_IN_OBSTACLE); break;
    case reactive::PlanReason::FixMode: m.reason(msg::PLAN_FIX_MODE); break;
    case reactive::PlanReason::Stalled: m.reason(msg::PLAN_STALLED); break;
  }
  return m;
}

msg::GripperCommand toMsg(const reactive::GripperRequestOut& g) {
  msg::GripperCommand m;
  m.command_id(g.command_id);
  m.action(g.grasp ? msg::GRIPPER_GRASP : msg::GRIPPER_RELEASE);
  m.object_id(g.object);
  return m;
}

msg::ActionResult toMsg(const reactive::ActionOutcome& o) {
  msg::ActionResult m;
  m.action_id(o.action_id);
  m.outcome(o.succeeded ? msg::OUTCOME_SUCCEEDED : msg::OUTCOME_FAILED);
  switch (o.reason) {
    case reactive::FailureReason::None: m.reason(msg::FAILURE_NONE); break;
    case reactive::FailureReason::Unreachable: m.reason(msg::FAILURE_UNREACHABLE); break;
    case reactive::FailureReason::CannotLocalize: m.reason(msg::FAILURE_CANNOT_LOCALIZE); break;
    case reactive::FailureReason::Blocked: m.reason(msg::FAILURE_BLOCKED); break;
    case reactive::FailureReason::NoPlan: m.reason(msg::FAILURE_NO_PLAN); break;
    case reactive::FailureReason::Gripper: m.reason(msg::FAILURE_GRIPPER); break;
    case reactive::FailureReason::Aborted: m.reason(msg::FAILURE_ABORTED); break;
  }
  m.message(o.message);
  return m;
}

msg::ObjectBelief toMsg(const reactive::ObjectBeliefState& b) {
  msg::ObjectBelief m;
  m.object_id(b.id);
  m.mean(dds::toMsg(b.mean));
  m.covariance(dds::toRowMajor(b.covariance));
  m.det_covariance(b.covariance.determinant());
  m.localized(b.localized);
  m.held(b.held);
  m.placed(b.placed);
  return m;
}

msg::MapUpdate toMsg(const plan::PlanningMap& map, std::uint64_t revision) {
  msg::MapUpdate m;
  m.world_map().revision(revision);
  m.world_map().boundary(dds::toMsg(map.boundary, "boundary"));
  for (const auto& p : map.polygons) m.world_map().polygons().push_back(dds::toMsg(p));
  for (const auto& d : map.disks) m.world_map().disks().push_back(dds::toMsg(d));
  return m;
}

}  // namespace rimp::reactive_app

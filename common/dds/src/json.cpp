#include "rimp/dds/json.hpp"

#include <cmath>
#include <cstdint>

namespace rimp::dds {
namespace {

using nlohmann::json;

// JSON has no NaN or infinity: write null so a reader sees "not a number" instead of a parse error.
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json matrix(const std::array<double, 4>& a) {
  return json::array({number(a[0]), number(a[1]), number(a[2]), number(a[3])});
}

// Every string of a message through validUtf8: JSON text is UTF-8, and nlohmann's dump() throws
// (type_error.316) on anything else, which made `rimp echo` and `rimp record` exit on one bad
// string from a peer.
json str(const std::string& s) { return json(validUtf8(s)); }

template <class Seq>
json list(const Seq& items) {
  json out = json::array();
  for (const auto& item : items) out.push_back(toJson(item));
  return out;
}

}  // namespace

std::string validUtf8(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const std::size_t n = s.size();
  std::size_t i = 0;
  while (i < n) {
    const unsigned char c = p[i];
    std::size_t len = 0;
    std::uint32_t code = 0;
    if (c < 0x80) {
      out.push_back(static_cast<char>(c));
      ++i;
      continue;
    } else if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
      code = c & 0x1Fu;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      code = c & 0x0Fu;
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      code = c & 0x07u;
    }
    bool ok = len > 0 && i + len <= n;
    for (std::size_t k = 1; ok && k < len; ++k) {
      if ((p[i + k] & 0xC0u) != 0x80u) ok = false;
      code = (code << 6) | (p[i + k] & 0x3Fu);
    }
    // Overlong forms, UTF-16 surrogates and code points past U+10FFFF are not UTF-8 either.
    if (ok && ((len == 3 && code < 0x800) || (len == 4 && (code < 0x10000 || code > 0x10FFFF)) ||
               (code >= 0xD800 && code <= 0xDFFF)))
      ok = false;
    if (ok) {
      out.append(s, i, len);
      i += len;
    } else {
      out += "\xEF\xBF\xBD";  // U+FFFD REPLACEMENT CHARACTER, one per offending byte
      ++i;
    }
  }
  return out;
}

const char* toString(msg::GripperState v) {
  return v == msg::GRIPPER_OPEN ? "GRIPPER_OPEN" : v == msg::GRIPPER_CLOSED ? "GRIPPER_CLOSED" : "?";
}
const char* toString(msg::GripperAction v) {
  return v == msg::GRIPPER_GRASP ? "GRIPPER_GRASP" : v == msg::GRIPPER_RELEASE ? "GRIPPER_RELEASE" : "?";
}
const char* toString(msg::ClockMode v) {
  return v == msg::CLOCK_MODE_LOCKSTEP ? "CLOCK_MODE_LOCKSTEP"
         : v == msg::CLOCK_MODE_REALTIME ? "CLOCK_MODE_REALTIME" : "?";
}
const char* toString(msg::ActionKind v) {
  return v == msg::ACTION_GRASP_OBJECT ? "ACTION_GRASP_OBJECT"
         : v == msg::ACTION_RELEASE_OBJECT ? "ACTION_RELEASE_OBJECT" : "?";
}
const char* toString(msg::ActionOutcome v) {
  return v == msg::OUTCOME_SUCCEEDED ? "OUTCOME_SUCCEEDED" : v == msg::OUTCOME_FAILED ? "OUTCOME_FAILED" : "?";
}
const char* toString(msg::FailureReason v) {
  switch (v) {
    case msg::FAILURE_NONE: return "FAILURE_NONE";
    case msg::FAILURE_UNREACHABLE: return "FAILURE_UNREACHABLE";
    case msg::FAILURE_CANNOT_LOCALIZE: return "FAILURE_CANNOT_LOCALIZE";
    case msg::FAILURE_BLOCKED: return "FAILURE_BLOCKED";
    case msg::FAILURE_NO_PLAN: return "FAILURE_NO_PLAN";
    case msg::FAILURE_GRIPPER: return "FAILURE_GRIPPER";
    case msg::FAILURE_ABORTED: return "FAILURE_ABORTED";
    case msg::FAILURE_INVALID_ACTION: return "FAILURE_INVALID_ACTION";
  }
  return "?";
}
const char* toString(msg::TaskPhase v) {
  switch (v) {
    case msg::TASK_STARTING: return "TASK_STARTING";
    case msg::TASK_RUNNING: return "TASK_RUNNING";
    case msg::TASK_ACCOMPLISHED: return "TASK_ACCOMPLISHED";
    case msg::TASK_INFEASIBLE: return "TASK_INFEASIBLE";
    case msg::TASK_STOPPED: return "TASK_STOPPED";
  }
  return "?";
}
const char* toString(msg::NodeState v) {
  switch (v) {
    case msg::NODE_STARTING: return "NODE_STARTING";
    case msg::NODE_READY: return "NODE_READY";
    case msg::NODE_ACTIVE: return "NODE_ACTIVE";
    case msg::NODE_STOPPING: return "NODE_STOPPING";
    case msg::NODE_ERROR: return "NODE_ERROR";
  }
  return "?";
}
const char* toString(msg::PlanReason v) {
  switch (v) {
    case msg::PLAN_INITIAL: return "PLAN_INITIAL";
    case msg::PLAN_UNCERTAINTY: return "PLAN_UNCERTAINTY";
    case msg::PLAN_MEAN_DEVIATION: return "PLAN_MEAN_DEVIATION";
    case msg::PLAN_WAYPOINT_IN_OBSTACLE: return "PLAN_WAYPOINT_IN_OBSTACLE";
    case msg::PLAN_FIX_MODE: return "PLAN_FIX_MODE";
    case msg::PLAN_STALLED: return "PLAN_STALLED";
  }
  return "?";
}
const char* toString(msg::PlanOutcome v) {
  switch (v) {
    case msg::PLAN_FOUND: return "PLAN_FOUND";
    case msg::PLAN_INFEASIBLE: return "PLAN_INFEASIBLE";
    case msg::PLAN_INVALID_REQUEST: return "PLAN_INVALID_REQUEST";
    case msg::PLAN_INTERRUPTED: return "PLAN_INTERRUPTED";
  }
  return "?";
}

json toJson(const msg::Header& m) {
  return {{"stamp", number(m.stamp())}, {"seq", m.seq()}, {"incarnation", m.incarnation()}};
}
json toJson(const msg::Point2& m) { return {{"x", number(m.x())}, {"y", number(m.y())}}; }
json toJson(const msg::Pose2& m) {
  return {{"x", number(m.x())}, {"y", number(m.y())}, {"psi", number(m.psi())}};
}
json toJson(const msg::Polygon& m) { return {{"name", str(m.name())}, {"vertices", list(m.vertices())}}; }
json toJson(const msg::Disk& m) {
  return {{"name", str(m.name())}, {"center", toJson(m.center())}, {"radius", number(m.radius())}};
}
json toJson(const msg::MapSnapshot& m) {
  return {{"revision", m.revision()}, {"boundary", toJson(m.boundary())},
          {"polygons", list(m.polygons())}, {"disks", list(m.disks())}};
}
json toJson(const msg::RobotState& m) {
  return {{"header", toJson(m.header())}, {"step", m.step()}, {"pose", toJson(m.pose())},
          {"v", number(m.v())}, {"omega", number(m.omega())}, {"gripper", toString(m.gripper())},
          {"held_object", m.held_object()}, {"collisions", m.collisions()}};
}
json toJson(const msg::VelocityCommand& m) {
  return {{"header", toJson(m.header())}, {"step", m.step()}, {"v", number(m.v())},
          {"omega", number(m.omega())}};
}
json toJson(const msg::GripperCommand& m) {
  return {{"header", toJson(m.header())}, {"command_id", m.command_id()},
          {"action", toString(m.action())}, {"object_id", m.object_id()}};
}
json toJson(const msg::GripperResult& m) {
  return {{"header", toJson(m.header())}, {"command_id", m.command_id()},
          {"command_incarnation", m.command_incarnation()}, {"accepted", m.accepted()}, {"reason", str(m.reason())}};
}
json toJson(const msg::LaserScan& m) {
  json ranges = json::array();
  for (float r : m.ranges()) ranges.push_back(number(r));
  return {{"header", toJson(m.header())}, {"step", m.step()}, {"pose", toJson(m.pose())},
          {"angle_min", number(m.angle_min())}, {"angle_increment", number(m.angle_increment())},
          {"range_max", number(m.range_max())}, {"ranges", ranges}};
}
json toJson(const msg::ObjectMeasurements& m) {
  json items = json::array();
  for (const auto& y : m.measurements()) {
    items.push_back({{"object_id", y.object_id()}, {"y", toJson(y.y())}, {"covariance", matrix(y.covariance())}});
  }
  return {{"header", toJson(m.header())}, {"step", m.step()}, {"pose", toJson(m.pose())},
          {"measurements", items}};
}
json toJson(const msg::ObstacleDetections& m) {
  return {{"header", toJson(m.header())}, {"step", m.step()}, {"polygons", list(m.polygons())}};
}
json toJson(const msg::SimClock& m) {
  return {{"header", toJson(m.header())}, {"step", m.step()}, {"time", number(m.time())},
          {"dt", number(m.dt())}, {"mode", toString(m.mode())},
          {"world", m.world()}};
}
json toJson(const msg::SensorBundle& m) {
  return {{"header", toJson(m.header())}, {"step", m.step()},       {"clock", toJson(m.clock())},
          {"state", toJson(m.state())},   {"scan", toJson(m.scan())}, {"objects", toJson(m.objects())},
          {"obstacles", toJson(m.obstacles())}};
}
json toJson(const msg::SymbolicAction& m) {
  return {{"header", toJson(m.header())}, {"action_id", m.action_id()}, {"kind", toString(m.kind())},
          {"object_id", m.object_id()}, {"region", str(m.region())}, {"target", toJson(m.target())},
          {"automaton_state", m.automaton_state()}, {"next_state", m.next_state()}};
}
json toJson(const msg::ActionResult& m) {
  return {{"header", toJson(m.header())}, {"action_id", m.action_id()},
          {"action_incarnation", m.action_incarnation()}, {"outcome", toString(m.outcome())}, {"reason", toString(m.reason())},
          {"message", str(m.message())}};
}
json toJson(const msg::TaskStatus& m) {
  return {{"header", toJson(m.header())}, {"automaton_state", m.automaton_state()},
          {"distance", m.distance()}, {"phase", toString(m.phase())},
          {"current_action_id", m.current_action_id()}, {"current_action", str(m.current_action())},
          {"blocked_actions", str(m.blocked_actions())}, {"message", str(m.message())},
          {"last_result_id", m.last_result_id()}, {"controller_state", str(m.controller_state())}};
}
json toJson(const msg::PlanRequest& m) {
  json priors = json::array();
  for (const auto& p : m.priors()) {
    priors.push_back({{"object_id", p.object_id()}, {"radius", number(p.radius())},
                      {"mean", toJson(p.mean())}, {"covariance", matrix(p.covariance())}});
  }
  return {{"header", toJson(m.header())}, {"request_id", m.request_id()}, {"object_id", m.object_id()},
          {"start", toJson(m.start())}, {"robot_radius", number(m.robot_radius())},
          {"priors", priors}, {"world_map", toJson(m.world_map())}, {"reason", toString(m.reason())}};
}
json toJson(const msg::WaypointBundle& m) {
  json waypoints = json::array();
  for (const auto& w : m.waypoints()) {
    waypoints.push_back({{"position", toJson(w.position())}, {"mu_offline", toJson(w.mu_offline())},
                         {"sigma_offline", matrix(w.sigma_offline())},
                         {"det_sigma_offline", number(w.det_sigma_offline())}});
  }
  const auto& s = m.statistics();
  return {{"header", toJson(m.header())}, {"request_id", m.request_id()},
          {"request_incarnation", m.request_incarnation()}, {"object_id", m.object_id()},
          {"outcome", toString(m.outcome())}, {"reason", str(m.reason())}, {"waypoints", waypoints},
          {"grasp_point", toJson(m.grasp_point())},
          {"statistics", {{"iterations", s.iterations()}, {"nodes", s.nodes()},
                          {"time_to_first_solution", number(s.time_to_first_solution())},
                          {"planning_time", number(s.planning_time())}, {"setup_time", number(s.setup_time())},
                          {"cost", number(s.cost())}}}};
}
json toJson(const msg::ObjectBelief& m) {
  return {{"header", toJson(m.header())}, {"object_id", m.object_id()}, {"mean", toJson(m.mean())},
          {"covariance", matrix(m.covariance())}, {"det_covariance", number(m.det_covariance())},
          {"localized", m.localized()}, {"held", m.held()}, {"placed", m.placed()}};
}
json toJson(const msg::MapUpdate& m) { return {{"header", toJson(m.header())}, {"world_map", toJson(m.world_map())}}; }
json toJson(const msg::NodeStatus& m) {
  json rejections = json::array();
  for (const auto& r : m.rejections())
    rejections.push_back({{"topic", str(r.topic())}, {"reason", str(r.reason())}, {"count", r.count()}});
  return {{"header", toJson(m.header())}, {"node", str(m.node())}, {"state", toString(m.state())},
          {"heartbeat", m.heartbeat()}, {"pid", m.pid()}, {"message", str(m.message())},
          {"rejections", rejections}};
}

}  // namespace rimp::dds

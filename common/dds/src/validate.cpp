#include "rimp/dds/validate.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace rimp::dds {
namespace {

namespace lim = message_limits;

// Symmetry and eigenvalue tolerance, relative to the matrix's scale (at least 1 m^2): Kalman
// updates in double leave asymmetries and negative eigenvalues near 1e-16 of the entries.
constexpr double kCovarianceTolerance = 1e-9;

std::string num(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// A field's path ("scan.ranges[17].x"), spelled out only when a rejection names it. Every sample
// of every reader is validated, and building each element's name (a scan has 360 ranges) took
// most of a SensorBundle's validation (issue 14). A path refers to its parent: it lives no longer
// than the full expression that made it, or a named parent path.
class Path {
 public:
  Path(const char* name) : name_(name) {}  // NOLINT: literals are paths
  Path(const Path& parent, const char* member) : parent_(&parent), name_(member) {}
  Path(const Path& parent, std::size_t index) : parent_(&parent), index_(index), indexed_(true) {}
  Path operator+(const char* member) const { return Path(*this, member); }
  std::string str() const {
    std::string s = parent_ != nullptr ? parent_->str() : std::string();
    return indexed_ ? s + "[" + std::to_string(index_) + "]" : s + name_;
  }

 private:
  const Path* parent_{nullptr};
  const char* name_{""};
  std::size_t index_{0};
  bool indexed_{false};
};

Path idx(const Path& path, std::size_t i) { return Path(path, i); }

using Result = std::optional<Rejection>;

Result reject(const char* reason, std::string message) { return Rejection{reason, std::move(message)}; }

Result finite(double v, const Path& field) {
  if (std::isfinite(v)) return std::nullopt;
  return reject(kReasonNonFinite, field.str() + " is " + num(v) + "; expected a finite number");
}

Result finite(const msg::Point2& p, const Path& field) {
  if (auto r = finite(p.x(), field + ".x")) return r;
  return finite(p.y(), field + ".y");
}

Result finite(const msg::Pose2& p, const Path& field) {
  if (auto r = finite(p.x(), field + ".x")) return r;
  if (auto r = finite(p.y(), field + ".y")) return r;
  return finite(p.psi(), field + ".psi");
}

Result positive(double v, const Path& field) {
  if (auto r = finite(v, field)) return r;
  if (v > 0.0) return std::nullopt;
  return reject(kReasonOutOfRange, field.str() + " is " + num(v) + "; must be positive");
}

Result size(std::size_t n, std::size_t limit, const Path& field) {
  if (n <= limit) return std::nullopt;
  return reject(kReasonTooLarge, field.str() + " has " + std::to_string(n) + " elements; at most " +
                                     std::to_string(limit) + " are accepted");
}

Result text(const std::string& s, const Path& field) {
  if (s.size() > lim::kStringBytes)
    return reject(kReasonTooLarge, field.str() + " is " + std::to_string(s.size()) + " bytes long; at most " +
                                       std::to_string(lim::kStringBytes) + " are accepted");
  // A CDR string ends at its NUL: one inside is not a string any writer of ours can send, and
  // it would not survive being passed on (found by fuzz_msg_NodeStatus).
  if (const auto nul = s.find('\0'); nul != std::string::npos)
    return reject(kReasonOutOfRange, field.str() + " holds a NUL byte at offset " + std::to_string(nul));
  return std::nullopt;
}

// An enum member decoded from CDR can hold any 32-bit value; the IDL defines 0..count-1.
template <class E>
Result enumeration(E value, std::uint32_t count, const Path& field) {
  const auto raw = static_cast<std::uint32_t>(value);
  if (raw < count) return std::nullopt;
  return reject(kReasonBadEnum, field.str() + " is " + std::to_string(raw) + "; the IDL defines 0.." +
                                    std::to_string(count - 1));
}

Result nonZeroId(std::uint64_t id, const Path& field) {
  if (id != 0) return std::nullopt;
  return reject(kReasonBadId, field.str() + " is 0, which the IDL declares invalid");
}

Result objectId(std::int32_t id, const ValidationContext& c, const Path& field) {
  if (id >= 1 && (c.object_count <= 0 || id <= c.object_count)) return std::nullopt;
  const std::string known = c.object_count > 0 ? "1.." + std::to_string(c.object_count) : "1 or more";
  return reject(kReasonBadId, field.str() + ": object " + std::to_string(id) +
                                  " is not an object of the scenario (ids " + known + ")");
}

Result header(const msg::Header& h) { return finite(h.stamp(), "header.stamp"); }

Result polygon(const msg::Polygon& p, const Path& field) {
  if (auto r = text(p.name(), field + ".name")) return r;
  if (auto r = size(p.vertices().size(), lim::kVertices, field + ".vertices")) return r;
  for (std::size_t i = 0; i < p.vertices().size(); ++i)
    if (auto r = finite(p.vertices()[i], idx(field + ".vertices", i))) return r;
  return std::nullopt;
}

Result mapSnapshot(const msg::MapSnapshot& m, const Path& field) {
  if (auto r = polygon(m.boundary(), field + ".boundary")) return r;
  if (auto r = size(m.polygons().size(), lim::kPolygons, field + ".polygons")) return r;
  for (std::size_t i = 0; i < m.polygons().size(); ++i)
    if (auto r = polygon(m.polygons()[i], idx(field + ".polygons", i))) return r;
  if (auto r = size(m.disks().size(), lim::kDisks, field + ".disks")) return r;
  for (std::size_t i = 0; i < m.disks().size(); ++i) {
    const auto& d = m.disks()[i];
    const Path disks = field + ".disks";
    const Path at(disks, i);
    if (auto r = text(d.name(), at + ".name")) return r;
    if (auto r = finite(d.center(), at + ".center")) return r;
    if (auto r = positive(d.radius(), at + ".radius")) return r;
  }
  return std::nullopt;
}

Result covariance(const std::array<double, 4>& c, const Path& field) {
  for (std::size_t i = 0; i < 4; ++i)
    if (auto r = finite(c[i], idx(field, i))) return r;
  const double scale = std::max({1.0, std::abs(c[0]), std::abs(c[1]), std::abs(c[2]), std::abs(c[3])});
  const double tolerance = kCovarianceTolerance * scale;
  if (std::abs(c[1] - c[2]) > tolerance)
    return reject(kReasonNotPsd, field.str() + " is not symmetric: [0][1] = " + num(c[1]) + " but [1][0] = " + num(c[2]));
  // Eigenvalues of the symmetric part [[a, b], [b, d]]: (a + d)/2 +- sqrt(((a - d)/2)^2 + b^2).
  const double b = 0.5 * (c[1] + c[2]);
  const double mean = 0.5 * (c[0] + c[3]);
  const double radius = std::hypot(0.5 * (c[0] - c[3]), b);
  const double smallest = mean - radius;
  if (smallest < -tolerance)
    return reject(kReasonNotPsd, field.str() + " is not positive semi-definite (eigenvalues " + num(smallest) + ", " +
                                     num(mean + radius) + ")");
  return std::nullopt;
}

}  // namespace

std::optional<Rejection> validateCovariance(const std::array<double, 4>& c, const std::string& field) {
  return covariance(c, Path(field.c_str()));
}

std::optional<Rejection> validate(const msg::RobotState& m, const ValidationContext& c) {
  if (auto r = header(m.header())) return r;
  if (auto r = finite(m.pose(), "pose")) return r;
  if (auto r = finite(m.v(), "v")) return r;
  if (auto r = finite(m.omega(), "omega")) return r;
  if (auto r = enumeration(m.gripper(), 2, "gripper")) return r;
  if (m.gripper() == msg::GRIPPER_CLOSED) {
    if (auto r = objectId(m.held_object(), c, "held_object")) return r;
  } else if (m.held_object() != 0) {
    return reject(kReasonBadId, "held_object is " + std::to_string(m.held_object()) +
                                    " but the gripper is open (0 when nothing is held)");
  }
  return std::nullopt;
}

std::optional<Rejection> validate(const msg::VelocityCommand& m, const ValidationContext&) {
  if (auto r = header(m.header())) return r;
  if (auto r = finite(m.v(), "v")) return r;
  return finite(m.omega(), "omega");
}

std::optional<Rejection> validate(const msg::GripperCommand& m, const ValidationContext& c) {
  if (auto r = header(m.header())) return r;
  if (auto r = nonZeroId(m.command_id(), "command_id")) return r;
  if (auto r = enumeration(m.action(), 2, "action")) return r;
  return objectId(m.object_id(), c, "object_id");
}

std::optional<Rejection> validate(const msg::GripperResult& m, const ValidationContext&) {
  if (auto r = header(m.header())) return r;
  if (auto r = nonZeroId(m.command_id(), "command_id")) return r;
  return text(m.reason(), "reason");
}

std::optional<Rejection> validate(const msg::LaserScan& m, const ValidationContext&) {
  if (auto r = header(m.header())) return r;
  if (auto r = finite(m.pose(), "pose")) return r;
  if (auto r = finite(m.angle_min(), "angle_min")) return r;
  if (auto r = finite(m.angle_increment(), "angle_increment")) return r;
  if (auto r = positive(m.range_max(), "range_max")) return r;
  if (auto r = size(m.ranges().size(), lim::kRays, "ranges")) return r;
  for (std::size_t i = 0; i < m.ranges().size(); ++i) {
    const float v = m.ranges()[i];
    if (auto r = finite(v, idx("ranges", i))) return r;
    if (v < 0.0f || v > m.range_max())
      return reject(kReasonOutOfRange, idx("ranges", i).str() + " is " + num(v) + "; a range lies in [0, range_max = " +
                                           num(m.range_max()) + "]");
  }
  return std::nullopt;
}

std::optional<Rejection> validate(const msg::ObjectMeasurements& m, const ValidationContext& c) {
  if (auto r = header(m.header())) return r;
  if (auto r = finite(m.pose(), "pose")) return r;
  if (auto r = size(m.measurements().size(), lim::kObjects, "measurements")) return r;
  for (std::size_t i = 0; i < m.measurements().size(); ++i) {
    const auto& y = m.measurements()[i];
    const Path list("measurements");
    const Path at(list, i);
    if (auto r = objectId(y.object_id(), c, at + ".object_id")) return r;
    if (auto r = finite(y.y(), at + ".y")) return r;
    if (auto r = covariance(y.covariance(), at + ".covariance")) return r;
  }
  return std::nullopt;
}

std::optional<Rejection> validate(const msg::ObstacleDetections& m, const ValidationContext&) {
  if (auto r = header(m.header())) return r;
  if (auto r = size(m.polygons().size(), lim::kPolygons, "polygons")) return r;
  for (std::size_t i = 0; i < m.polygons().size(); ++i)
    if (auto r = polygon(m.polygons()[i], idx("polygons", i))) return r;
  return std::nullopt;
}

std::optional<Rejection> validate(const msg::SimClock& m, const ValidationContext&) {
  if (auto r = header(m.header())) return r;
  if (auto r = finite(m.time(), "time")) return r;
  if (m.time() < 0.0) return reject(kReasonOutOfRange, "time is " + num(m.time()) + "; sim time starts at 0");
  if (auto r = positive(m.dt(), "dt")) return r;
  return enumeration(m.mode(), 2, "mode");
}

// Each part as if it came on its own topic, its field paths prefixed with the part's name
// ("state.gripper is 4294967295 ..."), and every part of step k: a bundle is one step.
std::optional<Rejection> validate(const msg::SensorBundle& m, const ValidationContext& c) {
  if (auto r = header(m.header())) return r;
  const auto part = [&m](const char* name, std::uint64_t step, Result r) -> Result {
    if (r) {
      r->message = std::string(name) + "." + r->message;
      return r;
    }
    if (step != m.step())
      return reject(kReasonOutOfRange, std::string(name) + ".step is " + std::to_string(step) +
                                           "; the bundle is of step " + std::to_string(m.step()));
    return std::nullopt;
  };
  if (auto r = part("clock", m.clock().step(), validate(m.clock(), c))) return r;
  if (auto r = part("state", m.state().step(), validate(m.state(), c))) return r;
  if (auto r = part("scan", m.scan().step(), validate(m.scan(), c))) return r;
  if (auto r = part("objects", m.objects().step(), validate(m.objects(), c))) return r;
  return part("obstacles", m.obstacles().step(), validate(m.obstacles(), c));
}

std::optional<Rejection> validate(const msg::SymbolicAction& m, const ValidationContext& c) {
  if (auto r = header(m.header())) return r;
  if (auto r = nonZeroId(m.action_id(), "action_id")) return r;
  if (auto r = enumeration(m.kind(), 2, "kind")) return r;
  if (auto r = objectId(m.object_id(), c, "object_id")) return r;
  if (auto r = text(m.region(), "region")) return r;
  return finite(m.target(), "target");
}

std::optional<Rejection> validate(const msg::ActionResult& m, const ValidationContext&) {
  if (auto r = header(m.header())) return r;
  if (auto r = nonZeroId(m.action_id(), "action_id")) return r;
  if (auto r = enumeration(m.outcome(), 2, "outcome")) return r;
  if (auto r = enumeration(m.reason(), 8, "reason")) return r;
  return text(m.message(), "message");
}

std::optional<Rejection> validate(const msg::TaskStatus& m, const ValidationContext&) {
  if (auto r = header(m.header())) return r;
  if (m.distance() < -1)
    return reject(kReasonOutOfRange, "distance is " + std::to_string(m.distance()) + "; -1 (infinite) or more");
  if (auto r = enumeration(m.phase(), 5, "phase")) return r;
  if (auto r = text(m.current_action(), "current_action")) return r;
  if (auto r = text(m.blocked_actions(), "blocked_actions")) return r;
  if (auto r = text(m.message(), "message")) return r;
  return text(m.controller_state(), "controller_state");
}

std::optional<Rejection> validate(const msg::PlanRequest& m, const ValidationContext& c) {
  if (auto r = header(m.header())) return r;
  if (auto r = nonZeroId(m.request_id(), "request_id")) return r;
  if (auto r = objectId(m.object_id(), c, "object_id")) return r;
  if (auto r = finite(m.start(), "start")) return r;
  if (auto r = positive(m.robot_radius(), "robot_radius")) return r;
  if (auto r = size(m.priors().size(), lim::kObjects, "priors")) return r;
  for (std::size_t i = 0; i < m.priors().size(); ++i) {
    const auto& p = m.priors()[i];
    const Path list("priors");
    const Path at(list, i);
    if (auto r = objectId(p.object_id(), c, at + ".object_id")) return r;
    if (auto r = positive(p.radius(), at + ".radius")) return r;
    if (auto r = finite(p.mean(), at + ".mean")) return r;
    if (auto r = covariance(p.covariance(), at + ".covariance")) return r;
  }
  if (auto r = mapSnapshot(m.world_map(), "world_map")) return r;
  return enumeration(m.reason(), 6, "reason");
}

std::optional<Rejection> validate(const msg::WaypointBundle& m, const ValidationContext& c) {
  if (auto r = header(m.header())) return r;
  if (auto r = nonZeroId(m.request_id(), "request_id")) return r;
  if (auto r = enumeration(m.outcome(), 4, "outcome")) return r;
  if (auto r = text(m.reason(), "reason")) return r;
  // An invalid request is answered with the object id it named, known or not.
  if (m.outcome() == msg::PLAN_FOUND) {
    if (auto r = objectId(m.object_id(), c, "object_id")) return r;
    if (auto r = finite(m.grasp_point(), "grasp_point")) return r;
  }
  if (auto r = size(m.waypoints().size(), lim::kWaypoints, "waypoints")) return r;
  for (std::size_t i = 0; i < m.waypoints().size(); ++i) {
    const auto& w = m.waypoints()[i];
    const Path list("waypoints");
    const Path at(list, i);
    if (auto r = finite(w.position(), at + ".position")) return r;
    if (auto r = finite(w.mu_offline(), at + ".mu_offline")) return r;
    if (auto r = covariance(w.sigma_offline(), at + ".sigma_offline")) return r;
    if (auto r = finite(w.det_sigma_offline(), at + ".det_sigma_offline")) return r;
  }
  const auto& s = m.statistics();
  if (auto r = finite(s.time_to_first_solution(), "statistics.time_to_first_solution")) return r;
  if (auto r = finite(s.planning_time(), "statistics.planning_time")) return r;
  // The cost of a plan not found may be +infinity (no solution); NaN never means anything.
  if (std::isnan(s.cost())) return reject(kReasonNonFinite, "statistics.cost is NaN");
  return std::nullopt;
}

std::optional<Rejection> validate(const msg::ObjectBelief& m, const ValidationContext& c) {
  if (auto r = header(m.header())) return r;
  if (auto r = objectId(m.object_id(), c, "object_id")) return r;
  if (auto r = finite(m.mean(), "mean")) return r;
  if (auto r = covariance(m.covariance(), "covariance")) return r;
  return finite(m.det_covariance(), "det_covariance");
}

std::optional<Rejection> validate(const msg::MapUpdate& m, const ValidationContext&) {
  if (auto r = header(m.header())) return r;
  return mapSnapshot(m.world_map(), "world_map");
}

std::optional<Rejection> validate(const msg::NodeStatus& m, const ValidationContext&) {
  if (auto r = header(m.header())) return r;
  if (m.node().empty()) return reject(kReasonOutOfRange, "node is empty; expected the process name");
  if (auto r = text(m.node(), "node")) return r;
  if (auto r = enumeration(m.state(), 5, "state")) return r;
  if (auto r = text(m.message(), "message")) return r;
  if (auto r = size(m.rejections().size(), lim::kRejectionCounters, "rejections")) return r;
  for (std::size_t i = 0; i < m.rejections().size(); ++i) {
    if (auto r = text(m.rejections()[i].topic(), idx("rejections", i) + ".topic")) return r;
    if (auto r = text(m.rejections()[i].reason(), idx("rejections", i) + ".reason")) return r;
  }
  return std::nullopt;
}

std::optional<Rejection> SequenceTracker::check(const WriterId& writer, std::uint64_t seq,
                                                const InstanceId& instance) {
  if (seq == 0) return reject(kReasonBadSeq, "header.seq is 0; a writer's samples are numbered from 1");
  auto [it, inserted] = last_.emplace(std::make_pair(writer, instance), seq);
  if (inserted) return std::nullopt;
  if (seq <= it->second) {
    return reject(kReasonBadSeq, "header.seq " + std::to_string(seq) + " does not increase (this writer's last was " +
                                     std::to_string(it->second) + "): a replay or a forged sample");
  }
  it->second = seq;
  return std::nullopt;
}

std::uint64_t RateLimiter::admit(const std::string& key, Clock::time_point now) {
  auto [it, inserted] = entries_.emplace(key, Entry{now, 0});
  if (inserted) return 1;
  Entry& e = it->second;
  if (now - e.last < period_) {
    ++e.silenced;
    return 0;
  }
  const std::uint64_t events = e.silenced + 1;
  e.last = now;
  e.silenced = 0;
  return events;
}

}  // namespace rimp::dds

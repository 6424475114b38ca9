#include "rimp/reactive/action_executor.hpp"

#include "rimp/estimation/kalman.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <functional>
#include <memory>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rimp::reactive {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Vec2 heading(double psi) { return {std::cos(psi), std::sin(psi)}; }

Eigen::Matrix2d rotation(double psi) {
  Eigen::Matrix2d r;
  r << std::cos(psi), -std::sin(psi), std::sin(psi), std::cos(psi);
  return r;
}

}  // namespace

const char* toString(FailureReason reason) {
  switch (reason) {
    case FailureReason::None: return "none";
    case FailureReason::Unreachable: return "unreachable";
    case FailureReason::CannotLocalize: return "cannot localize";
    case FailureReason::Blocked: return "blocked";
    case FailureReason::NoPlan: return "no plan";
    case FailureReason::Gripper: return "gripper";
    case FailureReason::Aborted: return "aborted";
  }
  return "?";
}

const char* toString(PlanReason reason) {
  switch (reason) {
    case PlanReason::Initial: return "initial";
    case PlanReason::Uncertainty: return "(i) uncertainty above the plan's";
    case PlanReason::MeanDeviation: return "(ii) mean deviates from the plan's";
    case PlanReason::WaypointInObstacle: return "(iii) next waypoint inside a sensed obstacle";
    case PlanReason::FixMode: return "Fix mode";
    case PlanReason::Stalled: return "no progress towards the waypoint";
  }
  return "?";
}

// One step of an action's agenda. GraspObject(i) is [Grasp i]; ReleaseObject(i, l) is
// [Carry to l, Release i]; Fix mode pushes [Release i, Grasp j, Carry j to x**, Release j,
// Grasp i] in front of a blocked Carry (DisassembleObject(j, x**), invisible to symbolic).
struct ActionExecutor::Task {
  enum class Kind { Grasp, Carry, Release };
  enum class Phase { Start, WaitPlan, Follow, Approach, Face, WaitGrip, BackOff };
  Kind kind{Kind::Grasp};
  int object{0};
  Vec2 target{0.0, 0.0};     // Carry: goal of the carried object's centre
  bool release_goal{false};  // Carry towards the action's region: Fix-mode checks apply
  Phase phase{Phase::Start};
  PlanReason plan_reason{PlanReason::Initial};
  std::uint64_t request_id{0};
  double plan_time{0.0};
  std::vector<informative::PlannedWaypoint> waypoints;  // w(0..F), then x*
  std::size_t k{1};
  std::optional<std::string> plan_failure;
  Vec2 approach{0.0, 0.0};
  Vec2 approach_for_mean{kInf, kInf};
  int grip_retries{0};
  int skipped{0};  // waypoints skipped since the last plan (unreachable)
  std::vector<Vec2> failed_approaches;  // grasp points the robot could not reach
  std::optional<Vec2> prior_mean;       // ExecutorParams::informative off: where it grasps
  std::optional<Vec2> recovery_from;    // backing out of a stall: where it started
  Vec2 recovery_target{0.0, 0.0};       // ... and the point behind it the reverse law drives to
  double recovery_start{0.0};
  std::uint64_t gripper_id{0};
  std::optional<std::pair<bool, std::string>> gripper_answer;
  std::vector<Vec2> path;  // Carry: guiding grid path from the body to the goal
  double path_time{-1e9};
  // Stall detection: best distance to the current target and when it was reached.
  Vec2 stall_target{kInf, kInf};
  double best_distance{kInf};
  double best_time{0.0};

  static Task grasp(int object, PlanReason reason = PlanReason::Initial) {
    Task t;
    t.kind = Kind::Grasp;
    t.object = object;
    t.plan_reason = reason;
    return t;
  }
  static Task carry(int object, const Vec2& target, bool release_goal) {
    Task t;
    t.kind = Kind::Carry;
    t.object = object;
    t.target = target;
    t.release_goal = release_goal;
    return t;
  }
  static Task release(int object) {
    Task t;
    t.kind = Kind::Release;
    t.object = object;
    return t;
  }
};

struct ActionExecutor::Current {
  Action action;
  std::deque<Task> agenda;
  int plans{0};
  std::optional<int> fix_carried;  // the object i Fix mode sets down (to be grasped again)
  // Set once a Fix-mode sub-task failed: the failure to report after i is in the gripper again.
  std::optional<std::pair<FailureReason, std::string>> restoring;
};

ActionExecutor::ActionExecutor(const scenario::Knowledge& knowledge, ExecutorParams params)
    : knowledge_(knowledge), params_(params) {
  ReactiveParams rp = ReactiveParams::fromScenario(knowledge.robot, knowledge.controller);
  // The law's own stop radius is the tightest tolerance we need (the grasp approach); the
  // executor decides when a waypoint or a region counts as reached.
  rp.controller.goal_tolerance = std::min(rp.controller.goal_tolerance, params_.approach_tolerance);
  rp.validate();
  controller_ = std::make_unique<ReactiveController>(knowledge.workspace.boundary, knowledge.robot.radius, rp);
  for (const auto& o : knowledge.objects) {
    ObjectBeliefState b;
    b.id = o.id;
    b.radius = o.radius;
    b.mean = o.mean;
    b.covariance = o.covariance;
    b.localized = o.covariance.determinant() <= knowledge.thresholds.eps;
    beliefs_.push_back(b);
  }
  updateFamiliar(StepInput{});
}

ActionExecutor::~ActionExecutor() = default;

const ObjectBeliefState* ActionExecutor::belief(int id) const {
  for (const auto& b : beliefs_)
    if (b.id == id) return &b;
  return nullptr;
}

void ActionExecutor::restoreBeliefs(const std::vector<ObjectBeliefState>& saved) {
  for (const auto& s : saved) {
    for (auto& b : beliefs_) {
      if (b.id != s.id) continue;
      const double radius = b.radius;  // the scenario's, not the file's
      b = s;
      b.radius = radius;
    }
  }
}

const std::vector<informative::PlannedWaypoint>& ActionExecutor::waypoints() const {
  static const std::vector<informative::PlannedWaypoint> kNone;
  if (!current_ || current_->agenda.empty()) return kNone;
  return current_->agenda.front().waypoints;
}

void ActionExecutor::startAction(const Action& action) {
  if (!seen_actions_.insert(action.id).second) return;  // a transient-local resend
  if (current_) {
    pending_outcome_ = ActionOutcome{current_->action.id, false, FailureReason::Aborted,
                                     "preempted by action " + std::to_string(action.id)};
  }
  current_ = std::make_unique<Current>();
  current_->action = action;
  status_ = ExecutorStatus{};
  if (action.kind == ActionKind::Grasp) {
    current_->agenda.push_back(Task::grasp(action.object));
  } else {
    current_->agenda.push_back(Task::carry(action.object, action.target, true));
    current_->agenda.push_back(Task::release(action.object));
  }
  spdlog::info("reactive: action {} {}({}{}{})", action.id,
               action.kind == ActionKind::Grasp ? "GraspObject" : "ReleaseObject", action.object,
               action.kind == ActionKind::Grasp ? "" : ", ", action.region);
}

void ActionExecutor::onPlan(std::uint64_t request_id, const informative::PlanResult& result) {
  if (!current_ || current_->agenda.empty()) return;
  Task& t = current_->agenda.front();
  if (t.kind != Task::Kind::Grasp || t.phase != Task::Phase::WaitPlan || t.request_id != request_id) return;
  if (result.outcome == informative::PlanOutcome::found && result.waypoints.size() >= 1) {
    t.waypoints = result.waypoints;
    t.k = 1;
    t.phase = Task::Phase::Follow;
    t.plan_time = last_time_;
    t.stall_target = Vec2(kInf, kInf);
    t.path.clear();
  } else if (result.outcome == informative::PlanOutcome::interrupted) {
    // A newer request of ours is pending; its answer will come.
  } else {
    t.plan_failure = std::string(informative::toString(result.outcome)) + ": " + result.reason;
  }
}

void ActionExecutor::onGripperResult(std::uint64_t command_id, bool accepted, const std::string& reason) {
  if (!current_ || current_->agenda.empty()) return;
  Task& t = current_->agenda.front();
  if (t.phase != Task::Phase::WaitGrip || t.gripper_id != command_id) return;
  t.gripper_answer = std::make_pair(accepted, reason);
}

StepOutput ActionExecutor::step(const StepInput& in) {
  StepOutput out;
  last_time_ = in.time;
  last_pose_ = in.pose;
  if (pending_outcome_) {
    out.outcome = pending_outcome_;
    pending_outcome_.reset();
  }
  updateFamiliar(in);
  updateBeliefs(in, out);
  if (in.scan) updateSensedMap(in, out);
  if (current_) runAgenda(in, out);
  if (!in.scan) {  // Safety: no scan, no motion.
    out.v = 0.0;
    out.omega = 0.0;
  }
  return out;
}

bool ActionExecutor::waitingForPeer() const {
  if (!current_) return !pending_outcome_;
  if (current_->agenda.empty()) return false;
  const Task& t = current_->agenda.front();
  if (t.phase == Task::Phase::WaitPlan) return !t.plan_failure;
  if (t.phase == Task::Phase::WaitGrip) return !t.gripper_answer;
  return false;
}

void ActionExecutor::updateFamiliar(const StepInput& in) {
  if (familiar_built_ && in.recognized.size() == recognized_.size()) return;
  familiar_built_ = true;
  recognized_ = in.recognized;
  std::vector<Polygon> familiar;
  for (const auto& p : knowledge_.workspace.known) familiar.push_back(p.vertices);
  for (const auto& p : recognized_) familiar.push_back(p.vertices);
  std::vector<double> radii;
  for (const auto& o : knowledge_.objects) radii.push_back(o.radius);
  controller_->setFamiliarPolygons(familiar, radii);
}

void ActionExecutor::updateBeliefs(const StepInput& in, StepOutput& out) {
  const double r = knowledge_.robot.radius;
  const double eps = knowledge_.thresholds.eps;
  for (auto& b : beliefs_) {
    const bool held = in.held_object == b.id;
    if (held) {
      b.mean = in.pose.position + (r + b.radius) * heading(in.pose.psi);
      b.covariance = Eigen::Matrix2d::Identity() * 1e-6;
      out.beliefs_changed = out.beliefs_changed || !b.held;
      b.held = true;
      b.localized = true;
    } else if (b.held) {
      // Released by the robot: it lies where the gripper left it (paper, Remark 1).
      b.held = false;
      b.placed = true;
      out.beliefs_changed = true;
    }
  }
  const Eigen::Matrix2d rot = rotation(in.pose.psi);
  for (const auto& reading : in.camera) {
    for (auto& b : beliefs_) {
      if (b.id != reading.object_id || b.held) continue;
      // y = Rot(psi)^T (p - x) + v  <=>  z = x + Rot(psi) y = p + Rot(psi) v: a direct reading
      // of p with noise Rot R Rot^T (M = I in world coordinates).
      const Vec2 z = in.pose.position + rot * reading.y;
      const Eigen::Matrix2d Rz = rot * reading.R * rot.transpose();
      const Vec2 innovation = z - b.mean;
      estimation::josephUpdate(b.covariance, Eigen::Matrix2d::Identity(), Rz, &b.mean, &innovation);
      b.localized = b.covariance.determinant() <= eps;
      out.beliefs_changed = true;
    }
  }
}

void ActionExecutor::updateSensedMap(const StepInput& in, StepOutput& out) {
  const Scan& scan = *in.scan;
  const auto& boundary = knowledge_.workspace.boundary;
  // (reconstruction) Free-space carving: a stored point that a ray now passes clearly beyond
  // is gone (a movable object that was moved, or returns on an object recorded while its
  // belief was still elsewhere); otherwise such phantoms block the corridors for good.
  const std::size_t n = scan.angles.size();
  const double dtheta = (scan.angles.back() - scan.angles.front()) / static_cast<double>(n - 1);
  for (auto it = sensed_.begin(); it != sensed_.end();) {
    const Vec2 d = it->second.first - in.pose.position;
    const double dist = d.norm();
    bool carved = false;
    if (dist < scan.range_max - 0.2 && dist > 0.3) {
      const double bearing = geometry::wrapAngle(std::atan2(d.y(), d.x()) - in.pose.psi);
      const auto k = std::lower_bound(scan.angles.begin(), scan.angles.end(), bearing);
      for (auto c : {k, k == scan.angles.begin() ? k : k - 1}) {
        if (c == scan.angles.end()) continue;
        const std::size_t j = static_cast<std::size_t>(c - scan.angles.begin());
        const double lateral = dist * std::abs(geometry::wrapAngle(scan.angles[j] - bearing));
        const double rj = std::isfinite(scan.ranges[j]) ? scan.ranges[j] : scan.range_max;
        if (lateral < std::min(0.5 * dist * dtheta, 0.03) + 1e-9 && rj > dist + 0.2) carved = true;
      }
    }
    if (carved) {
      it = sensed_.erase(it);
      out.map_changed = true;
    } else {
      ++it;
    }
  }
  for (std::size_t j = 0; j < scan.ranges.size(); ++j) {
    const double range = scan.ranges[j];
    if (!std::isfinite(range) || range <= scan.range_cutoff || range >= scan.range_max - 1e-6) continue;
    const Vec2 p = in.pose.position + range * heading(in.pose.psi + scan.angles[j]);
    // Returns explained by what is already known are not new obstacles.
    if (!geometry::contains(boundary, p) || geometry::distanceToBoundary(boundary, p) < 0.05) continue;
    bool known = false;
    for (const auto& poly : knowledge_.workspace.known)
      if (geometry::signedDistance(poly.vertices, p) < 0.05) known = true;
    for (const auto& poly : recognized_)
      if (!known && geometry::signedDistance(poly.vertices, p) < 0.05) known = true;
    // Returns on a movable object are not obstacles of the map; the carried object is where
    // the gripper holds it (the simulator's scanner sees through it), so only returns inside
    // its own disk are discarded: what touches it from outside is a real obstacle.
    for (const auto& b : beliefs_)
      if (!known && (p - b.mean).norm() < b.radius + (b.held ? 0.02 : 0.15)) known = true;
    if (known) continue;
    const std::pair<long, long> cell{static_cast<long>(std::floor(p.x() / params_.sensed_cell)),
                                     static_cast<long>(std::floor(p.y() / params_.sensed_cell))};
    if (sensed_.emplace(cell, std::make_pair(p, in.time)).second) out.map_changed = true;
  }
}

std::vector<ActionExecutor::SensedCluster> ActionExecutor::sensedClusters() const {
  // Sensed points, less those that the current beliefs explain as movable objects, clustered
  // over neighbouring grid cells. Unknown obstacles are convex (paper §II), so the convex hull
  // of one obstacle's returns lies inside it, up to the scan noise.
  std::map<std::pair<long, long>, std::pair<Vec2, double>> cells;
  for (const auto& [cell, entry] : sensed_) {
    bool object = false;
    for (const auto& b : beliefs_)
      if ((entry.first - b.mean).norm() < b.radius + 0.2) object = true;
    if (!object) cells.emplace(cell, entry);
  }
  std::vector<SensedCluster> clusters;
  std::set<std::pair<long, long>> done;
  for (const auto& [start, first] : cells) {
    if (done.count(start)) continue;
    SensedCluster c;
    c.newest = first.second;
    std::vector<std::pair<long, long>> stack{start};
    done.insert(start);
    while (!stack.empty()) {
      const auto cell = stack.back();
      stack.pop_back();
      const auto& entry = cells.at(cell);
      c.points.push_back(entry.first);
      c.newest = std::max(c.newest, entry.second);
      for (long dx = -1; dx <= 1; ++dx)
        for (long dy = -1; dy <= 1; ++dy) {
          const std::pair<long, long> n{cell.first + dx, cell.second + dy};
          if (cells.count(n) && done.insert(n).second) stack.push_back(n);
        }
    }
    c.hull = geometry::convexHull(c.points);
    clusters.push_back(std::move(c));
  }
  return clusters;
}

informative::PlanningMap ActionExecutor::planningMap(int except_object) const {
  informative::PlanningMap map;
  map.boundary = knowledge_.workspace.boundary;
  for (const auto& p : knowledge_.workspace.known) map.polygons.push_back(p.vertices);
  for (const auto& p : recognized_) map.polygons.push_back(p.vertices);
  // Each cluster of sensed points becomes the convex hull of its points, each point widened to
  // a small square so that a face seen edge-on still has area. The robot stands where it
  // stands: a hull that would reach its disk (noise, two obstacles merged) falls back to small
  // disks at the points that keep clear of it, so the planner never sees its start in collision.
  const double r = knowledge_.robot.radius;
  const double w = params_.sensed_point_radius;
  for (const auto& c : sensedClusters()) {
    std::vector<Vec2> corners;
    for (const auto& p : c.points)
      for (const Vec2& d : {Vec2(w, w), Vec2(-w, w), Vec2(-w, -w), Vec2(w, -w)}) corners.push_back(p + d);
    const Polygon hull = geometry::convexHull(corners);
    if (hull.size() >= 3 && geometry::signedDistance(hull, last_pose_.position) > r + 0.01) {
      map.polygons.push_back(hull);
      continue;
    }
    for (const auto& p : c.points)
      if ((p - last_pose_.position).norm() > r + w + 0.01) map.disks.push_back(geometry::Disk{p, w});
  }
  for (const auto& b : beliefs_) {
    if (b.id == except_object || b.held) continue;
    // An object the robot touches (just released, or a mean off by the contact) is shrunk to
    // clear the start by 1 cm: the planner refuses a start in collision.
    const double room = (b.mean - last_pose_.position).norm() - r - 0.01;
    const double radius = std::min(b.radius, room);
    if (radius > 0.02) map.disks.push_back(geometry::Disk{b.mean, radius});
  }
  return map;
}

bool ActionExecutor::freeForDisk(const Vec2& p, double radius, int ignore_object) const {
  const auto& boundary = knowledge_.workspace.boundary;
  if (!geometry::contains(boundary, p) || geometry::distanceToBoundary(boundary, p) < radius) return false;
  for (const auto& poly : knowledge_.workspace.known)
    if (geometry::signedDistance(poly.vertices, p) < radius) return false;
  for (const auto& poly : recognized_)
    if (geometry::signedDistance(poly.vertices, p) < radius) return false;
  for (const auto& [cell, entry] : sensed_) {
    if ((entry.first - p).norm() >= radius) continue;
    // Returns the beliefs explain as movable objects are checked as those objects below.
    bool object = false;
    // The held one too, but only its own disk (plus the grasp snap): returns recorded on it
    // before the grasp are stale, anything further out is a real obstacle next to it.
    for (const auto& b : beliefs_)
      if ((entry.first - b.mean).norm() < b.radius + (b.held ? 0.1 : 0.2)) object = true;
    if (!object) return false;
  }
  for (const auto& b : beliefs_) {
    if (b.id == ignore_object || b.held) continue;
    if ((b.mean - p).norm() < radius + b.radius) return false;
  }
  return true;
}

bool ActionExecutor::nearSensedSince(const Vec2& p, double radius, double since) const {
  // Condition (iii): w(k+1) inside an obstacle sensed since the plan: the robot's disk there
  // would touch a sensed return, or w(k+1) lies inside the hull of a sensed obstacle (for a
  // convex obstacle the hull of its returns is inside it); recognized polygons count as sensed.
  for (const auto& [cell, entry] : sensed_)
    if (entry.second > since && (entry.first - p).norm() < radius) return true;
  for (const auto& c : sensedClusters())
    if (c.newest > since && c.hull.size() >= 3 && geometry::contains(c.hull, p)) return true;
  for (const auto& poly : recognized_)
    if (geometry::signedDistance(poly.vertices, p) < radius) return true;
  return false;
}

std::optional<Vec2> ActionExecutor::graspPoint(int object, const Vec2& centre, const Vec2& from,
                                               const std::vector<Vec2>& failed) const {
  const ObjectBeliefState* b = belief(object);
  if (b == nullptr) return std::nullopt;
  const double r = knowledge_.robot.radius;
  const double ring = r + b->radius + params_.approach_margin;
  // (reconstruction) A grasp point with room around the body first: one that clears a wall by a
  // centimetre is where the law slows to a crawl and stalls (rotation.yaml: object 2 set in r2
  // next to the bay wall). Points whose approach already failed are not chosen again.
  for (double clearance : {params_.grasp_clearance, 0.01}) {
    std::optional<Vec2> best;
    double best_distance = kInf;
    for (int a = 0; a < 72; ++a) {
      const double angle = 2.0 * M_PI * a / 72.0;
      const Vec2 c = centre + ring * heading(angle);
      bool tried = false;
      for (const auto& f : failed) tried = tried || (f - c).norm() < 0.2;
      if (tried || !freeForDisk(c, r + clearance, object)) continue;
      const double d = (c - from).norm();
      if (d < best_distance) {
        best_distance = d;
        best = c;
      }
    }
    if (best) return best;
  }
  return std::nullopt;
}

std::optional<int> ActionExecutor::blockerOf(int carried, const Vec2& goal, const Vec2& carried_centre,
                                             bool stalled) const {
  const ObjectBeliefState* c = belief(carried);
  const double rho = c != nullptr ? c->radius : 0.0;
  // (reconstruction) Another object occupies the release spot...
  for (const auto& b : beliefs_) {
    if (b.id == carried || b.held) continue;
    if ((b.mean - goal).norm() < rho + b.radius + 0.15) return b.id;
  }
  if (!stalled) return std::nullopt;
  // ...or the carried body stalled next to one.
  std::optional<int> nearest;
  double nearest_gap = 0.5;
  for (const auto& b : beliefs_) {
    if (b.id == carried || b.held) continue;
    const double gap = (b.mean - carried_centre).norm() - rho - b.radius;
    if (gap < nearest_gap) {
      nearest_gap = gap;
      nearest = b.id;
    }
  }
  return nearest;
}

std::vector<Vec2> ActionExecutor::corridor(const Vec2& from, const Vec2& goal, double radius, int ignore_object,
                                           bool* found_out) const {
  // Breadth-first search over a grid of free centres for a disk of `radius` (the map as the
  // executor knows it, without `ignore_object`): the way the blocked release has to go.
  const auto box = geometry::boundingBox(knowledge_.workspace.boundary);
  const double h = params_.corridor_cell;
  const long nx = static_cast<long>(std::ceil((box.second.x() - box.first.x()) / h));
  const long ny = static_cast<long>(std::ceil((box.second.y() - box.first.y()) / h));
  auto centre = [&](long ix, long iy) { return Vec2(box.first.x() + (ix + 0.5) * h, box.first.y() + (iy + 0.5) * h); };
  auto index = [&](const Vec2& p) {
    return std::make_pair(std::clamp(static_cast<long>((p.x() - box.first.x()) / h), 0L, nx - 1),
                          std::clamp(static_cast<long>((p.y() - box.first.y()) / h), 0L, ny - 1));
  };
  std::vector<signed char> free(static_cast<std::size_t>(nx * ny), -1);
  auto isFree = [&](long ix, long iy) {
    auto& f = free[static_cast<std::size_t>(iy * nx + ix)];
    if (f < 0) f = freeForDisk(centre(ix, iy), radius, ignore_object) ? 1 : 0;
    return f == 1;
  };
  const auto start = index(from);
  const auto end = index(goal);
  std::vector<long> parent(static_cast<std::size_t>(nx * ny), -2);
  std::deque<std::pair<long, long>> queue{start};
  parent[static_cast<std::size_t>(start.second * nx + start.first)] = -1;
  bool found = false;
  while (!queue.empty()) {
    const auto c = queue.front();
    queue.pop_front();
    if (c == end) {
      found = true;
      break;
    }
    for (const auto& d : {std::make_pair(1L, 0L), std::make_pair(-1L, 0L), std::make_pair(0L, 1L), std::make_pair(0L, -1L)}) {
      const long ix = c.first + d.first, iy = c.second + d.second;
      if (ix < 0 || iy < 0 || ix >= nx || iy >= ny) continue;
      const auto k = static_cast<std::size_t>(iy * nx + ix);
      if (parent[k] != -2) continue;
      // The start and the goal cells may touch what the robot is next to.
      if (!(std::make_pair(ix, iy) == end) && !isFree(ix, iy)) continue;
      parent[k] = c.second * nx + c.first;
      queue.emplace_back(ix, iy);
    }
  }
  std::vector<Vec2> path;
  if (found_out != nullptr) *found_out = found;
  if (!found) return {from, goal};  // no grid path: the straight segment is the best guess
  for (long k = end.second * nx + end.first; k >= 0; k = parent[static_cast<std::size_t>(k)])
    path.push_back(centre(k % nx, k / nx));
  return path;
}

std::function<double(const Vec2&)> ActionExecutor::gridDistance(const Vec2& from, double radius,
                                                                  int ignore_object) const {
  // Breadth-first distances (4-connected, in metres) over the grid of free centres for a disk
  // of `radius`; infinity where unreachable.
  const auto box = geometry::boundingBox(knowledge_.workspace.boundary);
  const double h = params_.corridor_cell;
  const long nx = static_cast<long>(std::ceil((box.second.x() - box.first.x()) / h));
  const long ny = static_cast<long>(std::ceil((box.second.y() - box.first.y()) / h));
  auto centre = [=](long ix, long iy) { return Vec2(box.first.x() + (ix + 0.5) * h, box.first.y() + (iy + 0.5) * h); };
  auto index = [=](const Vec2& p) {
    return std::make_pair(std::clamp(static_cast<long>((p.x() - box.first.x()) / h), 0L, nx - 1),
                          std::clamp(static_cast<long>((p.y() - box.first.y()) / h), 0L, ny - 1));
  };
  auto dist = std::make_shared<std::vector<double>>(static_cast<std::size_t>(nx * ny), kInf);
  const auto start = index(from);
  (*dist)[static_cast<std::size_t>(start.second * nx + start.first)] = 0.0;
  std::deque<std::pair<long, long>> queue{start};
  while (!queue.empty()) {
    const auto c = queue.front();
    queue.pop_front();
    const double dc = (*dist)[static_cast<std::size_t>(c.second * nx + c.first)];
    for (const auto& d : {std::make_pair(1L, 0L), std::make_pair(-1L, 0L), std::make_pair(0L, 1L), std::make_pair(0L, -1L)}) {
      const long ix = c.first + d.first, iy = c.second + d.second;
      if (ix < 0 || iy < 0 || ix >= nx || iy >= ny) continue;
      auto& di = (*dist)[static_cast<std::size_t>(iy * nx + ix)];
      if (std::isfinite(di) || !freeForDisk(centre(ix, iy), radius, ignore_object)) continue;
      di = dc + h;
      queue.emplace_back(ix, iy);
    }
  }
  return [=](const Vec2& p) {
    const auto i = index(p);
    return (*dist)[static_cast<std::size_t>(i.second * nx + i.first)];
  };
}

std::optional<Vec2> ActionExecutor::dropPoint(int object, const Vec2& robot, const Vec2& goal) const {
  const ObjectBeliefState* b = belief(object);
  if (b == nullptr) return std::nullopt;
  const double r = knowledge_.robot.radius;
  double rho_max = 0.0;
  for (const auto& o : beliefs_) rho_max = std::max(rho_max, o.radius);
  // The way the blocked release goes (computed without j, paper Fix mode: x** must not block it).
  // Same disk as the carry's guide path, so x** stays off the way the release will take.
  const auto path = corridor(robot, goal, controller_->carriedBodyRadius(rho_max) + params_.carry_path_margin, object);
  const double keep_off = 2.0 * (r + rho_max) + b->radius;
  // How far the carried j has to go (on the grid, around walls): the cost, and reachability.
  const auto carry_distance =
      gridDistance(b->mean, controller_->carriedBodyRadius(b->radius) + params_.carry_path_margin, object);
  std::optional<Vec2> best;
  double best_cost = kInf;
  for (double ring : {1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0}) {
    for (int a = 0; a < 24; ++a) {
      const Vec2 c = b->mean + ring * heading(2.0 * M_PI * a / 24.0);
      // Room for the object, and for the robot on at least one side to set it down from.
      if (!freeForDisk(c, b->radius + params_.fix_clearance, object)) continue;
      bool approachable = false;
      for (int k = 0; k < 8 && !approachable; ++k)
        approachable = freeForDisk(c + (r + b->radius + 0.05) * heading(M_PI * k / 4.0), r + 0.1, object);
      if (!approachable) continue;
      if ((c - goal).norm() < keep_off) continue;
      double to_path = kInf;
      for (std::size_t k = 0; k + 1 < path.size(); ++k)
        to_path = std::min(to_path, geometry::distanceToSegment(path[k], path[k + 1], c));
      if (path.size() == 1) to_path = (path[0] - c).norm();
      if (to_path < keep_off) continue;
      bool in_region = false;
      for (const auto& region : knowledge_.regions)
        if (geometry::signedDistance(region.polygon, c) < b->radius + 0.1) in_region = true;
      if (in_region) continue;
      const double carried = carry_distance(c);
      if (!std::isfinite(carried)) continue;  // j could not be carried there
      const double cost = carried + 0.2 * (c - robot).norm();
      if (cost < best_cost) {
        best_cost = cost;
        best = c;
      }
    }
  }
  return best;
}

void ActionExecutor::finish(StepOutput& out, bool ok, FailureReason reason, const std::string& message) {
  out.outcome = ActionOutcome{current_->action.id, ok, reason, message};
  if (ok) {
    spdlog::info("reactive: action {} succeeded", current_->action.id);
  } else {
    spdlog::warn("reactive: action {} failed ({}): {}", current_->action.id, toString(reason), message);
  }
  current_.reset();
  out.v = 0.0;
  out.omega = 0.0;
}

void ActionExecutor::fail(const StepInput& in, StepOutput& out, FailureReason reason, const std::string& message) {
  Current& c = *current_;
  // (reconstruction) Fix mode is invisible to the symbolic controller (paper §V): a ReleaseObject
  // that fails inside it must leave the world as the symbolic layer believes it, object i in the
  // gripper, or its fallback (another release of i) cannot even start. So a failed sub-task first
  // sets down whatever blocker is held, grasps i again where it was put (its position is
  // remembered, paper Remark 1), and only then reports the release blocked.
  if (!c.restoring && c.fix_carried && in.held_object != *c.fix_carried && belief(*c.fix_carried) != nullptr) {
    spdlog::warn("reactive: Fix mode of action {} failed ({}: {}); taking object {} again before reporting it",
                 c.action.id, toString(reason), message, *c.fix_carried);
    c.restoring = std::make_pair(FailureReason::Blocked, "Fix mode failed (" + message + ")");
    c.agenda.clear();
    if (in.held_object != 0) c.agenda.push_back(Task::release(in.held_object));
    c.agenda.push_back(Task::grasp(*c.fix_carried, PlanReason::FixMode));
    c.plans = 0;  // the restoring grasp has its own budget of plans
    out.v = 0.0;
    out.omega = 0.0;
    return;
  }
  if (c.restoring) {
    finish(out, false, reason,
           c.restoring->second + "; then taking object " + std::to_string(*c.fix_carried) + " again failed: " + message);
    return;
  }
  finish(out, false, reason, message);
}

Command ActionExecutor::lawStep(const StepInput& in, StepOutput& out, const Vec2& target, DriveMode mode,
                                std::optional<double> carried_radius) const {
  // Every command is the reactive law's (forward, reverse or turning in place; see DriveMode).
  Observation o;
  o.pose = in.pose;
  o.scan = *in.scan;
  o.target = target;
  o.drive = mode;
  o.carried_radius = carried_radius;
  Command c;
  try {
    c = controller_->step(o);
  } catch (const std::invalid_argument& e) {
    spdlog::error("reactive: control step refused: {}", e.what());
    c = Command{};
    c.status = CommandStatus::kBlocked;
  }
  out.v = c.v;
  out.omega = c.omega;
  return c;
}

void ActionExecutor::startRecovery(const StepInput& in, Task& t) const {
  // (reconstruction) Recovery from a stall (Nav2's "back up" behaviour): the forward law only
  // drives forwards (v >= 0), so a body it pressed against an obstacle (rotation.yaml: into the
  // pillar in front of the gap at the end of the bay wall, det Dh 5 inside the wall's collar)
  // has an almost empty local free space ahead and stays there whatever the next target is.
  // The reverse law (DriveMode::kReverse) backs it out towards a point behind it, which gives
  // the forward law room again.
  if (!in.scan) return;
  double nearest = kInf;
  for (double rj : in.scan->ranges)
    if (std::isfinite(rj) && rj > in.scan->range_cutoff) nearest = std::min(nearest, rj);
  if (nearest > knowledge_.robot.radius + params_.recovery_trigger_gap) return;  // not pressed against anything
  t.recovery_from = in.pose.position;
  // The target lies goal_tolerance beyond the distance, so the law is still moving there.
  t.recovery_target =
      in.pose.position - (params_.recovery_distance + knowledge_.controller.goal_tolerance) * heading(in.pose.psi);
  t.recovery_start = in.time;
  spdlog::info("reactive: stalled {:.3f} m from an obstacle at {}: reverse law towards {}",
               nearest - knowledge_.robot.radius, geometry::toString(in.pose.position),
               geometry::toString(t.recovery_target));
}

bool ActionExecutor::recover(const StepInput& in, StepOutput& out, Task& t) {
  if (!t.recovery_from) return false;
  const double moved = (in.pose.position - *t.recovery_from).norm();
  if (moved < params_.recovery_distance &&
      in.time - t.recovery_start < params_.retreat_time) {
    const Command c = lawStep(in, out, t.recovery_target, DriveMode::kReverse);
    if (c.status == CommandStatus::kMoving) return true;
  }
  t.recovery_from.reset();
  t.path.clear();  // the next leg starts from here, with a fresh stall clock
  t.stall_target = Vec2(kInf, kInf);
  return false;
}

void ActionExecutor::requestPlan(const StepInput& in, StepOutput& out, Task& t, PlanReason reason) {
  ++current_->plans;
  if (reason != PlanReason::Initial && reason != PlanReason::FixMode) {
    ++status_.replans;
    status_.replan_reasons.push_back(reason);
  }
  PlanRequestOut req;
  req.request_id = next_request_id_++;
  req.reason = reason;
  auto& r = req.request;
  r.object_id = t.object;
  r.start = in.pose;
  for (const auto& b : beliefs_) {
    informative::PriorObject o;
    o.id = b.id;
    o.radius = b.radius;
    o.mean = b.mean;
    o.covariance = b.covariance;
    r.objects.push_back(o);
  }
  r.map = planningMap(t.object);
  r.robot_radius = knowledge_.robot.radius;
  r.sensor = knowledge_.sensor;
  r.eps = knowledge_.thresholds.eps;
  r.params = knowledge_.planner;
  r.params.seed = knowledge_.planner.seed + req.request_id;  // distinct, reproducible per request
  t.request_id = req.request_id;
  t.phase = Task::Phase::WaitPlan;
  t.plan_failure.reset();
  t.waypoints.clear();
  out.plan_request = req;
}

Vec2 ActionExecutor::guide(Task& t, const Vec2& body, const Vec2& goal, double radius, int ignore_object,
                           double now, double& remaining, double law_radius, double narrow_radius) const {
  // (reconstruction) A 4-connected grid path for a disk of `radius` (the law's body plus a
  // margin, so there is room to turn): the law avoids what it senses locally, the path gets
  // it around dead ends the greedy law cannot leave (rotation.yaml: the pillar 0.7 m from the
  // end of the bay wall, which also sits in the wall's collar). The law's target is a
  // look-ahead point on the path, the goal itself on the last stretch; `remaining` (the path
  // length left) is the progress measure of the stall check.
  if (t.path.empty()) {  // this leg starts (again): restart the stall clock
    t.best_distance = kInf;
    t.best_time = now;
  }
  bool refreshed = false;
  if (t.path.empty() || now - t.path_time > params_.carry_path_refresh || (t.path.back() - goal).norm() > 1e-9) {
    refreshed = true;
    // First a path wide enough to turn the body in place anywhere on it; failing that (a gap
    // the body passes only lengthwise) one for `narrow_radius`; failing that, straight on.
    bool found = false;
    t.path = corridor(body, goal, radius, ignore_object, &found);
    if (!found && narrow_radius > 0.0) t.path = corridor(body, goal, narrow_radius, ignore_object);
    std::reverse(t.path.begin(), t.path.end());  // from the body to the goal
    t.path.back() = goal;
    t.path_time = now;
    spdlog::debug("reactive: path from {} to {}: {} cells", geometry::toString(body), geometry::toString(goal),
                  t.path.size());
  }
  std::size_t nearest = 0;
  for (std::size_t k = 0; k < t.path.size(); ++k)
    if ((t.path[k] - body).norm() < (t.path[nearest] - body).norm()) nearest = k;
  remaining = (t.path[nearest] - body).norm();
  for (std::size_t k = nearest; k + 1 < t.path.size(); ++k) remaining += (t.path[k + 1] - t.path[k]).norm();
  // A new path measures progress anew (it may be longer than the last); the stall clock keeps
  // running, so a body that is stuck still stalls.
  if (refreshed && std::isfinite(t.best_distance)) t.best_distance = remaining;
  // The look-ahead point must lie outside the familiar polygons as the law dilates them (for
  // its body radius): a grid cell centre that clears the polygon by the grid's disk can still
  // be inside the law's dilated, simplified polygon near a corner, and the law stops dead on
  // such a target (rotation.yaml: (6.75, 6.75) by the end of the bay wall). So the farthest
  // usable path point within the look-ahead is taken.
  const auto law_map = controller_->map(law_radius);
  auto usable = [&](const Vec2& p) { return !law_map || !law_map->insideObstacle(p); };
  double along = 0.0;
  std::optional<Vec2> pick;
  for (std::size_t k = nearest; k + 1 < t.path.size(); ++k) {
    along += (t.path[k + 1] - t.path[k]).norm();
    if (along >= params_.carry_lookahead) {
      if (usable(t.path[k + 1]) || !pick) return t.path[k + 1];
      return *pick;
    }
    if (usable(t.path[k + 1])) pick = t.path[k + 1];
  }
  return goal;
}

bool ActionExecutor::drive(const StepInput& in, StepOutput& out, const Vec2& target, bool carrying,
                           std::optional<double> progress) {
  std::optional<double> carried_radius;
  if (carrying) {
    const ObjectBeliefState* b = belief(in.held_object);
    if (b != nullptr) carried_radius = b->radius;
  }
  Task& t = current_->agenda.front();
  // With a progress measure given (the remaining length of a guiding path), the moving
  // sub-target does not restart the stall clock.
  if (!progress && (t.stall_target - target).norm() > 1e-9) {
    t.stall_target = target;
    t.best_distance = kInf;
    t.best_time = in.time;
  }
  const Vec2 body = carried_radius
                        ? Vec2(in.pose.position + (knowledge_.robot.radius + *carried_radius) * heading(in.pose.psi))
                        : in.pose.position;
  const double distance = progress ? *progress : (body - target).norm();
  if (distance < t.best_distance - params_.stall_progress) {
    t.best_distance = distance;
    t.best_time = in.time;
  }
  const Command c = lawStep(in, out, target, DriveMode::kForward, carried_radius);
  spdlog::trace("reactive: t = {:.2f} x = {} psi = {:.2f} target {} -> v = {:.3f} omega = {:.3f} status {} safety {:.3f}{} model {} -> {} det Dh {:.3f} masked {}",
                in.time, geometry::toString(in.pose.position), in.pose.psi, geometry::toString(target), c.v,
                c.omega, static_cast<int>(c.status), c.safety_scale, c.safety_turn_only ? " (turn only)" : "",
                geometry::toString(c.model_position), geometry::toString(c.model_target), c.det_Dh, c.masked_rays);
  if (spdlog::should_log(spdlog::level::trace)) {
    const auto& rr = in.scan->ranges;
    const auto it = std::min_element(rr.begin(), rr.end());
    const std::size_t j = static_cast<std::size_t>(it - rr.begin());
    spdlog::trace("reactive:   nearest return {:.3f} m at bearing {:.2f} rad", *it, in.scan->angles[j]);
  }
  if (c.status == CommandStatus::kBlocked || c.status == CommandStatus::kInsideObstacle) {
    spdlog::debug("reactive: control law stopped ({}) at {} towards {}",
                  c.status == CommandStatus::kBlocked ? "empty local free space" : "inside a familiar obstacle",
                  geometry::toString(in.pose.position), geometry::toString(target));
  }
  // Stalled: no progress for stall_time (blocked bodies and empty free space count at once).
  return c.status == CommandStatus::kBlocked || c.status == CommandStatus::kInsideObstacle ||
         in.time - t.best_time > knowledge_.controller.stall_time;
}

void ActionExecutor::runAgenda(const StepInput& in, StepOutput& out) {
  const double r = knowledge_.robot.radius;
  const auto& th = knowledge_.thresholds;
  for (int guard = 0; guard < 8 && current_; ++guard) {  // a few instant transitions per step
    if (current_->agenda.empty()) {
      if (current_->restoring) {
        finish(out, false, current_->restoring->first,
               current_->restoring->second + "; object " + std::to_string(*current_->fix_carried) +
                   " is in the gripper again");
      } else {
        finish(out, true, FailureReason::None, "done");
      }
      return;
    }
    Task& t = current_->agenda.front();
    const ObjectBeliefState* b = belief(t.object);
    if (b == nullptr) {
      fail(in, out, FailureReason::Unreachable, "object " + std::to_string(t.object) + " does not exist");
      return;
    }
    switch (t.kind) {
      case Task::Kind::Grasp: {
        if (in.held_object == t.object) {  // already in hand
          current_->agenda.pop_front();
          continue;
        }
        if (in.held_object != 0) {
          fail(in, out, FailureReason::Gripper,
                 "cannot grasp object " + std::to_string(t.object) + " while holding " + std::to_string(in.held_object));
          return;
        }
        if (t.phase == Task::Phase::Start && !params_.informative) {
          // Baseline without informative planning: straight to the (prior) mean, grasp there.
          t.prior_mean = b->mean;
          t.phase = Task::Phase::Approach;
          spdlog::info("reactive: GraspObject({}) without informative planning: grasping at the mean {}",
                       t.object, geometry::toString(b->mean));
          continue;
        }
        if (t.phase == Task::Phase::Start) {
          requestPlan(in, out, t, t.plan_reason);
          status_.phase = "grasp " + std::to_string(t.object) + ": waiting for a plan";
          return;
        }
        if (t.phase == Task::Phase::WaitPlan) {
          if (t.plan_failure) {
            fail(in, out, FailureReason::NoPlan, "object " + std::to_string(t.object) + ": " + *t.plan_failure);
            return;
          }
          return;  // hold still while the planner works
        }
        if (t.phase == Task::Phase::Follow) {
          const std::size_t F = t.waypoints.size() - 1;  // index of x*
          if (t.k >= F) {
            // Past the last waypoint the target is x* (paper §V): approach it, measuring on the
            // way; the grasp itself waits until the object is localized.
            t.phase = Task::Phase::Approach;
            continue;
          }
          const auto& w = t.waypoints[t.k];
          status_.phase = "grasp " + std::to_string(t.object) + ": waypoint " + std::to_string(t.k) + "/" +
                          std::to_string(F - 1);
          if ((in.pose.position - w.position).norm() <= knowledge_.controller.waypoint_tolerance) {
            t.path.clear();  // the next leg has its own path and stall clock
            // At w(k): the replanning conditions of paper §V-B against the plan's statistics.
            const double det_online = b->covariance.determinant();
            const double deviation = (b->mean - w.mu_offline).norm();
            const Vec2 next = t.waypoints[t.k + 1].position;
            std::optional<PlanReason> trigger;
            // (ii) is checked first: when the online mean has left the plan's, the plan's
            // covariance was predicted at the wrong place too, so (ii) is the cause of both.
            if (deviation > th.eps_mu) {
              trigger = PlanReason::MeanDeviation;
              spdlog::info("reactive: replan (ii) at w({}): |mu_online - mu_offline| = {:.3f} m > eps_mu = {:.2f} m",
                           t.k, deviation, th.eps_mu);
            } else if (det_online > w.det_sigma_offline + th.eps_sigma) {
              trigger = PlanReason::Uncertainty;
              spdlog::info("reactive: replan (i) at w({}): det Sigma_online = {:.4g} > det Sigma_offline = {:.4g} + {:.1g}",
                           t.k, det_online, w.det_sigma_offline, th.eps_sigma);
            } else if (t.k + 1 < F && nearSensedSince(next, r, t.plan_time)) {
              trigger = PlanReason::WaypointInObstacle;
              spdlog::info("reactive: replan (iii) at w({}): w({}) = {} lies in an obstacle sensed since the plan",
                           t.k, t.k + 1, geometry::toString(next));
            }
            if (trigger && !params_.replan) {
              spdlog::info("reactive: replanning is off (baseline): following the plan on");
              trigger.reset();
            }
            if (trigger) {
              if (current_->plans > params_.max_replans) {
                fail(in, out, FailureReason::CannotLocalize,
                       "object " + std::to_string(t.object) + ": still replanning after " +
                           std::to_string(current_->plans) + " plans");
                return;
              }
              requestPlan(in, out, t, *trigger);
              return;
            }
            ++t.k;
            continue;
          }
          // (reconstruction) The waypoints are viewpoints planned for the robot's bare disk, often
          // with centimetres to spare (rotation.yaml: 1.6 cm from the end of the bay wall, between
          // it and a pillar). The law alone can sit at a fixed point in front of such a gap (the
          // waypoint inside the wall's collar maps far away in model space), and a new plan from
          // the same start gives the same waypoint. So the robot follows a grid path to w(k) (as
          // for the grasp approach), and a waypoint it still cannot reach is skipped: it is a place
          // to measure from, and the conditions at the next waypoint reached (or at x*) replan
          // when the measurements it would have given are missing.
          if (recover(in, out, t)) return;
          double remaining = 0.0;
          const Vec2 sub = guide(t, in.pose.position, w.position, r + params_.approach_path_margin, t.object,
                                 in.time, remaining, r, r + 0.02);
          if (drive(in, out, sub, false, remaining)) {
            startRecovery(in, t);
            ++t.skipped;
            spdlog::info("reactive: no progress towards w({}) = {} for {:.0f} s: skipping it ({} skipped)", t.k,
                         geometry::toString(w.position), knowledge_.controller.stall_time, t.skipped);
            if (t.skipped > params_.max_skipped_waypoints) {
              if (current_->plans > params_.max_replans || !params_.replan) {
                fail(in, out, FailureReason::Unreachable,
                     "waypoints of object " + std::to_string(t.object) + " cannot be reached");
                return;
              }
              t.skipped = 0;
              requestPlan(in, out, t, PlanReason::Stalled);
              return;
            }
            ++t.k;
            t.path.clear();
            t.stall_target = Vec2(kInf, kInf);
          }
          return;
        }
        if (t.phase == Task::Phase::Approach) {
          const Vec2 grasp_at = t.prior_mean.value_or(b->mean);
          if ((grasp_at - t.approach_for_mean).norm() > 0.02) {
            const auto point = graspPoint(t.object, grasp_at, in.pose.position, t.failed_approaches);
            if (!point) {
              fail(in, out, FailureReason::Unreachable,
                     "no free grasp point around object " + std::to_string(t.object));
              return;
            }
            t.approach = *point;
            t.approach_for_mean = grasp_at;
          }
          status_.phase = "grasp " + std::to_string(t.object) + ": approaching";
          if ((in.pose.position - t.approach).norm() <= params_.approach_tolerance) {
            if (!b->localized && params_.informative) {
              // At x* and still det Sigma_i > eps: grasping is unsafe (paper §II-B); plan anew
              // from the online belief.
              if (current_->plans > params_.max_replans || !params_.replan) {
                fail(in, out, FailureReason::CannotLocalize,
                       "det Sigma_" + std::to_string(t.object) + " = " + std::to_string(b->covariance.determinant()) +
                           " > eps = " + std::to_string(th.eps) + " after " + std::to_string(current_->plans) +
                           " plans");
                return;
              }
              spdlog::info("reactive: at x* with det Sigma_{} = {:.3g} > eps = {:.3g}: replanning", t.object,
                           b->covariance.determinant(), th.eps);
              requestPlan(in, out, t, PlanReason::Uncertainty);
              return;
            }
            t.phase = Task::Phase::Face;
            continue;
          }
          if (recover(in, out, t)) return;
          double remaining = 0.0;
          const Vec2 sub = guide(t, in.pose.position, t.approach, r + params_.approach_path_margin, t.object,
                                 in.time, remaining, r);
          if (drive(in, out, sub, false, remaining)) {
            startRecovery(in, t);
            t.path.clear();
            t.failed_approaches.push_back(t.approach);
            spdlog::info("reactive: no progress towards the grasp point {} of object {}", geometry::toString(t.approach),
                         t.object);
            if (++t.grip_retries > params_.max_grip_retries) {
              fail(in, out, FailureReason::Unreachable,
                     "cannot reach the grasp point " + geometry::toString(t.approach) + " of object " +
                         std::to_string(t.object));
              return;
            }
            t.approach_for_mean = Vec2(kInf, kInf);  // choose again
            t.stall_target = Vec2(kInf, kInf);
          }
          return;
        }
        if (t.phase == Task::Phase::Face) {
          const Vec2 face_at = t.prior_mean.value_or(b->mean);
          const Vec2 d = face_at - in.pose.position;
          const double bearing = geometry::wrapAngle(std::atan2(d.y(), d.x()) - in.pose.psi);
          status_.phase = "grasp " + std::to_string(t.object) + ": facing";
          if (std::abs(bearing) <= params_.face_tolerance) {
            GripperRequestOut g{next_gripper_id_++, true, t.object};
            t.gripper_id = g.command_id;
            t.gripper_answer.reset();
            t.phase = Task::Phase::WaitGrip;
            out.gripper = g;
            return;
          }
          // The law turning in place towards the object (a disk sweeps no new area doing so).
          lawStep(in, out, face_at, DriveMode::kTurn);
          return;
        }
        if (t.phase == Task::Phase::WaitGrip) {
          if (!t.gripper_answer) return;
          if (t.gripper_answer->first) return;  // popped above once RobotState shows it held
          if (++t.grip_retries > params_.max_grip_retries) {
            fail(in, out, FailureReason::Gripper, "grasp of object " + std::to_string(t.object) +
                                                           " refused: " + t.gripper_answer->second);
            return;
          }
          spdlog::info("reactive: grasp refused ({}); approaching again", t.gripper_answer->second);
          t.phase = Task::Phase::Approach;
          t.approach_for_mean = Vec2(kInf, kInf);
          return;
        }
        return;
      }
      case Task::Kind::Carry: {
        if (in.held_object != t.object) {
          fail(in, out, FailureReason::Gripper,
                 "ReleaseObject(" + std::to_string(t.object) + ") needs object " + std::to_string(t.object) +
                     " in the gripper");
          return;
        }
        const Vec2 centre = in.pose.position + (r + b->radius) * heading(in.pose.psi);
        status_.phase = "carry " + std::to_string(t.object) + " to " + geometry::toString(t.target);
        if ((centre - t.target).norm() <= knowledge_.controller.goal_tolerance) {
          current_->agenda.pop_front();
          continue;
        }
        // (reconstruction) The carried pair follows a grid path for its capsule (a disk of the
        // law's carried radius plus margin, so there is room to turn it): the law avoids what
        // it senses locally, the path gets it around dead ends the greedy law cannot leave
        // (rotation.yaml: a pillar 0.7 m from the end of the bay wall). The law's target is a
        // look-ahead point on the path, the goal itself on the last stretch.
        const Vec2 xc = in.pose.position + b->radius * heading(in.pose.psi);
        double remaining = 0.0;
        // Turning the pair in place sweeps the disk r + rho around x_c.
        const Vec2 sub = guide(t, xc, t.target, r + b->radius + params_.carry_path_margin, t.object, in.time, remaining,
                               controller_->carriedBodyRadius(b->radius),
                               controller_->carriedBodyRadius(b->radius) + params_.carry_path_margin);
        const bool stalled = drive(in, out, sub, true, remaining);
        if (t.release_goal) {
          if (const auto j = blockerOf(t.object, t.target, centre, stalled)) {
            // Fix mode: DisassembleObject(j, x**), then resume the release.
            if (status_.fix_episodes >= knowledge_.controller.max_fix_episodes) {
              fail(in, out, FailureReason::Blocked,
                     "object " + std::to_string(*j) + " blocks the release of " + std::to_string(t.object) +
                         " after " + std::to_string(status_.fix_episodes) + " Fix-mode episodes");
              return;
            }
            const auto drop = dropPoint(*j, in.pose.position, t.target);
            if (!drop) {
              fail(in, out, FailureReason::Blocked,
                     "object " + std::to_string(*j) + " blocks the release and there is no place x** to move it to");
              return;
            }
            ++status_.fix_episodes;
            spdlog::info("reactive: Fix mode: object {} blocks ReleaseObject({}); DisassembleObject({}, {})", *j,
                         t.object, *j, geometry::toString(*drop));
            const int i = t.object;
            current_->fix_carried = i;
            t.stall_target = Vec2(kInf, kInf);
            t.path.clear();  // resumed later from elsewhere
            current_->agenda.push_front(Task::grasp(i, PlanReason::FixMode));
            current_->agenda.push_front(Task::release(*j));
            current_->agenda.push_front(Task::carry(*j, *drop, false));
            current_->agenda.push_front(Task::grasp(*j, PlanReason::FixMode));
            current_->agenda.push_front(Task::release(i));
            out.v = 0.0;
            out.omega = 0.0;
            return;
          }
        }
        if (stalled) {
          fail(in, out, t.release_goal ? FailureReason::Unreachable : FailureReason::Blocked,
                 "carrying object " + std::to_string(t.object) + ": no progress towards " + geometry::toString(t.target));
        }
        return;
      }
      case Task::Kind::Release: {
        if (t.phase == Task::Phase::Start) {
          if (in.held_object != t.object) {
            fail(in, out, FailureReason::Gripper, "not holding object " + std::to_string(t.object));
            return;
          }
          GripperRequestOut g{next_gripper_id_++, false, t.object};
          t.gripper_id = g.command_id;
          t.phase = Task::Phase::WaitGrip;
          out.gripper = g;
          status_.phase = "release " + std::to_string(t.object);
          return;
        }
        if (!t.gripper_answer) return;
        if (!t.gripper_answer->first) {
          fail(in, out, FailureReason::Gripper, "release refused: " + t.gripper_answer->second);
          return;
        }
        if (in.held_object == t.object) return;  // until RobotState shows the gripper open
        if (t.phase == Task::Phase::WaitGrip) {
          t.phase = Task::Phase::BackOff;
          t.approach = in.pose.position;
          t.target = in.pose.position -
                     (params_.back_off_distance + knowledge_.controller.goal_tolerance) * heading(in.pose.psi);
          t.best_time = in.time;
        }
        // (reconstruction) Back off: the released object touches the front of the body, so the
        // forward law has no free space ahead (LF ends at the robot centre). The reverse law
        // (DriveMode::kReverse) drives it back towards a point back_off_distance behind, as
        // far as its local free space allows; then the next action starts with room to turn.
        const double moved = (in.pose.position - t.approach).norm();
        if (moved < params_.back_off_distance &&
            in.time - t.best_time < params_.retreat_time) {
          const Command c = lawStep(in, out, t.target, DriveMode::kReverse);
          if (c.status == CommandStatus::kMoving) {
            status_.phase = "release " + std::to_string(t.object) + ": backing off";
            return;
          }
        }
        out.v = 0.0;
        out.omega = 0.0;
        current_->agenda.pop_front();
        continue;
      }
    }
  }
}

}  // namespace rimp::reactive

#include "rimp/reactive/behaviours/disassemble.hpp"

#include "rimp/reactive/behaviours/carry_release.hpp"
#include "rimp/reactive/behaviours/grasp.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>

namespace rimp::reactive {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
Vec2 heading(double psi) { return {std::cos(psi), std::sin(psi)}; }

}  // namespace

bool settled(const ObjectBeliefState& b) { return !b.held && !b.task_region.empty(); }

bool occupiesTarget(const ExecutionContext& ctx, int carried, int object, const Vec2& goal) {
  const ObjectBeliefState* c = ctx.belief(carried);
  const ObjectBeliefState* b = ctx.belief(object);
  if (b == nullptr || b->held || object == carried) return false;
  const double rho = c != nullptr ? c->radius : 0.0;
  return (b->mean - goal).norm() < rho + b->radius + ctx.params.blocker_release_margin;
}

std::optional<int> blockerOf(const ExecutionContext& ctx, int carried, const Vec2& goal, const Vec2& carried_centre,
                             bool stalled) {
  const ObjectBeliefState* c = ctx.belief(carried);
  const double rho = c != nullptr ? c->radius : 0.0;
  // (reconstruction) Another object occupies the release spot...
  std::optional<int> settled_occupant;
  for (const auto& b : ctx.beliefs()) {
    if (!occupiesTarget(ctx, carried, b.id, goal)) continue;
    if (!settled(b)) return b.id;
    if (!settled_occupant) settled_occupant = b.id;
  }
  if (settled_occupant) return settled_occupant;
  if (!stalled) return std::nullopt;
  // ...or the carried body stalled next to one. The nearest within the gap is blamed, except
  // that an object the task already put in its region is blamed only when no other one is near:
  // moving it undoes the task (in a cyclic swap the carried body passes the goals filled
  // before), while the others can go anywhere.
  std::optional<int> nearest[2];  // [0] not settled, [1] settled
  double nearest_gap[2] = {ctx.params.blocker_stall_gap, ctx.params.blocker_stall_gap};
  for (const auto& b : ctx.beliefs()) {
    if (b.id == carried || b.held) continue;
    const double gap = (b.mean - carried_centre).norm() - rho - b.radius;
    const int k = settled(b) ? 1 : 0;
    if (gap < nearest_gap[k]) {
      nearest_gap[k] = gap;
      nearest[k] = b.id;
    }
  }
  return nearest[0] ? nearest[0] : nearest[1];
}

std::optional<Vec2> freeSpotInRegion(const ExecutionContext& ctx, int carried, const Vec2& goal,
                                     const Vec2& carried_centre) {
  const ObjectBeliefState* c = ctx.belief(carried);
  if (c == nullptr) return std::nullopt;
  const auto& P = ctx.params;
  // The region of the release: the one holding the target (its centroid), the nearest centroid
  // when regions overlap.
  const scenario::Region* region = nullptr;
  double region_d = kInf;
  for (const auto& g : ctx.knowledge.regions) {
    if (geometry::signedDistance(g.polygon, goal) > 0.0) continue;
    const double d = (g.centroid() - goal).norm();
    if (d < region_d) {
      region_d = d;
      region = &g;
    }
  }
  if (region == nullptr) return std::nullopt;
  const auto reach = ctx.map.search(carried_centre, ctx.controller.carriedBodyRadius(c->radius) + P.carry_path_margin,
                                    carried, ctx.beliefs());
  Vec2 lo = region->polygon.front(), hi = lo;
  for (const auto& v : region->polygon) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  std::optional<Vec2> best;
  double best_d = kInf;
  for (double x = lo.x(); x <= hi.x() + 1e-9; x += P.release_spot_step) {
    for (double y = lo.y(); y <= hi.y() + 1e-9; y += P.release_spot_step) {
      const Vec2 p(x, y);
      if (geometry::signedDistance(region->polygon, p) > 0.0) continue;  // the placement check: centre inside
      bool clear = true;
      for (const auto& b : ctx.beliefs())
        if (occupiesTarget(ctx, carried, b.id, p)) clear = false;
      if (!clear || !ctx.freeForDisk(p, c->radius + P.fix_clearance, carried)) continue;
      if (!std::isfinite(reach.distanceAt(p))) continue;
      const double d = (p - goal).norm();
      if (d < best_d) {
        best_d = d;
        best = p;
      }
    }
  }
  return best;
}

std::optional<Vec2> dropPoint(const ExecutionContext& ctx, int object, const Vec2& robot, const Vec2& goal) {
  const ObjectBeliefState* b = ctx.belief(object);
  if (b == nullptr) return std::nullopt;
  const auto& P = ctx.params;
  const double r = ctx.robotRadius();
  double rho_max = 0.0;
  for (const auto& o : ctx.beliefs()) rho_max = std::max(rho_max, o.radius);
  // The way the blocked release goes (computed without j, paper Fix mode: x** must not block it).
  // Same disk as the carry's guide path, so x** stays off the way the release will take. The
  // shortest such way, not the guide's clearance-preferring one: in a narrow bay the path
  // through its middle keeps x** out of the whole bay, and x** went through the 0.7 m gap at
  // its entrance instead (rotation.yaml; the guide's inflation is issue 10's, not Fix mode's).
  bool found = false;
  const auto path = ctx.corridor(robot, goal, ctx.controller.carriedBodyRadius(rho_max) + P.carry_path_margin, object,
                                 found, /*prefer_clearance=*/false);
  const double keep_off = 2.0 * (r + rho_max) + b->radius;
  // How far the carried j has to go (on the grid, around walls): the cost, and reachability.
  // With room to spare first; failing that, with the lethal clearance of the carry's narrow
  // guide path, which is how the pair got where it stands (issue 10, rooms: an object held in a
  // doorway, whose cells do not clear the wider disk, had no x** at all).
  const double carried = ctx.controller.carriedBodyRadius(b->radius);
  for (const double radius : {carried + P.carry_path_margin, ctx.narrowPathRadius(carried + P.carry_narrow_margin)}) {
    const auto carry = ctx.map.search(b->mean, radius, object, ctx.beliefs());
    std::optional<Vec2> best;
    double best_cost = kInf;
    for (double ring = P.drop_ring_min; ring <= P.drop_ring_max + 1e-9; ring += P.drop_ring_step) {
      for (int a = 0; a < P.drop_ring_samples; ++a) {
        const Vec2 c = b->mean + ring * heading(2.0 * M_PI * a / P.drop_ring_samples);
        // Room for the object, and for the robot on at least one side to set it down from.
        if (!ctx.freeForDisk(c, b->radius + P.fix_clearance, object)) continue;
        bool approachable = false;
        for (int k = 0; k < P.drop_approach_sides && !approachable; ++k)
          approachable = ctx.freeForDisk(c + (r + b->radius + P.drop_approach_gap) *
                                                 heading(2.0 * M_PI * k / P.drop_approach_sides),
                                         r + P.drop_approach_clearance, object);
        if (!approachable) continue;
        if ((c - goal).norm() < keep_off) continue;
        double to_path = kInf;
        for (std::size_t k = 0; k + 1 < path.size(); ++k)
          to_path = std::min(to_path, geometry::distanceToSegment(path[k], path[k + 1], c));
        if (path.size() == 1) to_path = (path[0] - c).norm();
        if (to_path < keep_off) continue;
        bool in_region = false;
        for (const auto& region : ctx.knowledge.regions)
          if (geometry::signedDistance(region.polygon, c) < b->radius + P.drop_region_margin) in_region = true;
        if (in_region) continue;
        const double way = carry.distanceAt(c);
        if (!std::isfinite(way)) continue;  // j could not be carried there
        const double cost = way + P.drop_robot_weight * (c - robot).norm();
        if (cost < best_cost) {
          best_cost = cost;
          best = c;
        }
      }
    }
    if (best) return best;
  }
  return std::nullopt;
}

DisassembleBehaviour::DisassembleBehaviour(int carried, int blocker, const Vec2& drop, const std::optional<Vec2>& aside)
    : carried_(carried), blocker_(blocker), drop_(drop) {
  if (aside)
    agenda_.push_back(std::make_unique<CarryReleaseBehaviour>(carried, *aside, false));
  else
    agenda_.push_back(CarryReleaseBehaviour::setDown(carried));
  agenda_.push_back(std::make_unique<GraspBehaviour>(blocker, PlanReason::FixMode));
  agenda_.push_back(std::make_unique<CarryReleaseBehaviour>(blocker, drop, false));
  agenda_.push_back(std::make_unique<GraspBehaviour>(carried, PlanReason::FixMode));
}

std::unique_ptr<DisassembleBehaviour> DisassembleBehaviour::putBack(int object, const Vec2& home,
                                                                   const geometry::Polygon& region) {
  std::unique_ptr<DisassembleBehaviour> d(new DisassembleBehaviour());
  d->blocker_ = object;
  d->drop_ = home;
  d->agenda_.push_back(std::make_unique<GraspBehaviour>(object, PlanReason::FixMode));
  auto carry = std::make_unique<CarryReleaseBehaviour>(object, home, false);
  if (region.size() >= 3) carry->acceptInside(region);
  d->agenda_.push_back(std::move(carry));
  return d;
}

std::unique_ptr<DisassembleBehaviour> DisassembleBehaviour::clearFirst(int carried, int blocker, const Vec2& drop) {
  std::unique_ptr<DisassembleBehaviour> d(new DisassembleBehaviour());
  d->carried_ = carried;
  d->blocker_ = blocker;
  d->drop_ = drop;
  d->agenda_.push_back(std::make_unique<GraspBehaviour>(blocker, PlanReason::FixMode));
  d->agenda_.push_back(std::make_unique<CarryReleaseBehaviour>(blocker, drop, false));
  d->agenda_.push_back(std::make_unique<GraspBehaviour>(carried, PlanReason::FixMode));
  return d;
}

std::string DisassembleBehaviour::name() const {
  if (carried_ == 0) return "put back " + std::to_string(blocker_) + " at " + geometry::toString(drop_);
  return "DisassembleObject(" + std::to_string(blocker_) + ", " + geometry::toString(drop_) + ")";
}

bool DisassembleBehaviour::waitingForPeer() const {
  return !agenda_.empty() && agenda_.front()->waitingForPeer();
}

const std::vector<plan::PlannedWaypoint>& DisassembleBehaviour::waypoints() const {
  return agenda_.empty() ? Behaviour::waypoints() : agenda_.front()->waypoints();
}

void DisassembleBehaviour::onPlan(ExecutionContext& ctx, std::uint64_t request_id,
                                  const plan::PlanResult& plan) {
  if (!agenda_.empty()) agenda_.front()->onPlan(ctx, request_id, plan);
}

void DisassembleBehaviour::onGripper(std::uint64_t command_id, bool accepted, const std::string& reason) {
  if (!agenda_.empty()) agenda_.front()->onGripper(command_id, accepted, reason);
}

BehaviourState DisassembleBehaviour::step(ExecutionContext& ctx, const StepInput& in, StepOutput& out) {
  if (agenda_.empty()) {
    if (restoring_ && carried_ == 0) return fail(restoring_->first, restoring_->second + "; set down instead");
    if (restoring_)
      return fail(restoring_->first,
                  restoring_->second + "; object " + std::to_string(carried_) + " is in the gripper again");
    return BehaviourState::Succeeded;
  }
  Behaviour& front = *agenda_.front();
  if (ctx.belief(front.object()) == nullptr)
    return subFailed(ctx, in, out,
                     {FailureReason::Unreachable, "object " + std::to_string(front.object()) + " does not exist"});
  const BehaviourState s = front.tick(ctx, in, out);
  if (s == BehaviourState::Succeeded) {
    agenda_.pop_front();
    return BehaviourState::Again;
  }
  if (s == BehaviourState::Failed) return subFailed(ctx, in, out, front.result());
  return s;
}

BehaviourState DisassembleBehaviour::subFailed(ExecutionContext& ctx, const StepInput& in, StepOutput& out,
                                               const BehaviourResult& r) {
  // (reconstruction) Fix mode is invisible to the symbolic controller (paper §V): a ReleaseObject
  // that fails inside it must leave the world as the symbolic layer believes it, object i in the
  // gripper, or its fallback (another release of i) cannot even start. So a failed sub-step first
  // sets down whatever blocker is held, grasps i again where it was put (its position is
  // remembered, paper Remark 1), and only then reports the release blocked.
  if (carried_ == 0) {  // a put-back: leave the gripper empty, as the finished release did
    if (!restoring_ && in.held_object != 0) {
      spdlog::warn("reactive: putting object {} back failed ({}: {}); setting it down here", blocker_,
                   toString(r.reason), r.message);
      restoring_ = std::make_pair(r.reason, "putting object " + std::to_string(blocker_) + " back failed (" +
                                                r.message + ")");
      agenda_.clear();
      agenda_.push_back(CarryReleaseBehaviour::setDown(in.held_object));
      out.v = 0.0;
      out.omega = 0.0;
      return BehaviourState::Running;
    }
    return fail(r.reason, restoring_ ? restoring_->second + "; then setting it down failed: " + r.message
                                     : "putting object " + std::to_string(blocker_) + " back failed: " + r.message);
  }
  if (!restoring_ && in.held_object != carried_ && ctx.belief(carried_) != nullptr) {
    spdlog::warn("reactive: Fix mode failed ({}: {}); taking object {} again before reporting it", toString(r.reason),
                 r.message, carried_);
    restoring_ = std::make_pair(FailureReason::Blocked, "Fix mode failed (" + r.message + ")");
    agenda_.clear();
    if (in.held_object != 0) agenda_.push_back(CarryReleaseBehaviour::setDown(in.held_object));
    agenda_.push_back(std::make_unique<GraspBehaviour>(carried_, PlanReason::FixMode));
    ctx.plans = 0;  // the restoring grasp has its own budget of plans
    out.v = 0.0;
    out.omega = 0.0;
    return BehaviourState::Running;
  }
  if (restoring_)
    return fail(r.reason, restoring_->second + "; then taking object " + std::to_string(carried_) +
                              " again failed: " + r.message);
  return fail(r.reason, r.message);
}

std::string TakeAgainBehaviour::name() const {
  return inner_ ? inner_->name() : "take " + std::to_string(object_) + " again for its release";
}

BehaviourState TakeAgainBehaviour::step(ExecutionContext& ctx, const StepInput& in, StepOutput& out) {
  if (!inner_) {
    if (in.held_object == object_) return BehaviourState::Succeeded;
    if (in.held_object != 0)
      return fail(FailureReason::Gripper, "taking object " + std::to_string(object_) + " again needs an empty gripper (" +
                                              std::to_string(in.held_object) + " is in it)");
    // Only an occupant the task has not placed: a settled() one is the release's own decision
    // (another spot of the region, or Blocked), made once the object is carried there. So is
    // one the robot set down that is not localized: only a release applied while the
    // controller was down leaves such a belief (restoreBeliefs widens it), and the object may
    // well stand elsewhere; readings on the way settle that. (Any other belief counts by its
    // mean, as in the release's own Fix-mode check.)
    std::optional<int> occupant;
    for (const auto& b : ctx.beliefs())
      if (!settled(b) && (b.localized || !b.placed) && occupiesTarget(ctx, object_, b.id, target_)) {
        occupant = b.id;
        break;
      }
    std::optional<Vec2> drop;
    if (occupant && ctx.status.fix_episodes < ctx.knowledge.controller.max_fix_episodes)
      drop = dropPoint(ctx, *occupant, in.pose.position, target_);
    if (drop) {
      ++ctx.status.fix_episodes;
      spdlog::info("reactive: Fix mode before taking object {} again: object {} stands on the release target {}; "
                   "DisassembleObject({}, {})",
                   object_, *occupant, geometry::toString(target_), *occupant, geometry::toString(*drop));
      inner_ = DisassembleBehaviour::clearFirst(object_, *occupant, *drop);
    } else {
      if (occupant)
        spdlog::info("reactive: object {} stands on the release target {}, no x** for it now: taking object {} "
                     "first, the release decides",
                     *occupant, geometry::toString(target_), object_);
      inner_ = std::make_unique<GraspBehaviour>(object_);
    }
  }
  const BehaviourState s = inner_->tick(ctx, in, out);
  if (s == BehaviourState::Failed) return fail(inner_->result().reason, inner_->result().message);
  return s;
}

std::string SetAsideBehaviour::name() const {
  return inner_ ? inner_->name() : "set " + std::to_string(object_) + " aside";
}

BehaviourState SetAsideBehaviour::step(ExecutionContext& ctx, const StepInput& in, StepOutput& out) {
  if (!inner_) {
    if (in.held_object != object_)
      return fail(FailureReason::Gripper, "setting object " + std::to_string(object_) + " aside needs it in the gripper");
    if (const auto drop = dropPoint(ctx, object_, in.pose.position, away_from_)) {
      spdlog::info("reactive: object {} is held but not the release's: setting it aside at {}, clear of the way to {}",
                   object_, geometry::toString(*drop), geometry::toString(away_from_));
      inner_ = std::make_unique<CarryReleaseBehaviour>(object_, *drop, false);
    } else {
      spdlog::info("reactive: object {} is held but not the release's, no x** clear of the way to {}: setting it "
                   "down here",
                   object_, geometry::toString(away_from_));
      inner_ = CarryReleaseBehaviour::setDown(object_);
      here_ = true;
    }
  }
  const BehaviourState s = inner_->tick(ctx, in, out);
  if (s != BehaviourState::Failed) return s;
  if (here_ || in.held_object != object_) return fail(inner_->result().reason, inner_->result().message);
  spdlog::warn("reactive: setting object {} aside failed ({}); setting it down here", object_, inner_->result().message);
  inner_ = CarryReleaseBehaviour::setDown(object_);
  here_ = true;
  out.v = 0.0;
  out.omega = 0.0;
  return BehaviourState::Running;
}

}  // namespace rimp::reactive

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

std::optional<int> blockerOf(const ExecutionContext& ctx, int carried, const Vec2& goal, const Vec2& carried_centre,
                             bool stalled) {
  const ObjectBeliefState* c = ctx.belief(carried);
  const double rho = c != nullptr ? c->radius : 0.0;
  // (reconstruction) Another object occupies the release spot...
  for (const auto& b : ctx.beliefs()) {
    if (b.id == carried || b.held) continue;
    if ((b.mean - goal).norm() < rho + b.radius + ctx.params.blocker_release_margin) return b.id;
  }
  if (!stalled) return std::nullopt;
  // ...or the carried body stalled next to one.
  std::optional<int> nearest;
  double nearest_gap = ctx.params.blocker_stall_gap;
  for (const auto& b : ctx.beliefs()) {
    if (b.id == carried || b.held) continue;
    const double gap = (b.mean - carried_centre).norm() - rho - b.radius;
    if (gap < nearest_gap) {
      nearest_gap = gap;
      nearest = b.id;
    }
  }
  return nearest;
}

std::optional<Vec2> dropPoint(const ExecutionContext& ctx, int object, const Vec2& robot, const Vec2& goal) {
  const ObjectBeliefState* b = ctx.belief(object);
  if (b == nullptr) return std::nullopt;
  const auto& P = ctx.params;
  const double r = ctx.robotRadius();
  double rho_max = 0.0;
  for (const auto& o : ctx.beliefs()) rho_max = std::max(rho_max, o.radius);
  // The way the blocked release goes (computed without j, paper Fix mode: x** must not block it).
  // Same disk as the carry's guide path, so x** stays off the way the release will take.
  bool found = false;
  const auto path =
      ctx.corridor(robot, goal, ctx.controller.carriedBodyRadius(rho_max) + P.carry_path_margin, object, found);
  const double keep_off = 2.0 * (r + rho_max) + b->radius;
  // How far the carried j has to go (on the grid, around walls): the cost, and reachability.
  const auto carry = ctx.map.search(b->mean, ctx.controller.carriedBodyRadius(b->radius) + P.carry_path_margin,
                                    object, ctx.beliefs());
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
      const double carried = carry.distanceAt(c);
      if (!std::isfinite(carried)) continue;  // j could not be carried there
      const double cost = carried + P.drop_robot_weight * (c - robot).norm();
      if (cost < best_cost) {
        best_cost = cost;
        best = c;
      }
    }
  }
  return best;
}

DisassembleBehaviour::DisassembleBehaviour(int carried, int blocker, const Vec2& drop)
    : carried_(carried), blocker_(blocker), drop_(drop) {
  agenda_.push_back(CarryReleaseBehaviour::setDown(carried));
  agenda_.push_back(std::make_unique<GraspBehaviour>(blocker, PlanReason::FixMode));
  agenda_.push_back(std::make_unique<CarryReleaseBehaviour>(blocker, drop, false));
  agenda_.push_back(std::make_unique<GraspBehaviour>(carried, PlanReason::FixMode));
}

std::string DisassembleBehaviour::name() const {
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

}  // namespace rimp::reactive

#include "rimp/reactive/behaviours/carry_release.hpp"

#include "rimp/reactive/behaviours/disassemble.hpp"
#include "rimp/reactive/behaviours/grasp.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace rimp::reactive {
namespace {

Vec2 heading(double psi) { return {std::cos(psi), std::sin(psi)}; }

// The region the task released object j in (none when it has no record).
const scenario::Region* taskRegionOf(const ExecutionContext& ctx, int j) {
  const ObjectBeliefState* b = ctx.belief(j);
  return b != nullptr ? ctx.knowledge.region(b->task_region) : nullptr;
}

// Whether the displaced object j no longer stands where the task wants it: outside the region of
// its placement record (farther than goal_tolerance from `home` when it has none).
bool outOfPlace(const ExecutionContext& ctx, int j, const Vec2& home) {
  const ObjectBeliefState* b = ctx.belief(j);
  if (b == nullptr) return false;
  if (const scenario::Region* region = taskRegionOf(ctx, j))
    return geometry::signedDistance(region->polygon, b->mean) > 0.0;
  return (b->mean - home).norm() > ctx.knowledge.controller.goal_tolerance;
}

std::string whereIs(const ExecutionContext& ctx, int j) {
  const ObjectBeliefState* b = ctx.belief(j);
  if (b == nullptr) return "object " + std::to_string(j) + " (unknown)";
  return "object " + std::to_string(j) + " at " + geometry::toString(b->mean) +
         (b->task_region.empty() ? std::string() : ", outside " + b->task_region);
}

// settleDebts' steps that put nothing back.
constexpr int kSetDown = 0;
constexpr int kGraspAgain = -1;

}  // namespace

std::string CarryReleaseBehaviour::name() const {
  return target_ ? "carry " + std::to_string(object_) + " to " + geometry::toString(*target_)
                 : "set down " + std::to_string(object_);
}

std::unique_ptr<CarryReleaseBehaviour> CarryReleaseBehaviour::putBacks(int object,
                                                                       std::vector<std::pair<int, Vec2>> displaced) {
  auto b = std::make_unique<CarryReleaseBehaviour>(object, std::nullopt, false);
  b->phase_ = Phase::PutBack;
  b->displaced_ = std::move(displaced);
  return b;
}

void CarryReleaseBehaviour::owe(const std::vector<std::pair<int, Vec2>>& displaced) {
  for (const auto& d : displaced) {
    bool known = false;
    for (const auto& e : displaced_) known = known || e.first == d.first;
    if (!known) displaced_.push_back(d);
  }
}

void CarryReleaseBehaviour::start(ExecutionContext& ctx, const StepInput& in) {
  guide_ = ctx.makeGuide();
  progress_ = ctx.makeProgressChecker();
}

bool CarryReleaseBehaviour::waitingForPeer() const {
  if (!debts_.empty()) return debts_.front().second->waitingForPeer();
  if (fix_) return fix_->waitingForPeer();
  if (put_back_) return put_back_->waitingForPeer();
  if (!regrasp_.empty()) return regrasp_.front()->waitingForPeer();
  return phase_ == Phase::WaitGrip && !gripper_answer_;
}

const std::vector<plan::PlannedWaypoint>& CarryReleaseBehaviour::waypoints() const {
  if (!debts_.empty()) return debts_.front().second->waypoints();
  if (put_back_) return put_back_->waypoints();
  if (fix_) return fix_->waypoints();
  return regrasp_.empty() ? Behaviour::waypoints() : regrasp_.front()->waypoints();
}

void CarryReleaseBehaviour::onPlan(ExecutionContext& ctx, std::uint64_t request_id,
                                   const plan::PlanResult& plan) {
  if (!debts_.empty()) debts_.front().second->onPlan(ctx, request_id, plan);
  else if (fix_) fix_->onPlan(ctx, request_id, plan);
  else if (put_back_) put_back_->onPlan(ctx, request_id, plan);
  else if (!regrasp_.empty()) regrasp_.front()->onPlan(ctx, request_id, plan);
}

void CarryReleaseBehaviour::onGripper(std::uint64_t command_id, bool accepted, const std::string& reason) {
  if (!debts_.empty()) {
    debts_.front().second->onGripper(command_id, accepted, reason);
    return;
  }
  if (fix_) {
    fix_->onGripper(command_id, accepted, reason);
    return;
  }
  if (put_back_) {
    put_back_->onGripper(command_id, accepted, reason);
    return;
  }
  if (!regrasp_.empty()) {
    regrasp_.front()->onGripper(command_id, accepted, reason);
    return;
  }
  if (phase_ != Phase::WaitGrip || gripper_id_ != command_id) return;
  gripper_answer_ = std::make_pair(accepted, reason);
}

BehaviourState CarryReleaseBehaviour::step(ExecutionContext& ctx, const StepInput& in, StepOutput& out) {
  if (owed_failure_) return settleDebts(ctx, in, out);
  const BehaviourState s = proceed(ctx, in, out);
  if (s != BehaviourState::Failed || displaced_.empty()) return s;
  return settleDebts(ctx, in, out);
}

BehaviourState CarryReleaseBehaviour::settleDebts(ExecutionContext& ctx, const StepInput& in, StepOutput& out) {
  out.v = 0.0;
  out.omega = 0.0;
  if (!owed_failure_) {
    // The release failed (Fix mode itself, the ladder, a later Fix episode refused...) after
    // Fix mode had carried off objects the task had placed. Reporting now would leave them at
    // x**: the task undone, and nobody left who knows it. So they go back first.
    owed_failure_ = result_;
    fix_.reset();
    put_back_.reset();
    regrasp_.clear();
    rung_.reset();
    std::vector<std::pair<int, Vec2>> owed;
    for (const auto& d : displaced_)
      if (outOfPlace(ctx, d.first, d.second)) owed.push_back(d);
    displaced_.clear();
    if (owed.empty()) return BehaviourState::Failed;  // Fix mode failed before moving them
    const int held = in.held_object;
    if (held != 0) debts_.emplace_back(kSetDown, setDown(held));
    for (const auto& [j, home] : owed) {
      const scenario::Region* region = taskRegionOf(ctx, j);
      debts_.emplace_back(j, DisassembleBehaviour::putBack(j, home, region != nullptr ? region->polygon
                                                                                      : geometry::Polygon{}));
    }
    // The symbolic controller believes object_ in the gripper while its release has not
    // succeeded: it is taken again when it was held.
    if (held == object_)
      debts_.emplace_back(kGraspAgain, std::make_unique<GraspBehaviour>(object_, PlanReason::FixMode));
    spdlog::warn("reactive: ReleaseObject({}) failed ({}); first putting back {} object(s) Fix mode moved out of "
                 "the task's regions",
                 object_, owed_failure_->message, owed.size());
    ctx.plans = 0;
    ctx.status.phase = "release " + std::to_string(object_) + ": putting back what Fix mode moved";
    return BehaviourState::Running;
  }
  auto note = [&](const std::string& what) { debts_note_ += (debts_note_.empty() ? "" : "; ") + what; };
  while (!debts_.empty()) {
    const int kind = debts_.front().first;
    Behaviour& b = *debts_.front().second;
    BehaviourState s = BehaviourState::Failed;
    std::string why = "object " + std::to_string(b.object()) + " does not exist";
    if (ctx.belief(b.object()) != nullptr) {
      s = b.tick(ctx, in, out);
      why = b.result().message;
    }
    if (s == BehaviourState::Running) return s;
    if (s == BehaviourState::Again) continue;
    const bool ok = s == BehaviourState::Succeeded;
    if (kind > 0) {
      note(ok ? "object " + std::to_string(kind) + " put back at " + geometry::toString(ctx.belief(kind)->mean)
              : "left " + whereIs(ctx, kind) + " (putting it back failed: " + why + ")");
    } else if (kind == kGraspAgain) {
      note(ok ? "object " + std::to_string(object_) + " is in the gripper again"
              : "object " + std::to_string(object_) + " not grasped again: " + why);
    } else if (!ok) {
      // Nothing can be put back with the gripper full.
      note("setting down object " + std::to_string(b.object()) + " failed: " + why);
      debts_.pop_front();
      for (const auto& d : debts_)
        if (d.first > 0) note("left " + whereIs(ctx, d.first));
      debts_.clear();
      break;
    }
    if (kind > 0 && !ok) spdlog::warn("reactive: left {}", whereIs(ctx, kind));
    debts_.pop_front();
    ctx.plans = 0;  // each grasp of the way back has its own budget of plans
    out.v = 0.0;
    out.omega = 0.0;
  }
  return fail(owed_failure_->reason, owed_failure_->message + "; " + debts_note_);
}

BehaviourState CarryReleaseBehaviour::proceed(ExecutionContext& ctx, const StepInput& in, StepOutput& out) {
  if (fix_) {
    const BehaviourState s = fix_->tick(ctx, in, out);
    if (s == BehaviourState::Failed) return fail(fix_->result().reason, fix_->result().message);
    if (s != BehaviourState::Succeeded) return s;
    fix_.reset();  // object i is in the gripper again: resume the release from here
  }
  if (!regrasp_.empty()) {
    // The ladder's last rung: set the object down, grasp it again from another side.
    Behaviour& r = *regrasp_.front();
    const BehaviourState s = r.tick(ctx, in, out);
    if (s == BehaviourState::Failed) {
      ladder_.note(r.name() + " failed: " + r.result().message);
      regrasp_.clear();
      if (!restoring_ && in.held_object == 0) {
        // Leave the world as the symbolic controller believes it (the object in the gripper),
        // as a failed Fix mode does: grasp it again from any side, then report Blocked.
        restoring_ = true;
        regrasp_.push_back(std::make_unique<GraspBehaviour>(object_, PlanReason::Initial));
        ctx.plans = 0;
        out.v = 0.0;
        out.omega = 0.0;
        return BehaviourState::Running;
      }
      return blocked("setting it down and grasping it again failed");
    }
    if (s != BehaviourState::Succeeded) return s;
    regrasp_.pop_front();
    if (!regrasp_.empty()) return BehaviourState::Again;
    if (restoring_) {
      ladder_.note("grasped again from any side at " + geometry::toString(in.pose.position));
      return blocked("grasping it from another side failed");
    }
    ladder_.note("grasped again from " + geometry::toString(in.pose.position));
    spdlog::info("reactive: recovery: object {} is in the gripper again; carrying it on", object_);
    guide_->reset();
    return BehaviourState::Again;
  }
  switch (phase_) {
    case Phase::Carry: return carry(ctx, in, out);
    case Phase::Release:
      if (in.held_object != object_) return fail(FailureReason::Gripper, "not holding object " + std::to_string(object_));
      gripper_id_ = ctx.gripper(out, false, object_);
      phase_ = Phase::WaitGrip;
      ctx.status.phase = "release " + std::to_string(object_);
      return BehaviourState::Running;
    case Phase::WaitGrip:
    case Phase::BackOff:
      if (!gripper_answer_) return BehaviourState::Running;
      if (!gripper_answer_->first) return fail(FailureReason::Gripper, "release refused: " + gripper_answer_->second);
      if (in.held_object == object_) return BehaviourState::Running;  // until RobotState shows the gripper open
      if (phase_ == Phase::WaitGrip) {
        phase_ = Phase::BackOff;
        // (reconstruction) Back off: the released object touches the front of the body, so the
        // forward law has no free space ahead (LF ends at the robot centre); the reverse law
        // drives it back, and the next action starts with room to turn.
        back_off_.start(ctx, in, ctx.params.back_off_distance);
      }
      if (back_off_.step(ctx, in, out) == BackUp::State::Running) {
        ctx.status.phase = "release " + std::to_string(object_) + ": backing off";
        return BehaviourState::Running;
      }
      out.v = 0.0;
      out.omega = 0.0;
      if (displaced_.empty()) return BehaviourState::Succeeded;
      phase_ = Phase::PutBack;
      return BehaviourState::Again;
    case Phase::PutBack: return putBack(ctx, in, out);
  }
  return BehaviourState::Running;
}

BehaviourState CarryReleaseBehaviour::putBack(ExecutionContext& ctx, const StepInput& in, StepOutput& out) {
  // Object i is released where the task wants it; now every object the task had placed and Fix
  // mode moved goes back where the task had released it (issue 10, problem 3), so that this
  // release does not undo an earlier one. Its belief follows the gripper as in any carry, and its
  // record (task_region) never changed: it is back in that region when this ends.
  while (!displaced_.empty() || put_back_) {
    if (!put_back_) {
      const auto [j, home] = displaced_.front();
      spdlog::info("reactive: putting object {} back at {} (Fix mode moved it out of region {})", j,
                   geometry::toString(home), ctx.belief(j) != nullptr ? ctx.belief(j)->task_region : "?");
      const ObjectBeliefState* bj = ctx.belief(j);
      const scenario::Region* region = bj != nullptr ? ctx.knowledge.region(bj->task_region) : nullptr;
      put_back_ = DisassembleBehaviour::putBack(j, home, region != nullptr ? region->polygon : geometry::Polygon{});
      ctx.plans = 0;  // the grasp of the way back has its own budget of plans
    }
    const BehaviourState s = put_back_->tick(ctx, in, out);
    if (s == BehaviourState::Running) return s;
    if (s == BehaviourState::Again) continue;
    if (s == BehaviourState::Failed) {
      // Object i is released: the action did what it was asked. The object left out of its
      // region is reported (and the run summary's placement check counts it).
      spdlog::warn("reactive: ReleaseObject({}) done, but {}", object_, put_back_->result().message);
    }
    put_back_.reset();
    displaced_.erase(displaced_.begin());
  }
  out.v = 0.0;
  out.omega = 0.0;
  return BehaviourState::Succeeded;
}

BehaviourState CarryReleaseBehaviour::carry(ExecutionContext& ctx, const StepInput& in, StepOutput& out) {
  const auto& P = ctx.params;
  const double r = ctx.robotRadius();
  const ObjectBeliefState& b = *ctx.belief(object_);
  const Vec2 target = *target_;
  if (in.held_object != object_)
    return fail(FailureReason::Gripper, "ReleaseObject(" + std::to_string(object_) + ") needs object " +
                                            std::to_string(object_) + " in the gripper");
  if (rung_) {  // a rung of the recovery ladder backs off first
    if (retreat_.step(ctx, in, out) == BackUp::State::Running) return BehaviourState::Running;
    return afterBackOff(ctx, in, out);
  }
  const Vec2 centre = in.pose.position + (r + b.radius) * heading(in.pose.psi);
  ctx.status.phase = "carry " + std::to_string(object_) + " to " + geometry::toString(target);
  if ((centre - target).norm() <= ctx.knowledge.controller.goal_tolerance) {
    phase_ = Phase::Release;
    return BehaviourState::Again;
  }
  // (reconstruction) The carried pair follows the guide for its capsule (a disk of the law's
  // carried radius plus margin, so there is room to turn it): the law avoids what it senses
  // locally, the guide gets it around dead ends the greedy law cannot leave. Turning the pair
  // in place sweeps the disk r + rho around x_c.
  // Failing a path with room to turn, the lengthwise one is searched for the law's own carried
  // radius plus carry_narrow_margin (ExecutionContext::narrowPathRadius; issue 10: with
  // carry_path_margin on top, 0.8-0.9 m doors had no path at all and the pair was sent straight
  // at the wall). The inflation cost keeps either path in the middle of a door.
  const Vec2 xc = in.pose.position + b.radius * heading(in.pose.psi);
  const double carried = ctx.controller.carriedBodyRadius(b.radius);
  const double narrow = ctx.narrowPathRadius(carried + P.carry_narrow_margin);
  const GuideAnswer a = ctx.guide(*guide_, *progress_,
                                  {xc, target, r + b.radius + P.carry_path_margin, narrow, carried, object_, in.time});
  const bool stalled = ctx.drive(in, out, a.target, b.radius, a.remaining, *progress_);
  if (release_goal_) {
    auto j = blockerOf(ctx, object_, target, centre, stalled);
    if (j && settled(*ctx.belief(*j)) && occupiesTarget(ctx, object_, *j, target)) {
      // The task put j on this target (overlapping regions, or two objects for one region):
      // another free spot of the region is a choice that leaves j alone.
      if (const auto spot = freeSpotInRegion(ctx, object_, target, centre)) {
        spdlog::info("reactive: object {} stands where the task put it, on the release target {} of {}; releasing "
                     "at {} in the same region instead",
                     *j, geometry::toString(target), object_, geometry::toString(*spot));
        target_ = *spot;
        guide_->reset();
        out.v = 0.0;
        out.omega = 0.0;
        return BehaviourState::Running;
      }
      // Moving j off the target and back would put it where i goes: the two releases exclude
      // each other here, which the symbolic controller has to hear about.
      return fail(FailureReason::Blocked, "object " + std::to_string(*j) + " stands on the release target " +
                                              geometry::toString(target) + " where the task put it (" +
                                              ctx.belief(*j)->task_region + "), and that region has no other "
                                              "free spot for object " + std::to_string(object_));
    }
    if (j) {
      // Fix mode: DisassembleObject(j, x**), then resume the release.
      if (ctx.status.fix_episodes >= ctx.knowledge.controller.max_fix_episodes)
        return fail(FailureReason::Blocked, "object " + std::to_string(*j) + " blocks the release of " +
                                                std::to_string(object_) + " after " +
                                                std::to_string(ctx.status.fix_episodes) + " Fix-mode episodes");
      const auto drop = dropPoint(ctx, *j, in.pose.position, target);
      if (!drop)
        return fail(FailureReason::Blocked, "object " + std::to_string(*j) +
                                                " blocks the release and there is no place x** to move it to");
      ++ctx.status.fix_episodes;
      spdlog::info("reactive: Fix mode: object {} blocks ReleaseObject({}); DisassembleObject({}, {})", *j, object_,
                   *j, geometry::toString(*drop));
      const ObjectBeliefState& bj = *ctx.belief(*j);
      bool known = false;
      for (const auto& d : displaced_) known = known || d.first == *j;
      if (settled(bj) && !known) {
        // No other object blocks: j has to move although the task put it in its region; it goes
        // back there once i is released (the first position only, if Fix mode takes it twice).
        spdlog::info("reactive: object {} was placed in {} by the task; it will be put back at {}", *j,
                     bj.task_region, geometry::toString(bj.mean));
        displaced_.emplace_back(*j, bj.mean);
      }
      // i is set down where it is, unless that leaves no way to any grasp point of j while
      // there is one with i out of the way (issue 10, rooms: i set down in a doorway with j
      // just past it, every side of j cut off): then i is first carried to a spot of its own,
      // chosen as x** is, off the way to j.
      std::optional<Vec2> aside;
      auto what_if = ctx.beliefs();
      for (auto& o : what_if)
        if (o.id == object_) o.held = false;
      auto without_i = what_if;
      without_i.erase(std::remove_if(without_i.begin(), without_i.end(),
                                     [&](const ObjectBeliefState& o) { return o.id == object_; }),
                      without_i.end());
      for (auto& o : what_if)
        if (o.id == object_) o.mean = centre;
      if (!graspReachable(ctx, *j, in.pose.position, what_if) &&
          graspReachable(ctx, *j, in.pose.position, without_i)) {
        aside = dropPoint(ctx, object_, in.pose.position, bj.mean);
        spdlog::info("reactive: object {} set down at {} would cut off every grasp point of object {}: {}", object_,
                     geometry::toString(centre), *j,
                     aside ? "carrying it to " + geometry::toString(*aside) + " first"
                           : std::string("no spot off the way to it, setting it down here"));
      }
      fix_ = std::make_unique<DisassembleBehaviour>(object_, *j, *drop, aside);
      guide_->reset();  // resumed later from elsewhere
      out.v = 0.0;
      out.omega = 0.0;
      return BehaviourState::Running;
    }
  }
  if (stalled && accept_ && geometry::signedDistance(*accept_, centre) <= 0.0) {
    spdlog::info("reactive: carrying {}: stalled {:.3f} m from {}, inside its region: releasing here", object_,
                 (centre - target).norm(), geometry::toString(target));
    phase_ = Phase::Release;
    return BehaviourState::Again;
  }
  if (stalled) {
    // Issue 10, problem 5: one stall is not yet proof that the release cannot be done. The
    // recovery ladder runs first; only when it is used up is the action Blocked.
    stall_ = CarryRecovery::Stall{in.pose.position, centre, target, progress_->idle(in.time)};
    spdlog::info("reactive: {} carrying object {} towards {} (object at {}, {:.2f} m short)",
                 progress_->stallCause(in.time), object_, geometry::toString(target), geometry::toString(centre),
                 (centre - target).norm());
    return recover(ctx, in, out, ladder_.next(ctx, *stall_));
  }
  return BehaviourState::Running;
}

BehaviourState CarryReleaseBehaviour::blocked(const std::string& why) {
  const std::string what = "carrying object " + std::to_string(object_) + " to " + geometry::toString(*target_) +
                           ": no progress, " + why + "; recovery tried: " + ladder_.tried();
  spdlog::warn("reactive: {}", what);
  return fail(FailureReason::Blocked, what);
}

BehaviourState CarryReleaseBehaviour::recover(ExecutionContext& ctx, const StepInput& in, StepOutput& out,
                                              std::optional<CarryRecovery::Rung> rung) {
  const auto& P = ctx.params;
  const ObjectBeliefState& b = *ctx.belief(object_);
  out.v = 0.0;
  out.omega = 0.0;
  avoid_.reset();
  // No back off into something the map knows behind the robot (the rear may be out of the
  // scan's field of view): the BackOff rung is skipped, the others start where the robot is.
  const bool room = roomBehind(ctx, in.pose, P.recovery_distance, object_);
  while (!room && rung == CarryRecovery::Rung::BackOff) rung = ladder_.skip(ctx, "no room behind the robot");
  while (rung == CarryRecovery::Rung::Reroute) {
    if (P.guide == "none") {
      rung = ladder_.skip(ctx, "no guide (--guide none)");
      continue;
    }
    const Vec2 xc = in.pose.position + b.radius * heading(in.pose.psi);
    avoid_ = rerouteAround(ctx, *stall_, xc, ctx.controller.carriedBodyRadius(b.radius) + P.carry_path_margin, object_);
    if (avoid_) break;
    rung = ladder_.skip(ctx, "no route of the guide around the stalled spot");
  }
  if (!rung) return blocked("every rung of the recovery ladder used");
  rung_ = rung;
  retreat_from_ = in.pose.position;
  if (room) retreat_.start(ctx, in, P.recovery_distance);
  else ladder_.note("no back off: no room behind the robot");
  ctx.status.phase = "carry " + std::to_string(object_) + ": recovery (" + toString(*rung) + ")";
  spdlog::info("reactive: recovery ladder, stall {}: {} for object {}{}", ladder_.stalls(), toString(*rung), object_,
               room ? ", backing off " + std::to_string(P.recovery_distance).substr(0, 4) + " m first"
                    : " (no room behind: no back off)");
  return BehaviourState::Running;
}

BehaviourState CarryReleaseBehaviour::afterBackOff(ExecutionContext& ctx, const StepInput& in, StepOutput& out) {
  const double r = ctx.robotRadius();
  const ObjectBeliefState& b = *ctx.belief(object_);
  const auto rung = *rung_;
  rung_.reset();
  char moved[64];
  std::snprintf(moved, sizeof moved, "backed off %.2f m", (in.pose.position - retreat_from_).norm());
  ladder_.note(moved);
  out.v = 0.0;
  out.omega = 0.0;
  guide_->reset();  // a new leg from here, with its own stall clock
  switch (rung) {
    case CarryRecovery::Rung::BackOff: break;
    case CarryRecovery::Rung::Reroute:
      ctx.avoid.push_back(*avoid_);
      // The greedy law cuts towards a far look-ahead point (into the wall beside a doorway, say):
      // on the other route the sub-target lies no farther ahead than the spot's radius, so the
      // law follows the path closely and does not cut back across the spot.
      guide_ = ctx.makeGuide(std::min(ctx.params.carry_lookahead, avoid_->radius));
      ladder_.note("routing around " + geometry::toString(avoid_->centre) + " within " +
                   std::to_string(avoid_->radius).substr(0, 4) + " m");
      break;
    case CarryRecovery::Rung::Regrasp: {
      const Vec2 centre = in.pose.position + (r + b.radius) * heading(in.pose.psi);
      auto excluded = heldSide(ctx, object_, centre, in.pose.position);
      auto why = whyNotSetDown(ctx, object_, centre);
      // Setting it down only helps when another side has a free grasp point.
      if (!why && !graspPoint(ctx, object_, centre, in.pose.position, excluded))
        why = "no free grasp point on another side of " + geometry::toString(centre);
      if (why) {
        const auto next = ladder_.skip(ctx, *why);
        return next ? recover(ctx, in, out, next) : blocked("no safe spot to set the object down");
      }
      ladder_.note("setting it down at " + geometry::toString(centre));
      regrasp_.push_back(CarryReleaseBehaviour::setDown(object_));
      regrasp_.push_back(std::make_unique<GraspBehaviour>(object_, PlanReason::Initial, std::move(excluded)));
      ctx.plans = 0;  // the grasp again has its own budget of plans
      spdlog::info("reactive: recovery: setting object {} down at {} to grasp it again from another side", object_,
                   geometry::toString(centre));
      return BehaviourState::Running;
    }
  }
  return BehaviourState::Running;
}

}  // namespace rimp::reactive

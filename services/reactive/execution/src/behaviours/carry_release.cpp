#include "rimp/reactive/behaviours/carry_release.hpp"

#include "rimp/reactive/behaviours/disassemble.hpp"

#include <spdlog/spdlog.h>

#include <cmath>

namespace rimp::reactive {
namespace {

Vec2 heading(double psi) { return {std::cos(psi), std::sin(psi)}; }

}  // namespace

std::string CarryReleaseBehaviour::name() const {
  return target_ ? "carry " + std::to_string(object_) + " to " + geometry::toString(*target_)
                 : "set down " + std::to_string(object_);
}

void CarryReleaseBehaviour::start(ExecutionContext& ctx, const StepInput& in) {
  guide_ = ctx.makeGuide();
  progress_ = ctx.makeProgressChecker();
}

bool CarryReleaseBehaviour::waitingForPeer() const {
  if (fix_) return fix_->waitingForPeer();
  if (put_back_) return put_back_->waitingForPeer();
  return phase_ == Phase::WaitGrip && !gripper_answer_;
}

const std::vector<plan::PlannedWaypoint>& CarryReleaseBehaviour::waypoints() const {
  if (put_back_) return put_back_->waypoints();
  return fix_ ? fix_->waypoints() : Behaviour::waypoints();
}

void CarryReleaseBehaviour::onPlan(ExecutionContext& ctx, std::uint64_t request_id,
                                   const plan::PlanResult& plan) {
  if (fix_) fix_->onPlan(ctx, request_id, plan);
  if (put_back_) put_back_->onPlan(ctx, request_id, plan);
}

void CarryReleaseBehaviour::onGripper(std::uint64_t command_id, bool accepted, const std::string& reason) {
  if (fix_) {
    fix_->onGripper(command_id, accepted, reason);
    return;
  }
  if (put_back_) {
    put_back_->onGripper(command_id, accepted, reason);
    return;
  }
  if (phase_ != Phase::WaitGrip || gripper_id_ != command_id) return;
  gripper_answer_ = std::make_pair(accepted, reason);
}

BehaviourState CarryReleaseBehaviour::step(ExecutionContext& ctx, const StepInput& in, StepOutput& out) {
  if (fix_) {
    const BehaviourState s = fix_->tick(ctx, in, out);
    if (s == BehaviourState::Failed) return fail(fix_->result().reason, fix_->result().message);
    if (s != BehaviourState::Succeeded) return s;
    fix_.reset();  // object i is in the gripper again: resume the release from here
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
  const Vec2 xc = in.pose.position + b.radius * heading(in.pose.psi);
  const double carried = ctx.controller.carriedBodyRadius(b.radius);
  const GuideAnswer a = ctx.guide(
      *guide_, *progress_,
      {xc, target, r + b.radius + P.carry_path_margin, carried + P.carry_path_margin, carried, object_, in.time});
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
      fix_ = std::make_unique<DisassembleBehaviour>(object_, *j, *drop);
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
  if (stalled)
    return fail(release_goal_ ? FailureReason::Unreachable : FailureReason::Blocked,
                "carrying object " + std::to_string(object_) + ": no progress towards " + geometry::toString(target));
  return BehaviourState::Running;
}

}  // namespace rimp::reactive

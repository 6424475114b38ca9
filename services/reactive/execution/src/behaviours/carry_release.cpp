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
  return phase_ == Phase::WaitGrip && !gripper_answer_;
}

const std::vector<plan::PlannedWaypoint>& CarryReleaseBehaviour::waypoints() const {
  return fix_ ? fix_->waypoints() : Behaviour::waypoints();
}

void CarryReleaseBehaviour::onPlan(ExecutionContext& ctx, std::uint64_t request_id,
                                   const plan::PlanResult& plan) {
  if (fix_) fix_->onPlan(ctx, request_id, plan);
}

void CarryReleaseBehaviour::onGripper(std::uint64_t command_id, bool accepted, const std::string& reason) {
  if (fix_) {
    fix_->onGripper(command_id, accepted, reason);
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
      return BehaviourState::Succeeded;
  }
  return BehaviourState::Running;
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
    if (const auto j = blockerOf(ctx, object_, target, centre, stalled)) {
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
      fix_ = std::make_unique<DisassembleBehaviour>(object_, *j, *drop);
      guide_->reset();  // resumed later from elsewhere
      out.v = 0.0;
      out.omega = 0.0;
      return BehaviourState::Running;
    }
  }
  if (stalled)
    return fail(release_goal_ ? FailureReason::Unreachable : FailureReason::Blocked,
                "carrying object " + std::to_string(object_) + ": no progress towards " + geometry::toString(target));
  return BehaviourState::Running;
}

}  // namespace rimp::reactive

#include "rimp/reactive/behaviours/recovery.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>

namespace rimp::reactive {

void BackUp::start(const ExecutionContext& ctx, const StepInput& in, double distance) {
  from_ = in.pose.position;
  distance_ = distance;
  target_ = in.pose.position -
            (distance + ctx.knowledge.controller.goal_tolerance) * Vec2(std::cos(in.pose.psi), std::sin(in.pose.psi));
  start_time_ = in.time;
}

bool BackUp::startIfPressed(const ExecutionContext& ctx, const StepInput& in) {
  if (!in.scan) return false;
  double nearest = std::numeric_limits<double>::infinity();
  for (double rj : in.scan->ranges)
    if (std::isfinite(rj) && rj > in.scan->range_cutoff) nearest = std::min(nearest, rj);
  if (nearest > ctx.robotRadius() + ctx.params.recovery_trigger_gap) return false;  // not pressed against anything
  start(ctx, in, ctx.params.recovery_distance);
  spdlog::info("reactive: stalled {:.3f} m from an obstacle at {}: reverse law towards {}", nearest - ctx.robotRadius(),
               geometry::toString(in.pose.position), geometry::toString(target_));
  return true;
}

BackUp::State BackUp::step(const ExecutionContext& ctx, const StepInput& in, StepOutput& out) {
  if (!from_) return State::Idle;
  const double moved = (in.pose.position - *from_).norm();
  if (moved < distance_ && in.time - start_time_ < ctx.params.retreat_time) {
    const Command c = ctx.lawStep(in, out, target_, DriveMode::kReverse);
    if (c.status == CommandStatus::kMoving) return State::Running;
  }
  from_.reset();
  return State::Finished;
}

}  // namespace rimp::reactive

// Drives out of contact (Nav2's "back up" behaviour): the forward law only drives forwards
// (v >= 0), so a body pressed against an obstacle, or one that just set an object down in front
// of it, has an almost empty local free space ahead and stays there whatever the next target
// is. The reverse law (DriveMode::kReverse) backs it out towards a point behind it, as far as
// its local free space allows, which gives the forward law room again.
#pragma once

#include "rimp/reactive/execution_context.hpp"

#include <optional>

namespace rimp::reactive {

class BackUp {
 public:
  enum class State { Idle, Running, Finished };

  /// Backs up `distance` [m] from the pose of `in` (the target lies goal_tolerance beyond it,
  /// so the law is still moving there), for at most params.retreat_time.
  void start(const ExecutionContext& ctx, const StepInput& in, double distance);
  /// Starts a recovery backing up params.recovery_distance when the nearest return lies within
  /// r + params.recovery_trigger_gap (pressed against something); returns whether it started.
  bool startIfPressed(const ExecutionContext& ctx, const StepInput& in);
  /// One step: Running with the reverse law's command in out; Finished once (moved the distance,
  /// out of time or the law cannot move), then Idle.
  State step(const ExecutionContext& ctx, const StepInput& in, StepOutput& out);
  bool active() const { return from_.has_value(); }
  const Vec2& target() const { return target_; }

 private:
  std::optional<Vec2> from_;
  Vec2 target_{0.0, 0.0};
  double distance_{0.0};
  double start_time_{0.0};
};

}  // namespace rimp::reactive

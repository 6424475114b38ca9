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

#include <string>
#include <vector>

namespace rimp::reactive {

/// The recovery ladder of a stalled carry (Nav2's recovery behaviours, run as a bounded sequence
/// before a failure is reported, as its behaviour tree's RecoveryNode does): a single "no
/// progress" while carrying is not yet proof that the release cannot be done. Each stall takes
/// the first rung with a try left, in order
///   BackOff   the reverse law backs the pair off (recovery_distance), the carry goes on;
///   Reroute   back off, then the guide routes around the stalled spot (ExecutionContext::avoid);
///   Regrasp   back off, set the object down, grasp it again from another side, carry on;
/// at most recovery_backoffs, recovery_reroutes and recovery_regrasps times. Once none is left
/// the action is Blocked, and tried() is the evidence: every stall and what each rung did.
class CarryRecovery {
 public:
  enum class Rung { BackOff, Reroute, Regrasp };
  struct Stall {
    Vec2 robot;    ///< where the robot stood
    Vec2 carried;  ///< the carried object's centre
    Vec2 target;   ///< where it was to go
    double idle{0.0};  ///< seconds without progress
  };

  /// The rung for this stall (recorded with its evidence), or none when every rung is used up.
  std::optional<Rung> next(const ExecutionContext& ctx, const Stall& stall);
  /// The rung given by next() cannot run (why): records it, and gives the following one.
  std::optional<Rung> skip(const ExecutionContext& ctx, const std::string& why);
  /// Appends what the running rung did to its record.
  void note(const std::string& what);
  /// "stall 1 at (x, y) ...: back off (moved 0.30 m); stall 2 ...: ...".
  std::string tried() const;
  int stalls() const { return static_cast<int>(log_.size()); }
  int used(Rung rung) const { return used_[static_cast<int>(rung)]; }

 private:
  std::optional<Rung> take(const ExecutionContext& ctx);
  int used_[3]{0, 0, 0};
  std::vector<std::string> log_;
};

const char* toString(CarryRecovery::Rung rung);

/// Reroute: the spot the guide keeps away from, centred on the stalled carried object, of radius
/// recovery_avoid_radius shrunk to leave the target `body_radius` outside it; none when that
/// leaves less than a corridor cell, or when no corridor for `body_radius` goes around it.
std::optional<ExecutionContext::Avoid> rerouteAround(ExecutionContext& ctx, const CarryRecovery::Stall& stall,
                                                     const Vec2& body, double body_radius, int object);

/// Whether the robot disk (with recovery_trigger_gap) is free on the sensed map all along the
/// straight way `distance` behind `pose`: the scan may not cover the rear (a field of view of
/// 180 deg), and the reverse law only sees what the scan shows. ignore_object: the held one.
bool roomBehind(const ExecutionContext& ctx, const geometry::Pose2& pose, double distance, int ignore_object);

/// Regrasp: whether object (radius rho) may be set down with its centre at `centre`: its disk
/// clears every obstacle and other object by regrasp_clearance and lies outside every task region.
std::optional<std::string> whyNotSetDown(const ExecutionContext& ctx, int object, const Vec2& centre);

/// Regrasp: grasp points excluded for the new grasp (GraspBehaviour's `excluded`): the ring
/// around `centre` within regrasp_turn of the side the robot at `robot` holds it from.
std::vector<Vec2> heldSide(const ExecutionContext& ctx, int object, const Vec2& centre, const Vec2& robot);

}  // namespace rimp::reactive

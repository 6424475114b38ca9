// GraspObject(i) (paper §V): ask the informative planner for waypoints, follow them measuring
// on the way (replanning when the monitor fires), approach x* (a grasp point on the ring around
// the online mean), wait there until the object is localized, face it and grip.
#pragma once

#include "rimp/reactive/behaviours/behaviour.hpp"
#include "rimp/reactive/behaviours/recovery.hpp"

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace rimp::reactive {

/// Whether gripping `object` (centred at `centre`) from `point` fits: the robot disk at point
/// clears everything but the object by `clearance`, and the carried pair right after the grip
/// (the carrying law's disk of carriedBodyRadius(rho) at point + rho e, e towards the object)
/// by params.grasp_pair_clearance.
bool graspPoseFits(const ExecutionContext& ctx, int object, const Vec2& centre, const Vec2& point, double clearance);
/// The same over `beliefs` instead of the tracker's (a what-if: an object set down elsewhere).
bool graspPoseFits(const ExecutionContext& ctx, int object, const Vec2& centre, const Vec2& point, double clearance,
                   const std::vector<ObjectBeliefState>& beliefs);

/// A grasp point for `object` on the ring of radius r + rho + approach_margin around `centre`,
/// where graspPoseFits with params.grasp_clearance if any does, else with
/// params.grasp_min_clearance; never within failed_approach_radius of a `failed` one. Of those,
/// the one with the shortest way from `from` on the corridor grid for the robot disk (the
/// approach guide's narrow radius); the nearest in a straight line where the grid reaches none.
std::optional<Vec2> graspPoint(const ExecutionContext& ctx, int object, const Vec2& centre, const Vec2& from,
                               const std::vector<Vec2>& failed = {});

/// Whether, with the objects as in `beliefs`, the robot disk at `from` has a way on the corridor
/// grid to a grasp point of `object` (at its mean in `beliefs`) that fits with
/// params.grasp_min_clearance. Fix mode asks it before setting the carried object down.
bool graspReachable(const ExecutionContext& ctx, int object, const Vec2& from,
                    const std::vector<ObjectBeliefState>& beliefs);

class GraspBehaviour final : public Behaviour {
 public:
  enum class Phase { Start, WaitPlan, Follow, Approach, Face, WaitGrip };

  /// excluded: grasp points never chosen (as if their approach had failed): the recovery ladder
  /// grasps an object again from another side than the one it stalled with.
  explicit GraspBehaviour(int object, PlanReason reason = PlanReason::Initial, std::vector<Vec2> excluded = {})
      : object_(object), reason_(reason), failed_approaches_(std::move(excluded)) {}
  std::string name() const override { return "grasp " + std::to_string(object_); }
  int object() const override { return object_; }
  void start(ExecutionContext& ctx, const StepInput& in) override;
  BehaviourState step(ExecutionContext& ctx, const StepInput& in, StepOutput& out) override;
  void onPlan(ExecutionContext& ctx, std::uint64_t request_id, const plan::PlanResult& plan) override;
  void onGripper(std::uint64_t command_id, bool accepted, const std::string& reason) override;
  bool waitingForPeer() const override;
  const std::vector<plan::PlannedWaypoint>& waypoints() const override { return waypoints_; }
  Phase phase() const { return phase_; }

 private:
  BehaviourState follow(ExecutionContext& ctx, const StepInput& in, StepOutput& out, const ObjectBeliefState& b);
  BehaviourState approach(ExecutionContext& ctx, const StepInput& in, StepOutput& out, const ObjectBeliefState& b);
  BehaviourState requestPlan(ExecutionContext& ctx, const StepInput& in, StepOutput& out, PlanReason reason);

  /// Within the tolerance of w(k): is the measurement the planner predicted there taken?
  struct Visit {
    enum Kind {
      NotPredicted,  ///< the planner counted no measurement at w(k): visited
      Taken,         ///< a reading of the object this step (or it is localized): visited
      Missed,        ///< the object's mean is in view as the planner models it, no reading: visited, a miss
      NotTaken,      ///< provably not here (why says so): visited, recorded with the condition that follows
      DriveOn,       ///< not yet: drive on to `aim`
      TurnOn,        ///< in range and in line of sight, outside the field of view: turn towards mu
    } kind{NotPredicted};
    Vec2 aim{0.0, 0.0};
    std::string why;
  };
  Visit visitAt(const ExecutionContext& ctx, const StepInput& in, const ObjectBeliefState& b,
                const plan::PlannedWaypoint& w) const;

  int object_;
  PlanReason reason_;
  Phase phase_{Phase::Start};
  std::uint64_t request_id_{0};
  double plan_time_{0.0};
  std::optional<std::string> plan_failure_;
  std::vector<plan::PlannedWaypoint> waypoints_;  // w(0..F), then x*
  std::size_t k_{1};
  int skipped_{0};                       // waypoints skipped since the last plan (unreachable)
  plan::PlanningMap plan_map_;           // the map of the request the plan answers (what its predictions used)
  bool driving_on_{false};               // within the tolerance of w(k), driving on to its measurement
  double turn_since_{-1.0};              // turning at w(k) towards mu since then (-1: not turning)
  bool looked_at_mean_{false};           // at x*, a repeated request: turned to face the mean once
  double look_since_{-1.0};              // ... since then (-1: not turning)
  Vec2 approach_{0.0, 0.0};
  Vec2 approach_for_mean_{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};  // the mean approach_ was chosen for
  int grip_retries_{0};
  std::vector<Vec2> failed_approaches_;  // grasp points the robot could not reach
  std::optional<Vec2> prior_mean_;       // ExecutorParams::informative off: where it grasps
  std::uint64_t gripper_id_{0};
  std::optional<std::pair<bool, std::string>> gripper_answer_;
  std::unique_ptr<GlobalGuide> guide_;
  std::optional<ProgressChecker> progress_;
  BackUp recovery_;
};

}  // namespace rimp::reactive

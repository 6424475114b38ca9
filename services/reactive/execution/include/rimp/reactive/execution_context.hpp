// What every behaviour of the executor works with: the parts (belief tracker, sensed map, the
// reactive law, the replan monitor), the action's counters, and the few services they share
// (drive the law towards a target with a progress check, ask for a plan, command the gripper).
// The executor owns one and hands it to the behaviour it runs.
#pragma once

#include "rimp/reactive/belief_tracker.hpp"
#include "rimp/reactive/controller.hpp"
#include "rimp/reactive/execution_types.hpp"
#include "rimp/reactive/executor_params.hpp"
#include "rimp/reactive/guide.hpp"
#include "rimp/reactive/progress_checker.hpp"
#include "rimp/reactive/replan_monitor.hpp"
#include "rimp/reactive/sensed_map.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace rimp::reactive {

class ExecutionContext {
 public:
  ExecutionContext(const scenario::Knowledge& knowledge, const ExecutorParams& params,
                   const ReactiveController& controller, BeliefTracker& beliefs, SensedMap& map)
      : knowledge(knowledge), params(params), controller(controller), tracker(beliefs), map(map),
        monitor(knowledge.thresholds) {}

  const scenario::Knowledge& knowledge;
  const ExecutorParams& params;
  const ReactiveController& controller;
  BeliefTracker& tracker;
  SensedMap& map;
  ReplanMonitor monitor;
  ExecutorStatus status;     ///< of the running action
  int plans{0};              ///< plan requests of the running action (its budget: params.max_replans)
  double now{0.0};           ///< time of the step being run
  geometry::Pose2 pose;      ///< pose of the step being run
  /// Spots the corridor searches (guide, Fix mode) route around during the running action: where
  /// a carried object stalled (the recovery ladder's other route). Inside one, a cell is free only
  /// as far from its centre as the search's start, so a start inside one can still leave it.
  struct Avoid {
    Vec2 centre;
    double radius;
  };
  std::vector<Avoid> avoid;

  /// Grasp points whose approach failed (no progress), per object, with where the object was
  /// then. Kept across actions, unlike `avoid`: a blocked release that the symbolic controller
  /// retries runs Fix mode's grasp of the same blocker again, which drove to the same points
  /// (the nearest ones that fit) and failed the same way until the time limit. A grasp excludes
  /// them as it excludes its own failed points; they lapse once the object has moved by more
  /// than params.failed_approach_radius (it is not where they failed).
  void recordFailedApproach(int object, const Vec2& point);
  std::vector<Vec2> failedApproaches(int object) const;

  const std::vector<ObjectBeliefState>& beliefs() const { return tracker.beliefs(); }
  const ObjectBeliefState* belief(int id) const { return tracker.belief(id); }
  double robotRadius() const { return knowledge.robot.radius; }

  bool freeForDisk(const Vec2& p, double radius, int ignore_object) const {
    return map.freeForDisk(p, radius, ignore_object, beliefs());
  }
  /// Cell centres from `from` to `goal` for a disk of `radius`; {from, goal} when none (found false).
  /// prefer_clearance: the guide's inflation cost (params.guide_inflation_*); false: the shortest.
  std::vector<Vec2> corridor(const Vec2& from, const Vec2& goal, double radius, int ignore_object,
                             bool& found, bool prefer_clearance = true) const;

  /// The lethal clearance of a lengthwise guide path (GuideRequest::narrow_radius) for a body
  /// that needs `clearance`: half a corridor cell less, because the middle of a gap lies within
  /// half a cell of some cell centre, so a gap the body fits is never lost to where the grid
  /// falls (issue 10: doorways of hard rooms had no path at all). The inflation cost of the
  /// search keeps the path in the middle of the gap.
  double narrowPathRadius(double clearance) const { return clearance - 0.5 * params.corridor_cell; }

  /// A fresh guide of the kind params.guide names, and a fresh progress checker.
  /// lookahead: the grid guide's look-ahead instead of params.carry_lookahead (the recovery
  /// ladder's other route follows its path closely).
  std::unique_ptr<GlobalGuide> makeGuide(std::optional<double> lookahead = std::nullopt) const;
  ProgressChecker makeProgressChecker() const {
    return ProgressChecker(params.stall_progress, knowledge.controller.stall_time, params.progress_reroutes,
                           params.law_stop_time);
  }
  /// Asks the guide for the law's target. A new leg towards another goal restarts the progress
  /// check; a new leg or a new route towards the same goal is a reroute (ProgressChecker: a
  /// fresh baseline at most params.progress_reroutes times without a gain on the best).
  GuideAnswer guide(GlobalGuide& guide, ProgressChecker& progress, const GuideRequest& request) const;

  /// One step of the reactive law (forward, reverse or turning in place; every command is the
  /// law's); writes v, omega into out. Without a scan in `in` it commands zero velocity and
  /// returns status kMoving with v = omega = 0 (no sight, no motion, no verdict).
  Command lawStep(const StepInput& in, StepOutput& out, const Vec2& target, DriveMode mode,
                  std::optional<double> carried_radius = std::nullopt) const;
  /// The forward law towards target (carried_radius: carrying an object of that radius), with
  /// `remaining` as the progress measure. True when stalled: the law stopped (blocked, inside a
  /// familiar obstacle) for params.law_stop_time without a break, or no progress for
  /// controller.stall_time. Without a scan: zero velocity, not stalled.
  bool drive(const StepInput& in, StepOutput& out, const Vec2& target, std::optional<double> carried_radius,
             double remaining, ProgressChecker& progress) const;

  /// A plan request for `object` from the current pose and beliefs; returns its id.
  std::uint64_t requestPlan(const StepInput& in, StepOutput& out, int object, PlanReason reason);
  /// Why a request for `object` now would repeat the last one sent (same object, start within
  /// 1 cm, same priors, same map: the planner would answer with the same plan), or nothing when
  /// it would not. Such a request is never sent (issue 10, problem 1): the caller escalates.
  std::optional<std::string> wouldRepeat(const StepInput& in, int object) const;
  /// Negative information: when this step's camera frame holds no reading of `object`, what the
  /// camera saw from the pose (the planner's sensor model over the planning map of a request for
  /// `object`) is removed from its belief (BeliefTracker::missed, once per viewpoint). Callers ask
  /// at the viewpoints of a plan: each waypoint passed, x*, and the start of every request.
  MissResult lookedAndMissed(const StepInput& in, int object);
  /// A gripper command; returns its id.
  std::uint64_t gripper(StepOutput& out, bool grasp, int object);

 private:
  plan::PlanRequest buildRequest(const StepInput& in, int object) const;
  struct FailedApproach {
    int object;
    Vec2 point;
    Vec2 object_mean;
  };
  std::vector<FailedApproach> failed_approaches_;
  std::optional<plan::PlanRequest> last_request_;
  std::uint64_t last_request_id_{0};
  std::uint64_t next_request_id_{1};
  std::uint64_t next_gripper_id_{1};
};

}  // namespace rimp::reactive

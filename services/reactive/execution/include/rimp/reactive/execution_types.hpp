// The plain types the action executor exchanges with its caller and its parts.
#pragma once

#include "rimp/geometry/polygon.hpp"
#include "rimp/plan/plan_request.hpp"
#include "rimp/reactive/controller.hpp"
#include "rimp/scenario/scenario.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace rimp::reactive {

enum class ActionKind { Grasp, Release };

struct Action {
  std::uint64_t id{0};
  ActionKind kind{ActionKind::Grasp};
  int object{0};
  std::string region;     ///< release only
  Vec2 target{0.0, 0.0};  ///< release only: the region's centroid
  /// Release only: the object is not in the gripper (rimp-reactive restarted after setting it
  /// down, e.g. inside Fix mode): take it again first, and while the gripper is still empty
  /// clear the target of an object standing on it (Fix mode before the grasp, not after it).
  bool take_again{false};
  /// Release only, region empty: a held object that is not the next release's (a restart while
  /// Fix mode carried a blocker): set it down clear of the way to `target`, at x** as Fix mode
  /// chooses it, rather than where the robot stands (where it may block that release and be
  /// fetched again).
  bool set_aside{false};
};

enum class FailureReason { None, Unreachable, CannotLocalize, Blocked, NoPlan, Gripper, Aborted };
const char* toString(FailureReason reason);

struct ActionOutcome {
  std::uint64_t action_id{0};
  bool succeeded{false};
  FailureReason reason{FailureReason::None};
  std::string message;
};

/// Why a plan was requested. (i)-(iii) are the paper's replanning conditions (§V-B), checked at
/// the waypoints; Stalled is ours: the law made no progress towards w(k) for stall_time (not
/// one of the paper's conditions, so reported apart from them).
enum class PlanReason { Initial, Uncertainty, MeanDeviation, WaypointInObstacle, FixMode, Stalled };
const char* toString(PlanReason reason);

struct PlanRequestOut {
  std::uint64_t request_id{0};
  PlanReason reason{PlanReason::Initial};
  plan::PlanRequest request;
};

struct GripperRequestOut {
  std::uint64_t command_id{0};
  bool grasp{true};
  int object{0};
};

struct CameraReading {
  int object_id{0};
  Vec2 y{0.0, 0.0};  ///< robot frame
  Eigen::Matrix2d R{Eigen::Matrix2d::Identity()};
};

/// Everything the controller observes at one simulator step.
struct StepInput {
  double time{0.0};
  geometry::Pose2 pose;
  int held_object{0};                      ///< from RobotState
  std::optional<Scan> scan;                ///< missing scan => zero velocity
  std::vector<CameraReading> camera;
  /// The camera frame of this step arrived (readings empty: nothing was seen). False when it is
  /// missing or stale: then an empty `camera` is no evidence that an object is out of view.
  bool camera_frame{true};
  std::vector<scenario::NamedPolygon> recognized;  ///< every polygon identified so far
};

struct StepOutput {
  double v{0.0};
  double omega{0.0};
  std::optional<PlanRequestOut> plan_request;
  std::optional<GripperRequestOut> gripper;
  std::optional<ActionOutcome> outcome;
  bool beliefs_changed{false};
  bool map_changed{false};
};

/// The step the executor is in, for status lines and tests.
struct ExecutorStatus {
  std::string phase;       ///< e.g. "grasp 1: following waypoint 3/7"
  int replans{0};          ///< plan requests after the first, this action
  int fix_episodes{0};     ///< DisassembleObject episodes, this action
  std::vector<PlanReason> replan_reasons;  ///< every replan this action, in order
  int misses{0};           ///< negative-information updates (a viewpoint that saw nothing), this action
  int unmeasured_waypoints{0};  ///< waypoints passed without the measurement planned there, this action
};

}  // namespace rimp::reactive

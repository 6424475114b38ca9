// Action execution of the reactive controller (paper §V; reactive.md §4-§6): turns the
// symbolic controller's GraspObject / ReleaseObject into motion, gripper commands and plan
// requests, keeps the online belief (Kalman filter, updated with every camera reading), checks
// the three replanning conditions at each informative waypoint, and runs Fix mode
// (DisassembleObject) when a movable object blocks a release.
//
// Plain types, no DDS, no clock: the caller feeds one StepInput per simulator step and the
// asynchronous answers (plans, gripper results); every output is in the StepOutput of a step.
// The same object runs inside rimp-reactive and inside in-process system tests.
#pragma once

#include "rimp/geometry/polygon.hpp"
#include "rimp/informative/plan_request.hpp"
#include "rimp/reactive/controller.hpp"
#include "rimp/scenario/scenario.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace rimp::reactive {

/// Tunables of action execution beyond the scenario's controller parameters.
struct ExecutorParams {
  /// Baselines (rimp batch --no-replan / --no-informative) that show what the architecture buys.
  /// replan = false: the replanning conditions (i)-(iii), the stall replan and the replan at x*
  /// are logged but never ask for a new plan; an object still not localized at x* fails the
  /// action (cannot localize), since grasping it is unsafe (paper §II-B).
  bool replan{true};
  /// informative = false: no informative plan; GraspObject drives to a grasp point around the
  /// object's mean as it was when the action started (the prior mean), faces that mean and
  /// grips there whatever its uncertainty; the simulator decides whether the object is there.
  bool informative{true};
  double approach_margin{0.03};     ///< gap between body and object at the grasp point [m]
  double approach_tolerance{0.03};  ///< grasp point reached within this distance [m]
  double face_tolerance{0.08};      ///< facing the object within this bearing [rad]
  int max_replans{10};              ///< plan requests per action before giving up
  int max_grip_retries{2};          ///< approach again after a refused grasp
  double grasp_clearance{0.1};      ///< preferred clearance of the body at a grasp point [m]
  int max_skipped_waypoints{3};     ///< unreachable waypoints skipped before a new plan is asked for
  double stall_progress{0.05};      ///< less progress than this over stall_time is a stall [m]
  double sensed_cell{0.1};          ///< grid of sensed unknown-obstacle points [m]
  double fix_clearance{0.2};        ///< extra clearance of a Fix-mode drop point x** [m]
  double sensed_point_radius{0.04}; ///< half-width a sensed return is widened by on the planning map [m]
  double back_off_distance{0.15};   ///< the reverse law's target after a release lies this far behind [m]
  double recovery_distance{0.3};    ///< ... and after a stall pressed against something [m]
  double retreat_time{8.0};         ///< the reverse law gets at most this long for either [s]
  double recovery_trigger_gap{0.06}; ///< "pressed against": nearest return within r + this [m]
  double corridor_cell{0.1};        ///< grid of the corridor searches (Fix mode, carry path) [m]
  double carry_path_margin{0.1};    ///< carry path: clearance beyond the law's carried radius [m]
  double approach_path_margin{0.15}; ///< grasp-approach path: clearance beyond r [m]
  double carry_lookahead{1.0};      ///< carry path: look-ahead of the law's sub-target [m]
  double carry_path_refresh{5.0};   ///< carry path: recomputed this often (new sensed obstacles) [s]
};

/// What the reactive controller knows of one object (the online belief).
struct ObjectBeliefState {
  int id{0};
  double radius{0.0};
  Vec2 mean{0.0, 0.0};
  Eigen::Matrix2d covariance{Eigen::Matrix2d::Identity()};
  bool localized{false};  ///< det covariance <= eps
  bool held{false};
  bool placed{false};     ///< released by the robot: position remembered (paper Remark 1)
};

enum class ActionKind { Grasp, Release };

struct Action {
  std::uint64_t id{0};
  ActionKind kind{ActionKind::Grasp};
  int object{0};
  std::string region;     ///< release only
  Vec2 target{0.0, 0.0};  ///< release only: the region's centroid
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
  informative::PlanRequest request;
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
};

class ActionExecutor {
 public:
  /// Throws std::invalid_argument when the scenario's workspace or parameters cannot be used.
  ActionExecutor(const scenario::Knowledge& knowledge, ExecutorParams params = {});
  ~ActionExecutor();

  /// A new action (a repeated id is ignored). A running action is aborted (its outcome is
  /// FailureReason::Aborted in the next step's output).
  void startAction(const Action& action);

  /// The planner's answer to request_id (stale answers are ignored).
  void onPlan(std::uint64_t request_id, const informative::PlanResult& result);

  /// The simulator's answer to a gripper command.
  void onGripperResult(std::uint64_t command_id, bool accepted, const std::string& reason);

  /// One control step.
  StepOutput step(const StepInput& input);

  const std::vector<ObjectBeliefState>& beliefs() const { return beliefs_; }
  /// Beliefs a previous incarnation of the controller kept (rimp-reactive --state): mean,
  /// covariance and flags of every known id are taken over; unknown ids are ignored.
  void restoreBeliefs(const std::vector<ObjectBeliefState>& saved);
  const ObjectBeliefState* belief(int id) const;
  /// The map as the planner should see it: known + recognized polygons, sensed obstacles
  /// (disks) and the movable objects other than `except_object` (disks at their means).
  informative::PlanningMap planningMap(int except_object) const;
  const ExecutorStatus& status() const { return status_; }
  bool busy() const { return current_ != nullptr; }
  /// True while nothing can happen until another process answers: no action (the symbolic
  /// controller's next one), a plan requested and not yet received, or a gripper command not
  /// yet confirmed. In lockstep rimp-reactive holds sim time still then, so the sim time a run
  /// takes does not depend on how fast messages travel (the same seed gives the same run).
  bool waitingForPeer() const;
  /// The waypoints of the plan being followed (empty when none).
  const std::vector<informative::PlannedWaypoint>& waypoints() const;

 private:
  struct Task;
  struct Current;
  struct SensedCluster {
    std::vector<Vec2> points;
    Polygon hull;       ///< convex hull of the points (CCW)
    double newest{0.0};  ///< when its newest point was first seen
  };
  std::vector<SensedCluster> sensedClusters() const;

  void updateBeliefs(const StepInput& in, StepOutput& out);
  void updateSensedMap(const StepInput& in, StepOutput& out);
  void updateFamiliar(const StepInput& in);
  void runAgenda(const StepInput& in, StepOutput& out);
  void finish(StepOutput& out, bool ok, FailureReason reason, const std::string& message);
  /// A failure inside the running action: after a Fix-mode sub-task, restores object i in the
  /// gripper first (then reports Blocked); otherwise finish().
  void fail(const StepInput& in, StepOutput& out, FailureReason reason, const std::string& message);
  void requestPlan(const StepInput& in, StepOutput& out, Task& task, PlanReason reason);
  Vec2 guide(Task& t, const Vec2& body, const Vec2& goal, double radius, int ignore_object, double now,
             double& remaining, double law_radius, double narrow_radius = 0.0) const;
  bool drive(const StepInput& in, StepOutput& out, const Vec2& target, bool carrying,
             std::optional<double> progress = std::nullopt);
  std::optional<Vec2> graspPoint(int object, const Vec2& centre, const Vec2& from,
                                 const std::vector<Vec2>& failed = {}) const;
  std::optional<Vec2> dropPoint(int object, const Vec2& robot, const Vec2& goal) const;
  std::vector<Vec2> corridor(const Vec2& from, const Vec2& goal, double radius, int ignore_object,
                             bool* found = nullptr) const;
  std::function<double(const Vec2&)> gridDistance(const Vec2& from, double radius, int ignore_object) const;
  std::optional<int> blockerOf(int carried, const Vec2& goal, const Vec2& carried_centre,
                              bool stalled) const;
  Command lawStep(const StepInput& in, StepOutput& out, const Vec2& target, DriveMode mode,
                  std::optional<double> carried_radius = std::nullopt) const;
  void startRecovery(const StepInput& in, Task& t) const;
  bool recover(const StepInput& in, StepOutput& out, Task& t);
  bool freeForDisk(const Vec2& p, double radius, int ignore_object) const;
  bool nearSensedSince(const Vec2& p, double radius, double since) const;

  scenario::Knowledge knowledge_;
  ExecutorParams params_;
  std::unique_ptr<ReactiveController> controller_;
  std::vector<ObjectBeliefState> beliefs_;
  std::vector<scenario::NamedPolygon> recognized_;
  // Sensed unknown-obstacle points on a grid: cell -> (point, time first seen).
  std::map<std::pair<long, long>, std::pair<Vec2, double>> sensed_;
  std::set<std::uint64_t> seen_actions_;
  std::unique_ptr<Current> current_;  ///< the running action, or null
  std::optional<ActionOutcome> pending_outcome_;
  std::uint64_t next_request_id_{1};
  std::uint64_t next_gripper_id_{1};
  ExecutorStatus status_;
  double last_time_{0.0};
  geometry::Pose2 last_pose_;
  bool familiar_built_{false};
};

}  // namespace rimp::reactive

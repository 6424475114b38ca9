// rimp's simulator: the only holder of the ground truth (ARCHITECTURE.md, "sim").
//
// A deterministic step machine with no DDS and no threads; rimp-sim wraps it in a process.
// Per step k (time t = k dt): the caller reads the sensors of step k (scan, cameraMeasurements,
// newlyRecognized), sets the command, may send a gripper request, then calls step().
//
// Conventions (documented choices):
// - Commands: setCommand() holds (v, omega) until the next call (zero at start). Non-finite
//   components refuse the whole command (zero is applied); components beyond the limits are
//   clamped to +-v_max, +-omega_max. Both are counted and reported.
// - Motion: exact arc integration over dt (integrateUnicycle). The step's arc is checked for
//   collision at poses spaced at most kCollisionCheckSpacing apart (robot and carried object);
//   if any penetrates an obstacle, the step is rejected: the robot stays at the last free pose
//   (the pose of step k), its velocities are reported as zero, and a collision event is recorded.
//   Time still advances. So a collision is never passed through, and every step a controller
//   keeps pushing into an obstacle counts as one more collision.
// - Contact: penetration up to World's contact tolerance (kContactTolerance) is contact, not
//   collision (see world.hpp).
// - Gripper: a grasped object is held rigidly with its centre at x + (r + rho_i) e_psi, touching
//   the front of the body (the gripped-body model of reactive.md section 4). The grasp snaps it
//   there from where it lay (at most grasp_tolerance plus the facing error away); a grasp whose
//   snapped object would collide is refused. Release leaves the object at its held position.
// - Sensors describe the state of the current step and are pure functions of (seed, step,
//   state): calling them twice in a step gives the same values, and call order does not matter.
// - Scanner: ranges are measured from the robot centre; a ray that hits nothing within range
//   reports range_max; noise is added to hits only and the result clipped to [0, range_max].
// - Camera: other movable objects occlude; the carried object neither occludes nor is measured.
//   The per-axis noise variant reads R = diag(max(floor, f |q_x|)^2, max(floor, f |q_y|)^2) with
//   q the true object position in the robot frame.
// - Recognizable polygons: recognized at the first step where a noise-free scan ray hits one, or
//   its nearest point is within range, in the field of view and in line of sight.
#pragma once

#include "rimp/geometry/polygon.hpp"
#include "rimp/scenario/scenario.hpp"
#include "rimp/sim/world.hpp"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace rimp::sim {

using geometry::Pose2;

/// Penetration below this is contact, not collision [m].
constexpr double kContactTolerance = 1e-4;
/// Largest distance any point of the moving bodies travels between two collision checks [m].
constexpr double kCollisionCheckSpacing = 0.01;
/// Collision events kept in full (the count is always exact).
constexpr std::size_t kMaxStoredEvents = 1000;

enum class GripperState { Open, Holding };
enum class GripperAction { Grasp, Release };

const char* toString(GripperState state);
const char* toString(GripperAction action);

struct RobotState {
  double time{0.0};          ///< t = step * dt [s]
  std::uint64_t step{0};     ///< k
  Pose2 pose;                ///< x(k), psi(k), psi in (-pi, pi]
  double v{0.0};             ///< velocity applied during the last step (0 if it was rejected)
  double omega{0.0};         ///< turn rate applied during the last step (0 if it was rejected)
  GripperState gripper{GripperState::Open};
  int held_object{0};        ///< id of the held object, 0 when none
};

/// What setCommand() did with a command.
struct CommandResult {
  double v{0.0};             ///< velocity that will be applied
  double omega{0.0};         ///< turn rate that will be applied
  bool refused{false};       ///< a component was NaN or infinite: zero applied
  bool clamped{false};       ///< a component was beyond its limit
  std::string reason;        ///< empty when applied as given
};

/// One range-scanner reading. Ray j points at angle angles[j] relative to the heading:
/// angle_min + j * angle_increment, symmetric about the heading. Field of view under 2 pi: from
/// -fov/2 to +fov/2 inclusive; full circle: 2 pi / n apart, angle_min = -(n - 1) pi / n.
struct LaserScan {
  double time{0.0};
  std::uint64_t step{0};
  Pose2 pose;                ///< robot pose the scan was taken from
  double angle_min{0.0};     ///< relative to the heading [rad]
  double angle_increment{0.0};
  double range_max{0.0};
  std::vector<double> angles;
  std::vector<double> ranges;  ///< from the robot centre; range_max when nothing was hit
};

/// A camera measurement of object i: y_i = Rot(psi)^T (p_i - x) + v_i, v_i ~ N(0, R_i).
struct ObjectMeasurement {
  int object_id{0};
  geometry::Vec2 y{0.0, 0.0};               ///< robot frame [m]
  Eigen::Matrix2d covariance{Eigen::Matrix2d::Zero()};  ///< R_i used to draw the noise
};

/// A recognizable polygon identified by the sensors (world frame, counter-clockwise).
struct RecognizedPolygon {
  std::string name;
  geometry::Polygon vertices;
  double time{0.0};          ///< when it was first recognized
  std::uint64_t step{0};
};

struct GripperRequest {
  GripperAction action{GripperAction::Grasp};
  int object_id{0};
};

struct GripperResult {
  bool success{false};
  GripperAction action{GripperAction::Grasp};
  int object_id{0};
  std::string reason;        ///< why it was refused; empty on success
  double time{0.0};
  std::uint64_t step{0};
};

/// Result of one step().
struct StepReport {
  bool collision{false};     ///< the step was rejected
  std::string body;          ///< "robot" or "held object i" when it collided
  std::string with;          ///< what it would have hit (World::describe)
};

struct CollisionEvent {
  double time{0.0};          ///< time of the rejected step's start
  std::uint64_t step{0};
  std::string body;
  std::string with;
  Pose2 pose;                ///< where the robot was stopped
  double v{0.0}, omega{0.0}; ///< the command that would have collided
};

struct Summary {
  std::uint64_t steps{0};
  double sim_time{0.0};
  double path_length{0.0};   ///< arc length travelled by the robot centre [m]
  std::uint64_t collisions{0};
  std::vector<CollisionEvent> collision_events;  ///< the first kMaxStoredEvents
  /// Smallest clearance of robot (and carried object) over all poses of the run, against
  /// everything (walls, obstacles, movable objects) and against the static obstacles only.
  double min_clearance{std::numeric_limits<double>::infinity()};
  std::string min_clearance_with;
  double min_clearance_time{0.0};
  double min_obstacle_clearance{std::numeric_limits<double>::infinity()};
  std::string min_obstacle_clearance_with;
  double min_obstacle_clearance_time{0.0};
  std::uint64_t commands{0}, refused_commands{0}, clamped_commands{0};
  std::uint64_t grasps{0}, refused_grasps{0}, releases{0}, refused_releases{0};
  std::vector<GripperResult> gripper_events;   ///< every grip() result, in order
  std::vector<std::string> recognized;         ///< names, in order of recognition
  std::size_t fcl_fallbacks{0};
};

class Simulator {
 public:
  /// Validates the scenario (limits, sensor, boundary, objects against the truth) and that the
  /// initial robot pose and every object are collision-free. Throws std::invalid_argument with
  /// the offending field or obstacle named.
  Simulator(const scenario::ScenarioWithTruth& scenario, std::uint64_t seed);
  /// Uses scenario.knowledge.sim.seed.
  explicit Simulator(const scenario::ScenarioWithTruth& scenario);

  /// Sets the command held from the next step on (see the conventions above). Never throws.
  CommandResult setCommand(double v, double omega);

  /// Advances one step of dt = sim.dt.
  StepReport step();

  RobotState robotState() const;
  LaserScan scan() const;
  std::vector<ObjectMeasurement> cameraMeasurements() const;  ///< ascending id
  /// Polygons first recognized at the current step (each appears in exactly one step's list).
  std::vector<RecognizedPolygon> newlyRecognized() const;
  /// Every polygon recognized so far, in order of recognition.
  const std::vector<RecognizedPolygon>& recognizedPolygons() const { return recognized_; }

  /// Grasp or release; refusals carry a reason and change nothing. Never throws.
  GripperResult grip(const GripperRequest& request);

  /// Clearance of the current pose (robot and carried object) against everything.
  BodyClearance currentClearance() const;
  /// Current time >= sim.time_limit (the simulator keeps stepping; the caller decides).
  bool timeLimitReached() const;

  Summary summary() const;  ///< copies the event lists; per step, prefer collisionCount()
  std::uint64_t collisionCount() const { return summary_.collisions; }
  nlohmann::json summaryJson() const;

  /// Everything the next steps depend on (time, pose, commands, gripper, object positions,
  /// recognized polygons, the summary's counters; the random state is (seed, step)), as JSON.
  nlohmann::json checkpoint() const;
  /// Continues from a checkpoint of the same scenario and seed. Throws std::invalid_argument
  /// naming what does not fit (nothing is changed then).
  void restore(const nlohmann::json& checkpoint);

  /// Ground truth, for tests and the recorder only. Throws std::out_of_range for an unknown id.
  geometry::Vec2 objectTruePosition(int id) const;
  const World& world() const { return world_; }
  const scenario::Knowledge& knowledge() const { return knowledge_; }

 private:
  struct Bodies {
    Disk robot;
    std::optional<Disk> held;
  };
  Bodies bodiesAt(const Pose2& pose) const;
  std::optional<std::pair<std::string, ObstacleRef>> collisionAt(const Pose2& pose) const;
  BodyClearance clearanceAt(const Pose2& pose) const;
  void recordClearance();
  void updateRecognition();
  bool inFieldOfView(double bearing) const;
  void scanAngles(double& angle_min, double& angle_increment) const;

  scenario::Knowledge knowledge_;
  World world_;
  std::uint64_t seed_;
  std::uint64_t k_{0};
  Pose2 pose_;
  double v_cmd_{0.0}, omega_cmd_{0.0};      // held command
  double v_applied_{0.0}, omega_applied_{0.0};
  int held_{0};
  std::vector<RecognizedPolygon> recognized_;
  std::vector<bool> is_recognized_;
  Summary summary_;
  /// FCL fallbacks of the run before restore() beyond this process's world's count (a resumed
  /// simulator's summary counts the whole run).
  std::size_t restored_fcl_fallbacks_{0};
};

}  // namespace rimp::sim

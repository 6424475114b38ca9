// A rimp scenario: one YAML file describes a run.
//
// The file has two parts, and so does this API:
//   - Knowledge: what the robot may know (robot, sensor, workspace and known polygons, regions,
//     movable objects with their radii and Gaussian priors, the LTL task, thresholds, planner,
//     controller and simulator parameters). Every service loads this with loadKnowledge().
//   - Truth: what only the simulator may read (true object positions, unknown convex obstacles,
//     recognizable polygons). Only loadScenarioWithTruth() returns it, and only rimp-sim and
//     tests call that. A service that reads the truth is a bug (ARCHITECTURE.md, Scenarios).
#pragma once

#include "rimp/geometry/polygon.hpp"
#include "rimp/scenario/executor_settings.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace rimp::scenario {

using geometry::Disk;
using geometry::Polygon;
using geometry::Pose2;
using geometry::Vec2;

/// Upper bounds of every count and size in a scenario file, checked by the loader with the
/// file:line:column of the offending key (deploy/scenarios/README.md, "Limits", says why each is
/// where it is). Each is far beyond any run the system is built for; they exist so a typo
/// (`rays: 2000000000`, `dt: 1e-300`) is an error at load time instead of a process that
/// computes for days.
namespace limits {
inline constexpr std::size_t kFileBytes = 1 << 20;  ///< 1 MiB per file
inline constexpr int kRays = 10000;                 ///< sensor.rays
inline constexpr std::size_t kObjects = 1000;       ///< objects (and truth.objects)
inline constexpr std::size_t kVertices = 1000;      ///< vertices of one polygon
inline constexpr std::size_t kPolygons = 1000;      ///< entries of known, regions, unknown_obstacles, recognizable
inline constexpr double kMinDt = 1e-4;              ///< sim.dt lower bound [s] (10 kHz)
inline constexpr double kSteps = 1e7;               ///< sim.time_limit / sim.dt
inline constexpr int kMaxIterations = 10000000;     ///< planner.max_iterations
inline constexpr int kGroupCap = 100000;            ///< planner.group_cap
inline constexpr int kFixEpisodes = 1000;           ///< controller.max_fix_episodes
}  // namespace limits

struct RobotSpec {
  double radius{0.25};          ///< disk radius r [m]
  double v_max{0.4};            ///< fore-aft speed limit [m/s]
  double omega_max{1.0};        ///< turn-rate limit [rad/s]
  Pose2 initial_pose{};         ///< x(0), psi(0)
};

struct SensorSpec {
  double range{3.0};            ///< sensing range of scanner and camera [m]
  double fov{2.0 * 3.14159265358979323846};  ///< field of view, centred on the heading [rad]
  int rays{101};                ///< range-scanner rays over the field of view
  double noise_fraction{0.05};  ///< camera noise std as a fraction of distance (paper: 5 %)
  double noise_floor{0.01};     ///< camera noise std floor sigma_min [m]
  double scan_noise_std{0.0};   ///< range-scanner additive noise std [m]
  bool per_axis_noise{false};   ///< R = (0.05 ⊙ p)^2 read per axis instead of isotropic
};

struct NamedPolygon {
  std::string name;
  Polygon vertices;  ///< counter-clockwise after loading
  /// A pocket of a non-convex boundary (outside the room as written), added by the loader.
  bool notch{false};
};

struct Workspace {
  Polygon boundary;                 ///< outer boundary, counter-clockwise and convex
  /// The boundary as written (counter-clockwise); differs from `boundary` only when that was
  /// not convex: then `boundary` is its hull and `known` holds the pockets (NamedPolygon::notch).
  Polygon outline;
  std::vector<NamedPolygon> known;  ///< known polygonal obstacles (may touch the boundary)
};

struct Region {
  std::string name;  ///< lowercase identifier used in release_<i>_<name>
  Polygon polygon;
  Vec2 centroid() const { return geometry::centroid(polygon); }
};

/// A movable object as the robot knows it: id, radius and a Gaussian prior on its position.
struct ObjectPrior {
  int id{0};                           ///< 1-based, as in grasp_<id>
  double radius{0.0};                  ///< rho_i [m]
  Vec2 mean{0.0, 0.0};                 ///< mu_i(0)
  Eigen::Matrix2d covariance{Eigen::Matrix2d::Identity()};  ///< Sigma_i(0), SPD
};

struct Thresholds {
  double eps{1e-3};        ///< localized when det Sigma_i <= eps
  double eps_sigma{1e-3};  ///< replan when det Sigma_online > det Sigma_offline + eps_sigma
  double eps_mu{0.3};      ///< replan when |mu_online - mu_offline| > eps_mu [m]
};

/// Informative planner parameters (informative.md). Defaults are the documented ones.
struct PlannerParams {
  double step{0.5};              ///< lattice step d [m]
  /// The lattice step is halved (d/2, d/4, ...) while the sensing region is empty or cut off
  /// from the start on it, but not below this [m] (>= step: never refined).
  double min_step{0.125};
  /// A prior mean inside an obstacle: the planner looks at the most probable point where the
  /// object fits, searched out to this many standard deviations of the prior [sigma].
  double feasible_mean_sigmas{4.0};
  double p_v{0.7};               ///< probability of the preferred group in f_V (< 1)
  double p_u{0.85};              ///< probability of the greedy input in f_U (< 1)
  int group_cap{3};              ///< expanded members per group (0 = no cap; heuristic)
  bool allow_stay{false};        ///< include the zero input in U
  bool check_segments{true};     ///< require the segment w -> w' to be free too
  double time_budget{0.2};       ///< anytime budget [s]
  int max_iterations{20000};     ///< iteration cap
  bool first_solution{false};    ///< return the first solution instead of improving
  std::uint64_t seed{1};         ///< planner RNG seed
};

/// Reactive controller parameters (reactive.md).
struct ControllerParams {
  double k_v{0.4};
  double k_omega{0.4};
  double epsilon{1.0};       ///< switch width epsilon
  double varepsilon{1.0};    ///< collar dilation
  double mu1{2.0};
  double mu2{0.05};
  double p{20.0};            ///< R-function exponent
  double goal_tolerance{0.1};    ///< target reached within this distance [m]
  double waypoint_tolerance{0.2};  ///< informative waypoint reached within this distance [m]
  int max_fix_episodes{3};   ///< DisassembleObject episodes per action
  double stall_time{10.0};   ///< Fix-mode stall detection [s]
};

/// Simulator parameters.
struct SimParams {
  double dt{0.05};               ///< integration step [s] (20 Hz, the reference control rate)
  double time_limit{600.0};      ///< sim-time limit of a run [s]
  double lockstep_timeout{2.0};  ///< bounded wait for the command of step k (wall time) [s]
  double grasp_tolerance{0.1};   ///< contact tolerance for a grasp [m]
  double grasp_facing{0.35};     ///< max |bearing to the object| for a grasp [rad]
  std::uint64_t seed{1};         ///< sensor-noise RNG seed
};

/// What the robot may know. Returned by loadKnowledge(); never holds truth.
struct Knowledge {
  std::string name;          ///< scenario name (file stem unless given)
  std::string description;   ///< what the scenario shows
  RobotSpec robot;
  SensorSpec sensor;
  Workspace workspace;
  std::vector<Region> regions;
  std::vector<ObjectPrior> objects;  ///< sorted by id, ids 1..N
  std::string task;                  ///< LTL formula (task mode)
  Thresholds thresholds;
  PlannerParams planner;
  ControllerParams controller;
  ExecutorSettings executor;  ///< the section executor: (action execution tuning)
  SimParams sim;

  const ObjectPrior* object(int id) const;
  const Region* region(const std::string& region_name) const;
};

/// An unknown obstacle: strictly convex polygon or disk (exactly one is set).
struct UnknownObstacle {
  std::string name;
  bool is_disk{false};
  Disk disk;
  Polygon polygon;  ///< counter-clockwise, strictly convex
};

/// Only the simulator reads this.
struct Truth {
  std::vector<std::pair<int, Vec2>> object_positions;  ///< (id, true position), every object
  std::vector<UnknownObstacle> unknown_obstacles;      ///< strongly convex, never identified
  std::vector<NamedPolygon> recognizable;              ///< identified once any part is seen
};

struct ScenarioWithTruth {
  Knowledge knowledge;
  Truth truth;
};

/// One problem in a scenario file: where (file, line, column, key) and why.
struct Diagnostic {
  std::string file;
  int line{0};    ///< 1-based; 0 when unknown
  int column{0};  ///< 1-based; 0 when unknown
  std::string key;     ///< dotted path, e.g. "objects[1].prior.covariance"
  std::string reason;
  std::string format() const;  ///< "file:line:column: key: reason"
};

/// Thrown by the loaders; holds every problem found (not only the first).
class ScenarioError : public std::runtime_error {
 public:
  explicit ScenarioError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

/// Loads and validates what the robot may know. The truth section is parsed and validated
/// too (a broken file is rejected whole) but not returned.
Knowledge loadKnowledge(const std::string& path);

/// Loads knowledge and truth; for rimp-sim and tests only.
ScenarioWithTruth loadScenarioWithTruth(const std::string& path);

/// Same as the loaders, from YAML text (file name used in messages).
Knowledge parseKnowledge(const std::string& yaml_text, const std::string& file_name);
ScenarioWithTruth parseScenarioWithTruth(const std::string& yaml_text, const std::string& file_name);

/// Checks a scenario file without throwing (for `rimp scenario check`): every problem found, in
/// file order; empty when the file is valid. An unreadable file is one diagnostic.
std::vector<Diagnostic> validateFile(const std::string& path);

/// Same, from YAML text (file name used in messages).
std::vector<Diagnostic> validateText(const std::string& yaml_text, const std::string& file_name);

}  // namespace rimp::scenario

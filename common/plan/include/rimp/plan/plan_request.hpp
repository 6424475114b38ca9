// The informative planner's request and result, in plain Eigen types: what rimp-reactive sends and
// rimp-informative answers. A library of its own, free of DDS, OMPL and FCL, that both services use.
#pragma once

#include "rimp/geometry/polygon.hpp"
#include "rimp/scenario/scenario.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace rimp::plan {

using geometry::Disk;
using geometry::Polygon;
using geometry::Pose2;
using geometry::Vec2;

/// The map of a plan request: outer boundary, obstacle polygons (known walls and sensed ones)
/// and obstacle disks (sensed round obstacles).
struct PlanningMap {
  Polygon boundary;
  std::vector<Polygon> polygons;
  std::vector<Disk> disks;
};

/// One object of the prior: id, radius rho_i, mean mu_i and its 2x2 marginal Sigma_i.
struct PriorObject {
  int id{0};
  double radius{0.0};
  Vec2 mean{0.0, 0.0};
  Eigen::Matrix2d covariance{Eigen::Matrix2d::Identity()};
};

struct PlanRequest {
  int object_id{0};                   ///< the object to localize and grasp (i)
  Pose2 start{};                      ///< x(0); its heading is not used (the plan faces mu_i)
  std::vector<PriorObject> objects;   ///< the prior over all objects
  /// Optional full joint covariance (2N x 2N, objects in the order above). When set, its
  /// diagonal blocks must equal the objects' covariances; cross-covariances couple objects.
  std::optional<Eigen::MatrixXd> joint_covariance;
  PlanningMap map;                    ///< boundary, obstacle polygons, obstacle disks
  double robot_radius{0.25};          ///< r
  scenario::SensorSpec sensor{};      ///< range, noise fraction, floor, fov, per-axis switch
  double eps{1e-3};                   ///< localized when det Sigma_i <= eps
  scenario::PlannerParams params{};   ///< lattice step, p_V, p_U, cap, budget, seed, ...
};

enum class PlanOutcome { found, infeasible, invalid_request, interrupted };
const char* toString(PlanOutcome outcome);

/// One waypoint w(k), k = 0..F (k = 0 is the start), with the offline statistics of the target
/// after measuring at w(k) (the online filter's indexing), then the grasp point x* last.
struct PlannedWaypoint {
  Vec2 position{0.0, 0.0};
  /// The heading the plan assumes while measuring: facing mu_i. With isotropic noise and a
  /// full field of view the covariance does not depend on it.
  double heading{0.0};
  Vec2 mu_offline{0.0, 0.0};                 ///< = prior mean of the target (paper, Remark 3)
  Eigen::Matrix2d sigma_offline{Eigen::Matrix2d::Identity()};  ///< target marginal
  double det_sigma_offline{1.0};
  double cost{0.0};                          ///< J up to and including this waypoint
  bool is_grasp_point{false};                ///< the appended x* (no measurement counted there)
};

struct PlanStats {
  long iterations{0};
  long nodes{0};
  long groups{0};
  int solutions{0};
  double time_to_first_solution{-1.0};  ///< [s] from the start of plan(), -1 if none
  double first_solution_cost{-1.0};
  double cost{-1.0};                    ///< J of the returned path, -1 if none
  double elapsed{0.0};                  ///< [s] whole plan() call
  bool tree_exhausted{false};           ///< every open node expanded or pruned: cost is optimal on the lattice
  double lattice_step{0.0};             ///< [m] step of the lattice searched (params.step, or finer: PlannerParams::min_step)
};

struct PlanResult {
  PlanOutcome outcome{PlanOutcome::invalid_request};
  std::string reason;                    ///< why, for every outcome but found
  std::vector<PlannedWaypoint> waypoints;  ///< w(0..F) then x*; empty unless found (or interrupted with a solution)
  Vec2 grasp_point{0.0, 0.0};            ///< x*
  PlanStats stats;
};

/// Empty when the request is well formed, otherwise every problem found ("objects[2].covariance
/// is not positive definite; ..."). Checks: known object id, unique ids, finite numbers, SPD
/// covariances, polygons (>= 3 vertices, simple), positive radii, sensor, eps and parameter
/// ranges. Collision of the start is checked by the planner (it needs the collision map).
std::string validateRequest(const PlanRequest& request);

}  // namespace rimp::plan

// What one planning call shares between the information tree, the exact oracle and the
// baselines: OMPL's space information over the FCL map, the waypoint lattice with its cached
// validity, the Riccati map of the target, the sensing region and the geodesic distance field.
#pragma once

#include "rimp/estimation/riccati_map.hpp"
#include "rimp/informative/collision_map.hpp"
#include "rimp/informative/plan_request.hpp"

#include <ompl/base/SpaceInformation.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace rimp::informative {

/// Waypoints live on the lattice origin + d (i, j), origin = x(0); cells are indexed by their
/// integers (never hashed by floating point). The inputs U are the 8 moves of one step, and
/// optionally the stay input.
class Lattice {
 public:
  static constexpr int kMoves = 8;
  static constexpr int kStay = 8;  ///< index of the zero input
  static const std::array<std::array<int, 2>, 9> kInputs;

  Lattice(const Vec2& origin, double step, const Vec2& lower, const Vec2& upper,
          ompl::base::SpaceInformationPtr si, bool check_segments);

  int cellCount() const { return nx_ * ny_; }
  int indexOf(int i, int j) const;  ///< -1 outside the grid
  int originIndex() const { return indexOf(0, 0); }
  Vec2 position(int index) const;
  /// The cell reached from `index` by input u, or -1 outside the grid.
  int neighbour(int index, int input) const;
  /// Nearest cell to a point (clamped to the grid).
  int nearestIndex(const Vec2& point) const;

  bool isFree(int index) const;                 ///< robot disk free at the cell (cached)
  bool isMoveFree(int index, int input) const;  ///< target free and (if configured) the segment
  double step() const { return step_; }

  /// Breadth-first move counts from `sources` over free moves; -1 where unreachable.
  std::vector<int> distanceField(const std::vector<int>& sources) const;

 private:
  Vec2 origin_;
  double step_;
  int imin_, jmin_, nx_, ny_;
  ompl::base::SpaceInformationPtr si_;
  bool check_segments_;
  ompl::base::State* scratch_a_;
  ompl::base::State* scratch_b_;
  mutable std::vector<signed char> free_;   ///< -1 unknown, 0, 1
  mutable std::vector<signed char> moves_;  ///< per (cell, input)
 public:
  ~Lattice();
  Lattice(const Lattice&) = delete;
  Lattice& operator=(const Lattice&) = delete;
};

class PlanningContext {
 public:
  /// Builds everything from a request that validateRequest() accepted. Throws
  /// std::invalid_argument for a start in collision.
  explicit PlanningContext(const PlanRequest& request);
  /// The same over a collision map kept between requests (its map must be request.map: the
  /// informative planner's cache checks that). Saves building FCL and the clearance field.
  PlanningContext(const PlanRequest& request, std::shared_ptr<CollisionMap> map);
  ~PlanningContext();

  const PlanRequest& request() const { return request_; }
  const ompl::base::SpaceInformationPtr& spaceInformation() const { return si_; }
  const CollisionMap& collisionMap() const { return *collision_; }
  std::shared_ptr<const CollisionMap> sharedCollisionMap() const { return collision_; }
  /// The waypoint lattice: of step PlannerParams::step, or finer (halved, down to min_step)
  /// when that one's sensing region is empty or not reachable from the start.
  const Lattice& lattice() const { return *lattice_; }
  /// How many times the step was halved (0: the lattice of step d).
  int refinements() const { return refinements_; }
  const estimation::RiccatiMap& riccati() const { return *riccati_; }

  int targetIndex() const { return target_; }       ///< position of the target in request.objects
  /// The point the plan looks at and grasps around: mu_i, or, when mu_i lies inside an
  /// obstacle of the map, the most probable point near it where the object fits (feasibleMean).
  const Vec2& targetMean() const { return target_mean_; }
  /// mu_i of the request (the plan's mu_offline, paper Remark 3).
  const Vec2& priorMean() const { return prior_mean_; }
  double targetRadius() const { return target_radius_; }
  /// Objects whose joint covariance the tree carries (target first): the target and every
  /// object coupled to it through non-zero prior cross-covariances. Size 1 for a block-diagonal
  /// prior, the fast path.
  const std::vector<int>& component() const { return component_; }
  bool blockPath() const { return component_.size() == 1; }
  /// Prior joint covariance of the component (before measuring at x(0)).
  const Eigen::MatrixXd& componentPrior() const { return component_prior_; }

  /// The pose a measurement at cell `index` is taken from (facing mu_i).
  Pose2 measurementPose(int index) const;
  /// xi(w, Sigma) on the fast path (cached visibility and R per cell).
  Eigen::Matrix2d stepBlock(int index, const Eigen::Matrix2d& sigma) const;
  /// xi(w, Sigma) over the component.
  Eigen::MatrixXd stepComponent(int index, const Eigen::MatrixXd& sigma) const;
  /// xi at the exact start position (the root), over the component.
  Eigen::MatrixXd rootCovariance() const;

  /// Cells from which a measurement reduces the target's uncertainty: free cells within range
  /// and line of sight of mu_i (or of any object of the component).
  const std::vector<int>& sensingRegion() const { return region_; }
  /// Geodesic move count to the sensing region, -1 where unreachable.
  const std::vector<int>& distanceToRegion() const { return field_; }
  /// Geodesic move count to the cells that see the target itself (the f_U and f_V guide; the
  /// same as distanceToRegion() on the fast path).
  const std::vector<int>& distanceToTarget() const { return component_.size() == 1 ? field_ : target_field_; }
  /// Non-empty when the problem is infeasible by a fast check (empty or unreachable sensing
  /// region, no free grasp point); the reason says which.
  const std::string& infeasibility() const { return infeasibility_; }

  /// Admissible lower bound on the cost of every solution through a node at `cell` with cost J
  /// and det Sigma_i = det (not itself a solution). On the fast path Sigma_i cannot change before
  /// the sensing region is reached, g(cell) moves away: the g - 1 waypoints before it each add
  /// det, so J + max(0, g - 1) det. Unreachable region: infinity.
  double lowerBound(int cell, double cost, double det) const;

  /// x*: the collision-free point on the circle of radius r + rho_i around mu_i nearest to
  /// `from` (preferring points reachable from it by a free straight motion); nullopt if none.
  std::optional<Vec2> graspPoint(const Vec2& from) const;
  bool hasFreeGraspPoint() const;

 private:
  /// The sensing region and the distance fields on the current lattice; false when the region
  /// is empty or not reachable from the start (infeasibility_ says which).
  bool computeRegionAndField();
  /// Whether p is outside the boundary or inside an obstacle polygon of the map.
  bool insideObstacle(const Vec2& p) const;
  /// The object's mean, or when it lies inside an obstacle the point of least Mahalanobis
  /// distance (within PlannerParams::feasible_mean_sigmas) where the object's disk is free.
  Vec2 feasibleMean(const PriorObject& object) const;
  PlanRequest request_;
  std::shared_ptr<CollisionMap> collision_;
  ompl::base::SpaceInformationPtr si_;
  std::unique_ptr<Lattice> lattice_;
  std::unique_ptr<estimation::RiccatiMap> riccati_;
  int target_{0};
  Vec2 target_mean_;
  Vec2 prior_mean_;
  double target_radius_{0.0};
  std::vector<int> component_;
  Eigen::MatrixXd component_prior_;
  std::vector<int> region_;
  std::vector<int> field_;
  std::vector<int> target_field_;
  std::string infeasibility_;
  int refinements_{0};
  mutable std::vector<signed char> noise_known_;
  mutable std::vector<std::optional<Eigen::Matrix2d>> noise_;
};

}  // namespace rimp::informative

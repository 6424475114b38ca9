// One control step of the reactive controller (reactive.md §3, §4): mask the rays that see
// familiar obstacles, map the robot into model space with h, build the virtual model-space
// scan, run the Arslan–Koditschek law there and pull the command back.
// Plain Eigen types only; the DDS process (main.cpp) converts messages to these.
#pragma once

#include "rimp/reactive/diffeomorphism.hpp"
#include "rimp/reactive/local_free_space.hpp"
#include "rimp/scenario/scenario.hpp"

#include <map>
#include <memory>
#include <optional>
#include <vector>

namespace rimp::reactive {

struct ReactiveParams {
  scenario::ControllerParams controller;  ///< k_v, k_omega, epsilon, varepsilon, mu1, mu2, p, goal_tolerance
  double v_max{0.4};      ///< [m/s]
  double omega_max{1.0};  ///< [rad/s]
  AngularGoal angular_goal{AngularGoal::kProjectionOnLF};
  PreprocessParams preprocess;
  /// (reconstruction) Virtual range to a model disk = distance to the disk + r: model disks
  /// stand for familiar obstacles already dilated by r, so the body is a point against them.
  bool model_disks_are_dilated{true};
  /// (reconstruction) Consecutive scan returns closer than max(rebase_gap, 2.5 R Δθ) are joined
  /// into a segment when the returns are rebased to the model pose.
  double rebase_gap{0.3};
  /// Rays ending within this distance of the carried object's disk are masked [m].
  double carried_mask_margin{0.05};

  static ReactiveParams fromScenario(const scenario::RobotSpec& robot,
                                     const scenario::ControllerParams& controller);
  /// Throws std::invalid_argument naming the bad parameter.
  void validate() const;
  DiffeoParams diffeo() const;
};

struct Observation {
  geometry::Pose2 pose;  ///< x, psi
  Scan scan;             ///< angles relative to the heading
  Vec2 target{0.0, 0.0};
  /// Radius ρ_i of the gripped disk object, held at x + (r + ρ_i) e_psi (reactive.md §4).
  std::optional<double> carried_radius;
};

enum class CommandStatus {
  kMoving,
  kReached,         ///< within goal_tolerance of the target: stop
  kBlocked,         ///< the local free space is empty (body touching something): stop
  kInsideObstacle,  ///< the pose lies inside a dilated familiar polygon: stop
  kTargetInsideObstacle,  ///< the target lies inside a dilated familiar polygon: unreachable, stop
};

struct Command {
  double v{0.0};
  double omega{0.0};
  CommandStatus status{CommandStatus::kMoving};
  // Diagnostics.
  Vec2 model_position{0.0, 0.0};
  Vec2 model_target{0.0, 0.0};
  double det_Dh{1.0};
  int masked_rays{0};
  /// The model-space command the pull-back realises: d/dt h(x) (unicycle: v̂ e_φ; carrying:
  /// d/dt h(x_c)) and, for the unicycle, φ̇ = ω̂.
  Vec2 model_velocity{0.0, 0.0};
  double model_omega{0.0};
};

class ReactiveController {
 public:
  /// workspace: convex, the known outer boundary; body_radius: r.
  ReactiveController(const Polygon& workspace, double body_radius, ReactiveParams params);

  /// Rebuilds the diffeomorphisms (one per body radius: r, and r + ρ for every carried
  /// radius given) when the familiar polygons or the radii changed, and swaps them in
  /// atomically. Returns true when it rebuilt.
  bool setFamiliarPolygons(const std::vector<Polygon>& familiar,
                           const std::vector<double>& carried_radii = {});
  /// The map in use for a body radius (nullptr when none was built for it).
  std::shared_ptr<const DiffeoMap> map(double body_radius) const;

  /// One control step. Throws std::invalid_argument for a malformed observation or when no map
  /// was built for the carried radius.
  Command step(const Observation& observation) const;

  const ReactiveParams& params() const { return params_; }
  double bodyRadius() const { return radius_; }

 private:
  struct MapSet {
    std::vector<Polygon> familiar;
    std::vector<double> radii;
    std::map<double, std::shared_ptr<const DiffeoMap>> maps;
  };
  Command stepUnicycle(const Observation& o, const DiffeoMap& map) const;
  Command stepCarrying(const Observation& o, const DiffeoMap& map, double rho) const;

  Polygon workspace_;
  double radius_;
  ReactiveParams params_;
  std::shared_ptr<const MapSet> maps_;  ///< accessed with std::atomic_load / atomic_store
};

/// Ranges along rays from `origin` at world angles heading + angles[k] against the returns
/// `hits` (world points, in scan order; NaN = no return) joined into segments where
/// consecutive returns are closer than their gap. Used to rebase a scan to another pose.
std::vector<double> rebaseReturns(const std::vector<Vec2>& hits, const std::vector<double>& gaps,
                                  const Vec2& origin, double heading,
                                  const std::vector<double>& angles, double range_max,
                                  bool full_turn);

}  // namespace rimp::reactive

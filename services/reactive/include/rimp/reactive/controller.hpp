// One control step of the reactive controller (reactive.md §3, §4): mask the rays that see
// familiar obstacles, map the robot into model space with h, build the virtual model-space
// scan, run the Arslan–Koditschek law there and pull the command back.
// Plain Eigen types only; the DDS process (main.cpp) converts messages to these.
#pragma once

#include "rimp/reactive/diffeomorphism.hpp"
#include "rimp/reactive/local_free_space.hpp"
#include "rimp/scenario/scenario.hpp"

#include <limits>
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
  /// (reconstruction) Unknown-obstacle returns are mapped through h before they enter the
  /// model-space scan. Where h is the identity (the cited assumption: unknown obstacles away
  /// from every collar) this changes nothing; where an unknown obstacle sits inside a collar,
  /// rebasing its returns unchanged would place it wrongly relative to h(x).
  bool map_unknown_returns{true};
  /// (reconstruction) A mapped return never reads closer to the model body than the body's
  /// physical clearance allows: every range of the rebased unknown returns is raised to at least
  /// min(body radius, the nearest physical unknown return). Near a collar h stretches and
  /// squeezes (det Dh up to ~10 beside a doorway jamb), so a return the body physically clears,
  /// or touches within contact_tolerance (an object just released), can land inside the model
  /// disk; the local free space was then empty and the law stopped for good although nothing
  /// touched the robot (issue 10: "cannot reach the grasp point" beside jambs and walls). Where
  /// the body really penetrates something the floor is below contact and the law still stops;
  /// where h is the identity nothing changes. The safety filter keeps guarding the physical body.
  bool floor_model_returns{true};
  /// (reconstruction) Safety filter: the command (v, omega) is multiplied by the largest
  /// s in [0, 1] for which the actual body (robot disk r at x; when carrying, also the object
  /// disk rho at x + (r + rho) e_psi) stays, over safety_horizon, inside the physical-space
  /// local free space built from the real scan (only rays inside the carried object masked).
  /// A positive scalar on the whole field keeps its direction; s = 1 whenever the provable
  /// law already keeps the body in the sensed free space.
  bool safety_filter{true};
  /// (reconstruction) The safety filter also keeps the robot disk and the carried object's disk
  /// clear of the familiar polygons and the workspace boundary by their exact geometry (by
  /// safety_margin; a disk already closer may only get farther), not only at the scan's returns,
  /// which sample a doorway jamb's corner only between two rays.
  bool safety_familiar{true};
  /// (reconstruction) The safety filter also keeps both disks clear, by safety_margin, of the
  /// convex corners of unknown obstacles that lie between two rays (where the edges through
  /// neighbouring returns meet; a disk already closer may only get farther): the scan has no
  /// return at such a corner, and the chord between its neighbours lies inside the obstacle.
  bool safety_corners{true};
  /// (reconstruction) Carrying, the robot and the object form a capsule of half-width
  /// max(r, rho) and length 2 (r + rho); the enclosing disk r + rho of reactive.md §4 is too
  /// wide for gaps the capsule passes lengthwise (single_object.yaml: 0.93 m on either side of
  /// the pillar for a 1.0 m disk). With this option the law moves x_c = x + rho e_psi as a disk
  /// of radius max(r, rho) + capsule_margin (familiar polygons dilated by that, unknown returns
  /// avoided with it); the fully actuated law turns the heading along x_c's velocity, so the
  /// capsule goes lengthwise, and its two ends are guarded by the safety filter, which checks
  /// the robot disk and the object disk themselves.
  bool carry_as_capsule{true};
  double capsule_margin{0.05};  ///< [m]
  double safety_horizon{0.1};  ///< [s], at least one control period
  int safety_samples{4};       ///< poses checked along the arc of the horizon
  /// The filter ignores returns within rho + this of the carried object's centre (a scanner
  /// that sees the object reads its surface; the simulator's rays pass through it) [m].
  double safety_carried_margin{0.01};
  /// The filter's disks are inflated by this [m] (chords between returns, scan noise).
  double safety_margin{0.01};
  /// Below this factor the filter tries the law's turn alone (v = 0), which lines the carried
  /// pair up with the law's direction instead of pressing it against an obstacle.
  double safety_turn_below{0.1};
  /// (reconstruction) LocalFreeSpaceOptions::contact_tolerance for every local free space of
  /// the law and of the filter: a return up to this far inside the body reads as touching, so
  /// the law can leave a contact (a released object touches the body, so its surface reads at
  /// about r) [m]. Raise it to a few standard deviations with a noisy scanner
  /// (sensor.scan_noise_std).
  double contact_tolerance{0.01};

  static ReactiveParams fromScenario(const scenario::RobotSpec& robot,
                                     const scenario::ControllerParams& controller);
  /// Throws std::invalid_argument naming the bad parameter.
  void validate() const;
  DiffeoParams diffeo() const;
};

/// How the unicycle law drives the bare robot (every command comes from the law).
enum class DriveMode {
  /// Forwards: the law of reactive.md §3 (v >= 0).
  kForward,
  /// Backwards: the same law for the reversed unicycle (x, psi + pi), whose fore-aft speed is
  /// -v. Its kinematics are the unicycle's, so the law and its guarantees carry over unchanged;
  /// it backs the robot out of a place it faces into (a released object, a pillar it pressed
  /// against) towards a target behind it (v <= 0).
  kReverse,
  /// Turn in place towards the target: the law with its linear goal held at x (so v = 0) and
  /// the target as angular goal. A disk turning about its centre occupies the same set, so
  /// this needs no free space (the robot faces an object before gripping it).
  kTurn,
};

struct Observation {
  geometry::Pose2 pose;  ///< x, psi
  Scan scan;             ///< angles relative to the heading
  Vec2 target{0.0, 0.0};
  /// Radius ρ_i of the gripped disk object, held at x + (r + ρ_i) e_psi (reactive.md §4).
  std::optional<double> carried_radius;
  /// With carried_radius, kReverse is the carrying law (it moves x_c backwards as well as
  /// forwards) and kTurn turns the pair in place; both are guarded by the safety filter.
  DriveMode drive{DriveMode::kForward};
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
  /// The safety filter's scalar s in [0, 1] applied to (v, omega) (1 when it did not act).
  double safety_scale{1.0};
  bool safety_turn_only{false};  ///< the filter kept only the law's turn (v = 0)
  /// The nearest return of the scan the law's local free space was built from (model space,
  /// from h(x) or h(x_c); range_max when none), and its bearing from the heading: what stopped
  /// the law when the status is kBlocked (a return closer than the body radius).
  double nearest_return{std::numeric_limits<double>::infinity()};
  double nearest_bearing{0.0};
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
  /// The disk radius the carrying law uses for an object of radius rho (r + rho, or the
  /// capsule's half-width plus margin with ReactiveParams::carry_as_capsule).
  double carriedBodyRadius(double rho) const;

  /// One control step. Throws std::invalid_argument for a malformed observation or when no map
  /// was built for the carried radius.
  Command step(const Observation& observation) const;

  /// The safety filter's scalar s in [0, 1] for the command (v, omega) at observation o
  /// (ReactiveParams::safety_filter): the largest s keeping the actual body in its sensed
  /// physical local free space over the horizon. step() applies it; public for tests.
  double safetyScale(const Observation& o, double v, double omega) const;

  const ReactiveParams& params() const { return params_; }
  double bodyRadius() const { return radius_; }

 private:
  struct MapSet {
    std::vector<Polygon> familiar;
    std::vector<double> radii;
    std::map<double, std::shared_ptr<const DiffeoMap>> maps;
  };
  Command stepUnicycle(const Observation& o, const DiffeoMap& map) const;
  Command stepTurn(const Observation& o) const;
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

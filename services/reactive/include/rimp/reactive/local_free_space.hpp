// Local free space LF of a disk robot from a range scan (Arslan & Koditschek, IJRR 2018,
// sensor form; reactive.md §1) and the feedback laws that steer towards its projections.
#pragma once

#include "rimp/geometry/polygon.hpp"

#include <vector>

namespace rimp::reactive {

using geometry::Polygon;
using geometry::Pose2;
using geometry::Vec2;

/// One range scan. angles are relative to the robot heading (radians), one per range.
struct Scan {
  std::vector<double> ranges;
  std::vector<double> angles;
  double range_max{3.0};
  /// Returns below this (and NaN) count as "no return" (free up to range_max).
  double range_cutoff{1e-3};
};

/// Checks a scan (same sizes, increasing angles within 2*pi, positive range_max); throws
/// std::invalid_argument saying what is wrong.
void validateScan(const Scan& scan);

/// Choices of LocalFreeSpace::fromScan beyond the cited construction.
struct LocalFreeSpaceOptions {
  /// (reconstruction) Refine each range minimum by the parabola through it and its two
  /// neighbours (sub-ray bearing and range), so the max-margin constraint turns smoothly with
  /// the heading instead of jumping from ray to ray.
  bool refine_minima{true};
  /// (reconstruction) Contact: a return within this distance inside the body (range in
  /// [r - contact_tolerance, r]) is read as touching, range r, instead of emptying LF. LF is
  /// then the limit of the Arslan–Koditschek set as the clearance goes to 0: the robot centre
  /// lies on its boundary, and every motion it allows keeps the clearance to that return from
  /// decreasing, so the law can turn and leave a contact (after a release the set-down object
  /// touches the body; noisy ranges read a touching surface up to a few cm inside it). A
  /// return deeper than that is a penetration: LF is empty (stop). 0 keeps the strict rule
  /// (a range <= r empties LF).
  double contact_tolerance{0.0};
};

/// The sensed free space of a disk of radius r at a pose, world frame (reactive.md §1 steps 1-4).
/// LF is star-shaped about the robot centre (it is the intersection of a convex polygon with a
/// footprint that is star-shaped about the centre), which the projections below rely on.
class LocalFreeSpace {
 public:
  /// Builds LF from the scan taken at `pose` by a body of radius `body_radius`.
  static LocalFreeSpace fromScan(const Pose2& pose, const Scan& scan, double body_radius,
                                 const LocalFreeSpaceOptions& options = {});

  bool empty() const { return polygon_.size() < 3; }
  /// Counter-clockwise, world frame; empty when a range ~ 0 left no free space.
  const Polygon& polygon() const { return polygon_; }
  const Vec2& center() const { return center_; }
  /// The local range minima used as max-margin constraints (world-frame closest points).
  const std::vector<Vec2>& obstaclePoints() const { return minima_points_; }
  double minRange() const { return min_range_; }

  /// Pi_LF(p): the nearest point of LF to p (p itself when inside).
  Vec2 project(const Vec2& p) const;
  /// Projection of p onto LF ∩ {c + s u, s >= 0} (u need not be unit).
  Vec2 projectOnRay(const Vec2& direction, const Vec2& p) const;
  /// Projection of p onto LF ∩ [c, goal].
  Vec2 projectOnSegmentTo(const Vec2& goal, const Vec2& p) const;
  /// Largest s with c + s u in LF, for a unit u (LF is star-shaped about c).
  double reach(const Vec2& unit_direction) const;

 private:
  Polygon polygon_;
  Vec2 center_{0.0, 0.0};
  std::vector<Vec2> minima_points_;
  double min_range_{0.0};
};

/// Which angular goal the unicycle law turns towards (reactive.md §1 step 5).
enum class AngularGoal {
  kProjectionOnLF,  ///< Pi_LF(x*): the diffeomorphism variants
  kMeanWithGoalSegment,  ///< mean of Pi_LF(x*) and the projection onto LF ∩ [x, x*]: plain variant
};

/// Fully actuated law u = -k (x - Pi_LF(x*)) with its norm (not its components) clipped to
/// v_max, which keeps the field's direction.
Vec2 fullyActuatedLaw(const LocalFreeSpace& lf, const Vec2& target, double k, double v_max);

struct UnicycleGoals {
  Vec2 linear;   ///< P_L: projection onto LF ∩ {x + s e_psi, s >= 0}
  Vec2 angular;  ///< P_A
};
UnicycleGoals unicycleGoals(const LocalFreeSpace& lf, double psi, const Vec2& target,
                            AngularGoal variant);

struct UnicycleCommand {
  double v{0.0};
  double omega{0.0};
};
/// v = k_v e_psi·(P_L - x) (>= 0), omega = k_omega atan2(e_psi⊥·(P_A - x), e_psi·(P_A - x)).
UnicycleCommand unicycleLaw(const Vec2& x, double psi, const UnicycleGoals& goals, double k_v,
                            double k_omega);

}  // namespace rimp::reactive

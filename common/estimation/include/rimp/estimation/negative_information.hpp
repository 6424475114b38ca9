// Negative information: a viewpoint that should have seen the object and did not removes the
// region it saw from the belief. The prior N(mu, Sigma) times the probability of the miss,
// 1 - p_d 1_V(p), is not Gaussian; it is moment-matched back to one (the mean and covariance of
// that product, normalized), the "truncated Gaussian" update of search theory.
//
// V (what the viewpoint sees: range, field of view, occlusion, as the planner models them) is a
// predicate, so the same function serves every sensor model. The moments are integrated on a
// deterministic grid (midpoint rule) over the prior's 4.5-sigma square in its whitened frame.
#pragma once

#include <Eigen/Core>

#include <functional>

namespace rimp::estimation {

struct MissUpdate {
  Eigen::Vector2d mean{0.0, 0.0};
  Eigen::Matrix2d covariance{Eigen::Matrix2d::Identity()};
  /// The most probable point left (the grid point where prior x kept is highest; the prior mean
  /// when nothing changed). A miss that sees the middle of the prior leaves a ring whose
  /// moment-matched mean lies in the region just seen; the mode lies where the object can be.
  Eigen::Vector2d mode{0.0, 0.0};
  double seen_mass{0.0};  ///< prior probability that the object lay in V (what the miss removes)
  bool changed{false};    ///< false when V holds (almost) none of the prior's mass, or all of it
};

/// The belief after not seeing the object from a viewpoint that sees `visible`. p_detect in
/// (0, 1]: probability of a detection when the object is in V (1: certain). `grid` cells per
/// axis (>= 11; an odd count is rounded up to even). When V holds more than max_mass of the prior (all of it, with p_detect = 1,
/// would leave nothing) the belief is returned unchanged with changed = false: the miss then
/// contradicts the prior, which is a matter for the caller, not a truncation.
MissUpdate missedDetectionUpdate(const Eigen::Vector2d& mean, const Eigen::Matrix2d& covariance,
                                 const std::function<bool(const Eigen::Vector2d&)>& visible, double p_detect = 1.0,
                                 int grid = 61, double max_mass = 0.999);

/// The same with the miss likelihood given point by point: `kept(p)` in [0, 1] is the
/// probability of all the misses if the object were at p (one view: 1 - p_d 1_V(p); several
/// independent views: the product of theirs; 0 where it cannot be). seen_mass is then the prior
/// mass the misses remove.
MissUpdate weightedMissUpdate(const Eigen::Vector2d& mean, const Eigen::Matrix2d& covariance,
                              const std::function<double(const Eigen::Vector2d&)>& kept, int grid = 61,
                                 double max_mass = 0.999);

}  // namespace rimp::estimation

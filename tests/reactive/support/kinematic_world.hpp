// Test support: a tiny world for the reactive controller's tests (reactive.md §3, §4):
// analytic ray casting against a convex workspace boundary, polygons and disks, and a lockstep
// unicycle integrator. Deliberately independent of the sim/ library.
#pragma once

#include "rimp/geometry/polygon.hpp"
#include "rimp/reactive/local_free_space.hpp"

#include <vector>

namespace rimp::reactive::testing {

using geometry::Disk;
using geometry::Polygon;
using geometry::Pose2;
using geometry::Vec2;

struct KinematicWorld {
  Polygon workspace;              ///< convex, CCW
  std::vector<Polygon> polygons;  ///< obstacles (familiar or not)
  std::vector<Disk> disks;        ///< unknown round obstacles

  /// Ranges along rays at `angles` (relative to pose.psi), clipped to range_max.
  Scan scan(const Pose2& pose, const std::vector<double>& angles, double range_max) const;
  /// Distance from a point to the nearest obstacle or wall (negative inside one).
  double clearance(const Vec2& p) const;
};

/// n angles equally spaced over a full turn, [-pi, pi) (or including +pi when closed).
std::vector<double> fullTurnAngles(int n, bool include_end = false);

/// Integrates the unicycle x' = v e_psi, psi' = omega over dt (exact arcs).
Pose2 integrateUnicycle(const Pose2& pose, double v, double omega, double dt);

}  // namespace rimp::reactive::testing

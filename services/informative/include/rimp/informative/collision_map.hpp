// Collision checks for the robot's disk against the map in a PlanRequest, through FCL.
//
// The plane is lifted to 3-D: every polygon edge (obstacles and the boundary) becomes a vertical
// wall of two triangles, each obstacle disk a vertical cylinder, the robot a sphere of radius r at
// z = 0 and a straight motion a capsule lying in the plane. A sphere (capsule) at z = 0 touches a
// wall iff the disk (swept disk) touches the edge in the plane; the inside of a polygon is handled
// by a point-in-polygon test on the centre, since walls are surfaces.
#pragma once

#include "rimp/geometry/polygon.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/StateValidityChecker.h>

#include <memory>
#include <vector>

namespace rimp::informative {

using geometry::Disk;
using geometry::Polygon;
using geometry::Vec2;

/// The map of a plan request: outer boundary, obstacle polygons (known walls and sensed ones)
/// and obstacle disks (sensed round obstacles).
struct PlanningMap {
  Polygon boundary;
  std::vector<Polygon> polygons;
  std::vector<Disk> disks;
};

/// Not thread-safe: queries reuse their FCL shapes and fill a lazy cache (one planning call at
/// a time; the informative planner keeps one map between its requests).
///
/// Most queries are answered from a cached clearance field instead of FCL: the signed distance
/// from the obstacles (positive in free space, capped at kClearanceCap) on a world-anchored grid
/// of step kClearanceStep, computed tile by tile on first use. The signed distance is
/// 1-Lipschitz, so a grid value s at distance d from the query point bounds the point's own
/// clearance to [s - d, s + d]: a disk of radius r is certainly free when s - d > r and certainly
/// in collision when s + d < r; only the band in between (near obstacles) goes to FCL. The
/// answers are FCL's, only faster: the planner's lattice of each request (anchored at its own
/// start) costs lookups instead of thousands of FCL queries.
class CollisionMap {
 public:
  static constexpr double kClearanceStep = 0.05;  ///< [m] grid step of the clearance field
  static constexpr double kClearanceCap = 1.5;    ///< [m] clearances above this are stored as this

  /// `cached` = false answers every query with FCL (the reference the cache is tested against).
  explicit CollisionMap(const PlanningMap& map, bool cached = true);
  ~CollisionMap();
  CollisionMap(const CollisionMap&) = delete;
  CollisionMap& operator=(const CollisionMap&) = delete;

  const PlanningMap& map() const { return map_; }

  /// Grows this map to `newer` when newer keeps the boundary and has the current polygons and
  /// disks as prefixes of its own (obstacles sensed since: the usual map update). Only the new
  /// obstacles are added to FCL and only the clearance tiles near them are recomputed. Returns
  /// false (and changes nothing) when newer is not such an extension: build a new map then.
  bool extend(const PlanningMap& newer);
  /// From the clearance field alone: 1 when every point of [a, b] is farther than r from every
  /// obstacle (and inside the boundary), 0 when it cannot tell (near obstacles: ask an exact
  /// test). r = 0 certifies a free line of sight. Sphere tracing: each step advances by the
  /// clearance bound, so a long segment in open space costs a few lookups.
  int certifySegment(const Vec2& a, const Vec2& b, double r) const;
  /// Computes every clearance tile now (e.g. on a map update, before the next request needs it).
  void precompute() const;
  /// Queries answered from the clearance field / by FCL since construction (for benchmarks).
  long cachedAnswers() const { return cached_answers_; }
  long fclAnswers() const { return fcl_answers_; }

  /// The disk of radius r centred at c lies inside the boundary and touches no obstacle.
  bool isDiskFree(const Vec2& c, double r) const;
  /// The disk swept along [a, b] is free (both ends and everything in between).
  bool isSweptDiskFree(const Vec2& a, const Vec2& b, double r) const;
  /// The same when the disk at a is known to be free (OMPL's motion-validator contract).
  bool isSweepFromFreeStartFree(const Vec2& a, const Vec2& b, double r) const;

 private:
  struct Fcl;
  struct Clearance;
  bool fclDiskFree(const Vec2& c, double r) const;
  bool fclSweepFree(const Vec2& a, const Vec2& b, double r) const;
  void addObstacles(std::size_t first_polygon, std::size_t first_disk);
  /// -1 certainly in collision, 1 certainly free, 0 unknown (ask FCL); `slack` widens the band.
  int certify(const Vec2& c, double r, double slack) const;
  PlanningMap map_;
  std::unique_ptr<Fcl> fcl_;
  std::unique_ptr<Clearance> clearance_;
  mutable long cached_answers_{0};
  mutable long fcl_answers_{0};
};

/// Two maps with the same content (boundary, polygons, disks, in order), compared exactly.
bool sameMap(const PlanningMap& a, const PlanningMap& b);

/// OMPL validity checker: a RealVectorStateSpace(2) state is valid when the robot's disk is free.
class DiskValidityChecker : public ompl::base::StateValidityChecker {
 public:
  DiskValidityChecker(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<const CollisionMap> map,
                      double robot_radius);
  bool isValid(const ompl::base::State* state) const override;

 private:
  std::shared_ptr<const CollisionMap> map_;
  double radius_;
};

/// OMPL motion validator with an exact swept-disk (capsule) check instead of sampling at a
/// resolution.
class SweptDiskMotionValidator : public ompl::base::MotionValidator {
 public:
  SweptDiskMotionValidator(const ompl::base::SpaceInformationPtr& si,
                           std::shared_ptr<const CollisionMap> map, double robot_radius);
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& last_valid) const override;

 private:
  std::shared_ptr<const CollisionMap> map_;
  double radius_;
};

Vec2 toVec2(const ompl::base::State* state);
void fromVec2(const Vec2& point, ompl::base::State* state);

}  // namespace rimp::informative

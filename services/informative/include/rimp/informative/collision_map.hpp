// Collision checks for the robot's disk against the map in a PlanRequest, through FCL.
//
// The plane is lifted to 3-D: every polygon edge (obstacles and the boundary) becomes a vertical
// wall of two triangles, each obstacle disk a vertical cylinder, the robot a sphere of radius r at
// z = 0 and a straight motion a capsule lying in the plane. A sphere (capsule) at z = 0 touches a
// wall iff the disk (swept disk) touches the edge in the plane; the inside of a polygon is handled
// by a point-in-polygon test on the centre, since walls are surfaces.
#pragma once

#include "rimp/geometry/polygon.hpp"
#include "rimp/plan/plan_request.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/StateValidityChecker.h>

#include <memory>
#include <vector>

namespace rimp::informative {

using geometry::Disk;
using geometry::Polygon;
using geometry::Vec2;

using plan::PlanningMap;  ///< the map of a plan request (rimp/plan/plan_request.hpp)

/// Not thread-safe: queries reuse their FCL shapes (one map per planning call).
class CollisionMap {
 public:
  explicit CollisionMap(const PlanningMap& map);
  ~CollisionMap();
  CollisionMap(const CollisionMap&) = delete;
  CollisionMap& operator=(const CollisionMap&) = delete;

  const PlanningMap& map() const { return map_; }

  /// The disk of radius r centred at c lies inside the boundary and touches no obstacle.
  bool isDiskFree(const Vec2& c, double r) const;
  /// The disk swept along [a, b] is free (both ends and everything in between).
  bool isSweptDiskFree(const Vec2& a, const Vec2& b, double r) const;
  /// The same when the disk at a is known to be free (OMPL's motion-validator contract).
  bool isSweepFromFreeStartFree(const Vec2& a, const Vec2& b, double r) const;

 private:
  struct Fcl;
  PlanningMap map_;
  std::unique_ptr<Fcl> fcl_;
};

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

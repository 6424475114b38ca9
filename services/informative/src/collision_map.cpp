#include "rimp/informative/collision_map.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/broadphase/default_broadphase_callbacks.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBB.h>
#include <fcl/narrowphase/collision.h>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <cmath>

namespace rimp::informative {
namespace {

constexpr double kWallHalfHeight = 1.0;

// One collision object per edge, so that the broadphase culls far edges of a large polygon (the
// boundary's bounding box is the whole workspace). OBB bounding volumes: FCL fits the query shape
// into the mesh's BV type on every query; for OBB that is closed form for spheres and capsules
// (OBBRSS fits a point cloud with an eigen-decomposition, AABB copies and transforms the mesh).
std::vector<std::shared_ptr<fcl::CollisionGeometryd>> wallsOf(const Polygon& polygon) {
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> walls;
  const std::size_t n = polygon.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2& a = polygon[k];
    const Vec2& b = polygon[(k + 1) % n];
    const std::vector<fcl::Vector3d> vertices{{a.x(), a.y(), -kWallHalfHeight},
                                              {b.x(), b.y(), -kWallHalfHeight},
                                              {b.x(), b.y(), kWallHalfHeight},
                                              {a.x(), a.y(), kWallHalfHeight}};
    const std::vector<fcl::Triangle> triangles{{0, 1, 2}, {0, 2, 3}};
    auto model = std::make_shared<fcl::BVHModel<fcl::OBBd>>();
    model->beginModel();
    model->addSubModel(vertices, triangles);
    model->endModel();
    walls.push_back(std::move(model));
  }
  return walls;
}

}  // namespace

struct CollisionMap::Fcl {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  // Query shapes kept between calls (the planner makes thousands of queries per request):
  // re-created only when the radius or the motion length changes.
  std::vector<std::pair<Vec2, Vec2>> boxes;  // bounding box of each obstacle polygon
  std::unique_ptr<fcl::CollisionObjectd> sphere;
  double sphere_radius{-1.0};
  std::unique_ptr<fcl::CollisionObjectd> capsule;
  double capsule_radius{-1.0};
  double capsule_length{-1.0};

  bool collides(fcl::CollisionObjectd& query) {
    query.computeAABB();
    fcl::DefaultCollisionData<double> data;
    manager.collide(&query, &data, fcl::DefaultCollisionFunction<double>);
    return data.result.isCollision();
  }
};

CollisionMap::CollisionMap(const PlanningMap& map) : map_(map), fcl_(std::make_unique<Fcl>()) {
  std::vector<fcl::CollisionObjectd*> raw;
  const auto add = [&](std::shared_ptr<fcl::CollisionGeometryd> geometry, const fcl::Transform3d& pose) {
    fcl_->objects.push_back(std::make_unique<fcl::CollisionObjectd>(std::move(geometry), pose));
    raw.push_back(fcl_->objects.back().get());
  };
  if (map_.boundary.size() >= 3)
    for (auto& wall : wallsOf(map_.boundary)) add(wall, fcl::Transform3d::Identity());
  for (const Polygon& polygon : map_.polygons) {
    fcl_->boxes.push_back(polygon.empty() ? std::make_pair(Vec2(1, 1), Vec2(0, 0)) : geometry::boundingBox(polygon));
    if (polygon.size() >= 3)
      for (auto& wall : wallsOf(polygon)) add(wall, fcl::Transform3d::Identity());
  }
  for (const Disk& disk : map_.disks) {
    fcl::Transform3d pose = fcl::Transform3d::Identity();
    pose.translation() = fcl::Vector3d(disk.center.x(), disk.center.y(), 0.0);
    add(std::make_shared<fcl::Cylinderd>(disk.radius, 2.0 * kWallHalfHeight), pose);
  }
  fcl_->manager.registerObjects(raw);
  fcl_->manager.setup();
}

CollisionMap::~CollisionMap() = default;

bool CollisionMap::isDiskFree(const Vec2& c, double r) const {
  if (!c.allFinite()) return false;
  // The walls (FCL) first; a disk touching no wall is inside a polygon iff its centre is, which
  // needs the point-in-polygon test only where the polygon's bounding box holds the centre.
  if (!fcl_->sphere || fcl_->sphere_radius != r) {
    fcl_->sphere = std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Sphered>(r));
    fcl_->sphere_radius = r;
  }
  fcl_->sphere->setTranslation(fcl::Vector3d(c.x(), c.y(), 0.0));
  if (fcl_->collides(*fcl_->sphere)) return false;
  if (map_.boundary.size() >= 3 && !geometry::contains(map_.boundary, c)) return false;
  for (std::size_t k = 0; k < map_.polygons.size(); ++k) {
    const auto& [lower, upper] = fcl_->boxes[k];
    if (c.x() < lower.x() || c.y() < lower.y() || c.x() > upper.x() || c.y() > upper.y()) continue;
    if (geometry::contains(map_.polygons[k], c)) return false;
  }
  return true;
}

bool CollisionMap::isSweptDiskFree(const Vec2& a, const Vec2& b, double r) const {
  return isDiskFree(a, r) && isSweepFromFreeStartFree(a, b, r);
}

bool CollisionMap::isSweepFromFreeStartFree(const Vec2& a, const Vec2& b, double r) const {
  if (!isDiskFree(b, r)) return false;
  const Vec2 delta = b - a;
  const double length = delta.norm();
  if (length < 1e-12) return true;
  // Both end disks are free, so the swept disk touches an obstacle only through its walls
  // (or a cylinder): one capsule query. fcl::Capsule lies along z; turn z onto the motion.
  fcl::Transform3d pose = fcl::Transform3d::Identity();
  const double heading = std::atan2(delta.y(), delta.x());
  pose.linear() = (Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitY()))
                      .toRotationMatrix();
  const Vec2 middle = 0.5 * (a + b);
  pose.translation() = fcl::Vector3d(middle.x(), middle.y(), 0.0);
  if (!fcl_->capsule || fcl_->capsule_radius != r || fcl_->capsule_length != length) {
    fcl_->capsule = std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Capsuled>(r, length));
    fcl_->capsule_radius = r;
    fcl_->capsule_length = length;
  }
  fcl_->capsule->setTransform(pose);
  return !fcl_->collides(*fcl_->capsule);
}

Vec2 toVec2(const ompl::base::State* state) {
  const auto* values = state->as<ompl::base::RealVectorStateSpace::StateType>()->values;
  return {values[0], values[1]};
}

void fromVec2(const Vec2& point, ompl::base::State* state) {
  auto* values = state->as<ompl::base::RealVectorStateSpace::StateType>()->values;
  values[0] = point.x();
  values[1] = point.y();
}

DiskValidityChecker::DiskValidityChecker(const ompl::base::SpaceInformationPtr& si,
                                         std::shared_ptr<const CollisionMap> map, double robot_radius)
    : ompl::base::StateValidityChecker(si), map_(std::move(map)), radius_(robot_radius) {}

bool DiskValidityChecker::isValid(const ompl::base::State* state) const {
  return map_->isDiskFree(toVec2(state), radius_);
}

SweptDiskMotionValidator::SweptDiskMotionValidator(const ompl::base::SpaceInformationPtr& si,
                                                   std::shared_ptr<const CollisionMap> map,
                                                   double robot_radius)
    : ompl::base::MotionValidator(si), map_(std::move(map)), radius_(robot_radius) {}

bool SweptDiskMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const {
  // OMPL's contract: s1 is valid.
  const bool free = map_->isSweepFromFreeStartFree(toVec2(s1), toVec2(s2), radius_);
  if (free) ++valid_; else ++invalid_;
  return free;
}

bool SweptDiskMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                                           std::pair<ompl::base::State*, double>& last_valid) const {
  if (checkMotion(s1, s2)) return true;
  // Bisection for the last free fraction (OMPL's contract); only used by OMPL-side callers.
  const Vec2 a = toVec2(s1);
  const Vec2 b = toVec2(s2);
  double lo = 0.0;
  double hi = 1.0;
  if (!map_->isDiskFree(a, radius_)) {
    hi = 0.0;
  } else {
    for (int k = 0; k < 30; ++k) {
      const double mid = 0.5 * (lo + hi);
      (map_->isSweptDiskFree(a, a + mid * (b - a), radius_) ? lo : hi) = mid;
    }
  }
  last_valid.second = lo;
  if (last_valid.first) fromVec2(a + lo * (b - a), last_valid.first);
  return false;
}

}  // namespace rimp::informative

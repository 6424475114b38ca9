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

#include <algorithm>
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

// The clearance field: f(p) = clamp(signed distance of p from the obstacles, -cap, cap), with
// the outside of the boundary, the inside of every polygon and of every disk counted as
// obstacle. A clamp of a minimum of signed distances is 1-Lipschitz, which is all the
// certificates in certify() need. Tiles of kTile x kTile grid nodes are computed on first use
// from the primitives within cap of the tile only.
struct CollisionMap::Clearance {
  static constexpr int kTile = 16;
  Vec2 origin;
  int nx{0}, ny{0}, tx{0}, ty{0};
  std::vector<double> value;
  mutable std::vector<char> done;

  Clearance(const Vec2& lower, const Vec2& upper) : origin(lower) {
    nx = static_cast<int>(std::ceil((upper.x() - lower.x()) / kClearanceStep)) + 1;
    ny = static_cast<int>(std::ceil((upper.y() - lower.y()) / kClearanceStep)) + 1;
    tx = (nx + kTile - 1) / kTile;
    ty = (ny + kTile - 1) / kTile;
    value.assign(static_cast<std::size_t>(nx) * ny, 0.0);
    done.assign(static_cast<std::size_t>(tx) * ty, 0);
  }
  Vec2 node(int i, int j) const { return origin + kClearanceStep * Vec2(i, j); }
  /// Tile index range [t0, t1] x [u0, u1] of tiles within `margin` of the box [lo, hi].
  void invalidate(Vec2 lo, Vec2 hi, double margin) {
    const auto tile = [&](double v, double o, int count) {
      return std::clamp(static_cast<int>(std::floor((v - o) / kClearanceStep / kTile)), 0, count - 1);
    };
    lo -= Vec2(margin + kClearanceStep, margin + kClearanceStep);
    hi += Vec2(margin + kClearanceStep, margin + kClearanceStep);
    for (int a = tile(lo.x(), origin.x(), tx); a <= tile(hi.x(), origin.x(), tx); ++a)
      for (int b = tile(lo.y(), origin.y(), ty); b <= tile(hi.y(), origin.y(), ty); ++b) done[a * ty + b] = 0;
  }
};

namespace {

bool boxesTouch(const Vec2& alo, const Vec2& ahi, const Vec2& blo, const Vec2& bhi, double margin) {
  return alo.x() <= bhi.x() + margin && blo.x() <= ahi.x() + margin && alo.y() <= bhi.y() + margin &&
         blo.y() <= ahi.y() + margin;
}

}  // namespace

CollisionMap::CollisionMap(const PlanningMap& map, bool cached) : map_(map), fcl_(std::make_unique<Fcl>()) {
  if (map_.boundary.size() >= 3) {
    std::vector<fcl::CollisionObjectd*> raw;
    for (auto& wall : wallsOf(map_.boundary)) {
      fcl_->objects.push_back(std::make_unique<fcl::CollisionObjectd>(wall, fcl::Transform3d::Identity()));
      raw.push_back(fcl_->objects.back().get());
    }
    fcl_->manager.registerObjects(raw);
    if (cached) {
      const auto [lower, upper] = geometry::boundingBox(map_.boundary);
      clearance_ = std::make_unique<Clearance>(lower, upper);
    }
  }
  addObstacles(0, 0);
  fcl_->manager.setup();
}

CollisionMap::~CollisionMap() = default;

void CollisionMap::addObstacles(std::size_t first_polygon, std::size_t first_disk) {
  std::vector<fcl::CollisionObjectd*> raw;
  const auto add = [&](std::shared_ptr<fcl::CollisionGeometryd> geometry, const fcl::Transform3d& pose) {
    fcl_->objects.push_back(std::make_unique<fcl::CollisionObjectd>(std::move(geometry), pose));
    raw.push_back(fcl_->objects.back().get());
  };
  for (std::size_t k = first_polygon; k < map_.polygons.size(); ++k) {
    const Polygon& polygon = map_.polygons[k];
    fcl_->boxes.push_back(polygon.empty() ? std::make_pair(Vec2(1, 1), Vec2(0, 0)) : geometry::boundingBox(polygon));
    if (polygon.size() >= 3)
      for (auto& wall : wallsOf(polygon)) add(wall, fcl::Transform3d::Identity());
    if (clearance_ && !polygon.empty()) clearance_->invalidate(fcl_->boxes.back().first, fcl_->boxes.back().second, kClearanceCap);
  }
  for (std::size_t k = first_disk; k < map_.disks.size(); ++k) {
    const Disk& disk = map_.disks[k];
    fcl::Transform3d pose = fcl::Transform3d::Identity();
    pose.translation() = fcl::Vector3d(disk.center.x(), disk.center.y(), 0.0);
    add(std::make_shared<fcl::Cylinderd>(disk.radius, 2.0 * kWallHalfHeight), pose);
    if (clearance_) {
      const Vec2 half(disk.radius, disk.radius);
      clearance_->invalidate(disk.center - half, disk.center + half, kClearanceCap);
    }
  }
  if (first_polygon == 0 && first_disk == 0) {
    fcl_->manager.registerObjects(raw);
  } else {
    for (auto* object : raw) fcl_->manager.registerObject(object);
    fcl_->manager.update();
  }
}

bool CollisionMap::extend(const PlanningMap& newer) {
  if (newer.boundary != map_.boundary || newer.polygons.size() < map_.polygons.size() ||
      newer.disks.size() < map_.disks.size())
    return false;
  for (std::size_t k = 0; k < map_.polygons.size(); ++k)
    if (newer.polygons[k] != map_.polygons[k]) return false;
  for (std::size_t k = 0; k < map_.disks.size(); ++k)
    if (newer.disks[k].center != map_.disks[k].center || newer.disks[k].radius != map_.disks[k].radius) return false;
  const std::size_t polygons = map_.polygons.size();
  const std::size_t disks = map_.disks.size();
  if (polygons == newer.polygons.size() && disks == newer.disks.size()) return true;
  map_ = newer;
  addObstacles(polygons, disks);
  return true;
}

void CollisionMap::precompute() const {
  if (!clearance_) return;
  for (int a = 0; a < clearance_->tx; ++a)
    for (int b = 0; b < clearance_->ty; ++b)
      if (!clearance_->done[a * clearance_->ty + b]) {
        const Vec2 p = clearance_->node(a * Clearance::kTile, b * Clearance::kTile);
        certify(p, 0.0, 0.0);
      }
}

int CollisionMap::certify(const Vec2& c, double r, double slack) const {
  if (!clearance_) return 0;
  Clearance& f = *clearance_;
  const Vec2 q = (c - f.origin) / kClearanceStep;
  if (!(q.x() > -0.5 && q.y() > -0.5 && q.x() < f.nx - 0.5 && q.y() < f.ny - 0.5)) return 0;  // NaN too
  const int i = static_cast<int>(q.x() + 0.5);
  const int j = static_cast<int>(q.y() + 0.5);
  const int tile = (i / Clearance::kTile) * f.ty + j / Clearance::kTile;
  if (!f.done[tile]) {
    // The tile's nodes from the primitives within the cap of the tile's box.
    const int i0 = (i / Clearance::kTile) * Clearance::kTile, j0 = (j / Clearance::kTile) * Clearance::kTile;
    const int i1 = std::min(f.nx, i0 + Clearance::kTile), j1 = std::min(f.ny, j0 + Clearance::kTile);
    const Vec2 lo = f.node(i0, j0), hi = f.node(i1 - 1, j1 - 1);
    const double cap = kClearanceCap;
    std::vector<std::pair<Vec2, Vec2>> boundary_edges;
    for (std::size_t k = 0; k < map_.boundary.size(); ++k) {
      const Vec2& a = map_.boundary[k];
      const Vec2& b = map_.boundary[(k + 1) % map_.boundary.size()];
      if (boxesTouch(a.cwiseMin(b), a.cwiseMax(b), lo, hi, cap)) boundary_edges.emplace_back(a, b);
    }
    std::vector<std::size_t> polygons;
    for (std::size_t k = 0; k < map_.polygons.size(); ++k)
      if (map_.polygons[k].size() >= 3 && boxesTouch(fcl_->boxes[k].first, fcl_->boxes[k].second, lo, hi, cap))
        polygons.push_back(k);
    std::vector<std::size_t> disks;
    for (std::size_t k = 0; k < map_.disks.size(); ++k) {
      const Vec2 half(map_.disks[k].radius, map_.disks[k].radius);
      if (boxesTouch(map_.disks[k].center - half, map_.disks[k].center + half, lo, hi, cap)) disks.push_back(k);
    }
    for (int a = i0; a < i1; ++a)
      for (int b = j0; b < j1; ++b) {
        const Vec2 p = f.node(a, b);
        double to_boundary = cap;
        for (const auto& [u, v] : boundary_edges) to_boundary = std::min(to_boundary, geometry::distanceToSegment(u, v, p));
        double s = geometry::contains(map_.boundary, p) ? to_boundary : -to_boundary;
        for (std::size_t k : polygons) {
          const Polygon& polygon = map_.polygons[k];
          double d = cap;
          for (std::size_t e = 0; e < polygon.size(); ++e)
            d = std::min(d, geometry::distanceToSegment(polygon[e], polygon[(e + 1) % polygon.size()], p));
          const auto& [blo, bhi] = fcl_->boxes[k];
          const bool inside = p.x() >= blo.x() && p.y() >= blo.y() && p.x() <= bhi.x() && p.y() <= bhi.y() &&
                              geometry::contains(polygon, p);
          s = std::min(s, inside ? -d : d);
        }
        for (std::size_t k : disks) s = std::min(s, (p - map_.disks[k].center).norm() - map_.disks[k].radius);
        f.value[static_cast<std::size_t>(a) * f.ny + b] = std::clamp(s, -cap, cap);
      }
    f.done[tile] = 1;
  }
  const double s = f.value[static_cast<std::size_t>(i) * f.ny + j];
  const double d = (c - f.node(i, j)).norm() + slack;
  constexpr double kTolerance = 1e-9;  // float noise in the distances: leave it to FCL
  if (s - d > r + kTolerance) return 1;
  if (s + d < r - kTolerance) return -1;
  return 0;
}

int CollisionMap::certifySegment(const Vec2& a, const Vec2& b, double r) const {
  if (!clearance_) return 0;
  Clearance& f = *clearance_;
  const Vec2 delta = b - a;
  const double length = delta.norm();
  if (!(length < 1e3)) return 0;
  const Vec2 direction = length > 0.0 ? Vec2(delta / length) : Vec2(1.0, 0.0);
  constexpr double kMinimumStep = 0.01;  // [m] closer to an obstacle than this: not our call
  double t = 0.0;
  for (int steps = 0; steps < 1000; ++steps) {
    const Vec2 p = a + std::min(t, length) * direction;
    if (certify(p, r + kMinimumStep, 0.0) <= 0) return 0;  // also fills the tile
    const Vec2 q = (p - f.origin) / kClearanceStep;
    const int i = static_cast<int>(q.x() + 0.5);
    const int j = static_cast<int>(q.y() + 0.5);
    // Every point within `free` of p is farther than r from the obstacles (1-Lipschitz bound).
    const double free = f.value[static_cast<std::size_t>(i) * f.ny + j] - (p - f.node(i, j)).norm() - r;
    if (t >= length) return 1;
    t += free;
  }
  return 0;
}

bool CollisionMap::isDiskFree(const Vec2& c, double r) const {
  if (!c.allFinite()) return false;
  if (const int known = certify(c, r, 0.0); known != 0) {
    ++cached_answers_;
    return known > 0;
  }
  ++fcl_answers_;
  return fclDiskFree(c, r);
}

bool CollisionMap::fclDiskFree(const Vec2& c, double r) const {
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
  if (clearance_ && length < 1e3) {
    // Every point of the segment is within length / 2 of its middle: one lookup settles the
    // motions far from obstacles.
    if (certify(a + 0.5 * delta, r, 0.5 * length) > 0) {
      ++cached_answers_;
      return true;
    }
    if (certifySegment(a, b, r) > 0) {
      ++cached_answers_;
      return true;
    }
  }
  ++fcl_answers_;
  return fclSweepFree(a, b, r);
}

bool CollisionMap::fclSweepFree(const Vec2& a, const Vec2& b, double r) const {
  const Vec2 delta = b - a;
  const double length = delta.norm();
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

bool sameMap(const PlanningMap& a, const PlanningMap& b) {
  if (a.boundary != b.boundary || a.polygons != b.polygons || a.disks.size() != b.disks.size()) return false;
  for (std::size_t k = 0; k < a.disks.size(); ++k)
    if (a.disks[k].center != b.disks[k].center || a.disks[k].radius != b.disks[k].radius) return false;
  return true;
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

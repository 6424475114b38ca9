#include "rimp/reactive/sensed_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace rimp::reactive {
namespace {

Vec2 heading(double psi) { return {std::cos(psi), std::sin(psi)}; }

std::vector<geometry::Disk> enclosingDisks(const std::vector<scenario::NamedPolygon>& polygons) {
  std::vector<geometry::Disk> out;
  out.reserve(polygons.size());
  for (const auto& p : polygons) out.push_back(geometry::enclosingDisk(p.vertices));
  return out;
}

// Whether the polygon inside `bound` can be nearer to p than `d`: its distance is at least p's
// to the disk (enclosingDisk), so when that is d or more, min(d, its distance) is d.
bool mayBeNearer(const geometry::Disk& bound, const Vec2& p, double d) {
  return !((p - bound.center).norm() - bound.radius >= d);
}

}  // namespace

SensedMap::SensedMap(const scenario::Knowledge& knowledge, const ExecutorParams& params)
    : knowledge_(knowledge), params_(params), known_bounds_(enclosingDisks(knowledge.workspace.known)) {}

bool SensedMap::forgetAround(const Vec2& centre, double radius) {
  bool changed = false;
  for (auto it = sensed_.begin(); it != sensed_.end();) {
    if ((it->second.first - centre).norm() < radius) {
      it = sensed_.erase(it);
      changed = true;
    } else {
      ++it;
    }
  }
  if (changed) ++revision_;
  return changed;
}

void SensedMap::setRecognized(const std::vector<scenario::NamedPolygon>& recognized) {
  recognized_ = recognized;
  recognized_bounds_ = enclosingDisks(recognized_);
}

bool SensedMap::update(const geometry::Pose2& pose, const Scan& scan, double time,
                       const std::vector<ObjectBeliefState>& beliefs) {
  bool changed = false;
  const auto& boundary = knowledge_.workspace.boundary;
  const auto& P = params_;
  // (reconstruction) Free-space carving: a stored point that a ray now passes clearly beyond
  // is gone (a movable object that was moved, or returns on an object recorded while its
  // belief was still elsewhere); otherwise such phantoms block the corridors for good.
  const std::size_t n = scan.angles.size();
  const double dtheta = n > 1 ? (scan.angles.back() - scan.angles.front()) / static_cast<double>(n - 1) : 0.0;
  for (auto it = sensed_.begin(); it != sensed_.end();) {
    const Vec2 d = it->second.first - pose.position;
    const double dist = d.norm();
    bool carved = false;
    if (n > 0 && dist < scan.range_max - P.carve_range_margin && dist > P.carve_min_distance) {
      const double bearing = geometry::wrapAngle(std::atan2(d.y(), d.x()) - pose.psi);
      const auto k = std::lower_bound(scan.angles.begin(), scan.angles.end(), bearing);
      for (auto c : {k, k == scan.angles.begin() ? k : k - 1}) {
        if (c == scan.angles.end()) continue;
        const std::size_t j = static_cast<std::size_t>(c - scan.angles.begin());
        const double lateral = dist * std::abs(geometry::wrapAngle(scan.angles[j] - bearing));
        const double rj = std::isfinite(scan.ranges[j]) ? scan.ranges[j] : scan.range_max;
        if (lateral < std::min(0.5 * dist * dtheta, P.carve_lateral) + 1e-9 && rj > dist + P.carve_beyond)
          carved = true;
      }
    }
    if (carved) {
      it = sensed_.erase(it);
      changed = true;
      ++revision_;
    } else {
      ++it;
    }
  }
  for (std::size_t j = 0; j < scan.ranges.size(); ++j) {
    const double range = scan.ranges[j];
    if (!std::isfinite(range) || range <= scan.range_cutoff || range >= scan.range_max - 1e-6) continue;
    const Vec2 p = pose.position + range * heading(pose.psi + scan.angles[j]);
    // Returns explained by what is already known are not new obstacles.
    if (!geometry::contains(boundary, p) || geometry::distanceToBoundary(boundary, p) < P.known_return_margin) continue;
    bool known = false;
    const auto& known_polygons = knowledge_.workspace.known;
    for (std::size_t i = 0; i < known_polygons.size() && !known; ++i)
      if (mayBeNearer(known_bounds_[i], p, P.known_return_margin) &&
          geometry::signedDistance(known_polygons[i].vertices, p) < P.known_return_margin)
        known = true;
    for (std::size_t i = 0; i < recognized_.size() && !known; ++i)
      if (mayBeNearer(recognized_bounds_[i], p, P.known_return_margin) &&
          geometry::signedDistance(recognized_[i].vertices, p) < P.known_return_margin)
        known = true;
    // Returns on a movable object are not obstacles of the map; the carried object is where
    // the gripper holds it (the simulator's scanner sees through it), so only returns inside
    // its own disk are discarded: what touches it from outside is a real obstacle.
    for (const auto& b : beliefs)
      if (!known && (p - b.mean).norm() < b.radius + (b.held ? P.held_return_margin : P.object_return_margin))
        known = true;
    if (known) continue;
    const std::pair<long, long> cell{static_cast<long>(std::floor(p.x() / P.sensed_cell)),
                                     static_cast<long>(std::floor(p.y() / P.sensed_cell))};
    if (sensed_.emplace(cell, std::make_pair(p, time)).second) {
      changed = true;
      ++revision_;
    }
  }
  return changed;
}

std::vector<SensedMap::Cluster> SensedMap::clusters(const std::vector<ObjectBeliefState>& beliefs) const {
  return clustersWithin(beliefs, Vec2::Zero(), std::numeric_limits<double>::infinity());
}

std::vector<SensedMap::Cluster> SensedMap::clustersWithin(const std::vector<ObjectBeliefState>& beliefs,
                                                          const Vec2& centre, double radius) const {
  std::map<std::pair<long, long>, std::pair<Vec2, double>> cells;
  for (const auto& [cell, entry] : sensed_) {
    if ((entry.first - centre).norm() > radius) continue;
    bool object = false;
    for (const auto& b : beliefs)
      if ((entry.first - b.mean).norm() < b.radius + params_.cluster_object_margin) object = true;
    if (!object) cells.emplace(cell, entry);
  }
  std::vector<Cluster> out;
  std::set<std::pair<long, long>> done;
  for (const auto& [start, first] : cells) {
    if (done.count(start)) continue;
    Cluster c;
    c.newest = first.second;
    std::vector<std::pair<long, long>> stack{start};
    done.insert(start);
    while (!stack.empty()) {
      const auto cell = stack.back();
      stack.pop_back();
      const auto& entry = cells.at(cell);
      c.points.push_back(entry.first);
      c.newest = std::max(c.newest, entry.second);
      for (long dx = -1; dx <= 1; ++dx)
        for (long dy = -1; dy <= 1; ++dy) {
          const std::pair<long, long> nb{cell.first + dx, cell.second + dy};
          if (cells.count(nb) && done.insert(nb).second) stack.push_back(nb);
        }
    }
    c.hull = geometry::convexHull(c.points);
    out.push_back(std::move(c));
  }
  return out;
}

SensedMap::Clearance SensedMap::clearance(int ignore_object, const std::vector<ObjectBeliefState>& beliefs) const {
  Clearance c;
  c.knowledge_ = &knowledge_;
  c.recognized_ = &recognized_;
  c.known_bounds_ = &known_bounds_;
  c.recognized_bounds_ = &recognized_bounds_;
  std::vector<BeliefKey> key;
  key.reserve(beliefs.size());
  for (const auto& b : beliefs) key.push_back({b.mean, b.radius, b.held});
  if (!points_cache_ || points_cache_->revision != revision_ || !(points_cache_->beliefs == key)) {
    auto points = std::make_shared<std::vector<Vec2>>();
    for (const auto& [cell, entry] : sensed_) {
      // Returns the beliefs explain as movable objects are checked as those objects below. The
      // held one too, but only its own disk (plus the grasp snap): returns recorded on it before
      // the grasp are stale, anything further out is a real obstacle next to it.
      bool object = false;
      for (const auto& b : beliefs)
        if ((entry.first - b.mean).norm() < b.radius + (b.held ? params_.free_held_margin : params_.free_object_margin))
          object = true;
      if (!object) points->push_back(entry.first);
    }
    points_cache_ = PointsCache{revision_, std::move(key), std::move(points)};
  }
  c.points_ = points_cache_->points;
  for (const auto& b : beliefs)
    if (b.id != ignore_object && !b.held) c.objects_.push_back(geometry::Disk{b.mean, b.radius});
  return c;
}

double SensedMap::Clearance::at(const Vec2& p) const {
  const auto& boundary = knowledge_->workspace.boundary;
  const double wall = geometry::distanceToBoundary(boundary, p);
  if (!geometry::contains(boundary, p)) return -wall;
  double d = wall;
  const auto& known = knowledge_->workspace.known;
  for (std::size_t i = 0; i < known.size(); ++i)
    if (mayBeNearer((*known_bounds_)[i], p, d)) d = std::min(d, geometry::signedDistance(known[i].vertices, p));
  for (std::size_t i = 0; i < recognized_->size(); ++i)
    if (mayBeNearer((*recognized_bounds_)[i], p, d))
      d = std::min(d, geometry::signedDistance((*recognized_)[i].vertices, p));
  double nearest2 = d > 0.0 ? d * d : 0.0;  // squared distances: one sqrt per query
  for (const auto& q : *points_) nearest2 = std::min(nearest2, (q - p).squaredNorm());
  d = std::min(d, std::sqrt(nearest2));
  for (const auto& o : objects_) d = std::min(d, (o.center - p).norm() - o.radius);
  return d;
}

bool SensedMap::freeForDisk(const Vec2& p, double radius, int ignore_object,
                            const std::vector<ObjectBeliefState>& beliefs) const {
  return clearance(ignore_object, beliefs).at(p) >= radius;
}

bool SensedMap::nearSensedSince(const Vec2& p, double radius, double since,
                                const std::vector<ObjectBeliefState>& beliefs) const {
  for (const auto& [cell, entry] : sensed_)
    if (entry.second > since && (entry.first - p).norm() < radius) return true;
  for (const auto& c : clusters(beliefs))
    if (c.newest > since && c.hull.size() >= 3 && geometry::contains(c.hull, p)) return true;
  for (const auto& poly : recognized_)
    if (geometry::signedDistance(poly.vertices, p) < radius) return true;
  return false;
}

plan::PlanningMap SensedMap::planningMap(int except_object, const std::vector<ObjectBeliefState>& beliefs,
                                                const Vec2& robot) const {
  plan::PlanningMap map;
  map.boundary = knowledge_.workspace.boundary;
  for (const auto& p : knowledge_.workspace.known) map.polygons.push_back(p.vertices);
  for (const auto& p : recognized_) map.polygons.push_back(p.vertices);
  // Each cluster of sensed points becomes the convex hull of its points, each point widened to
  // a small square so that a face seen edge-on still has area. The robot stands where it
  // stands: a hull that would reach its disk (noise, two obstacles merged) falls back to small
  // disks at the points that keep clear of it, so the planner never sees its start in collision.
  const double r = knowledge_.robot.radius;
  const double w = params_.sensed_point_radius;
  const double gap = params_.start_clearance;
  for (const auto& c : clusters(beliefs)) {
    std::vector<Vec2> corners;
    for (const auto& p : c.points)
      for (const Vec2& d : {Vec2(w, w), Vec2(-w, w), Vec2(-w, -w), Vec2(w, -w)}) corners.push_back(p + d);
    const Polygon hull = geometry::convexHull(corners);
    if (hull.size() >= 3 && geometry::signedDistance(hull, robot) > r + gap) {
      map.polygons.push_back(hull);
      continue;
    }
    for (const auto& p : c.points)
      if ((p - robot).norm() > r + w + gap) map.disks.push_back(geometry::Disk{p, w});
  }
  for (const auto& b : beliefs) {
    if (b.id == except_object || b.held) continue;
    // An object the robot touches (just released, or a mean off by the contact) is shrunk to
    // clear the start: the planner refuses a start in collision.
    const double room = (b.mean - robot).norm() - r - gap;
    const double radius = std::min(b.radius, room);
    if (radius > params_.min_object_disk) map.disks.push_back(geometry::Disk{b.mean, radius});
  }
  return map;
}

Scan SensedMap::completeScan(const geometry::Pose2& pose, const Scan& scan,
                             const std::vector<ObjectBeliefState>& beliefs) const {
  const std::size_t n = scan.angles.size();
  if (n < 2) return scan;
  const double span = scan.angles.back() - scan.angles.front();
  const double dtheta = span / static_cast<double>(n - 1);
  const double unseen = 2.0 * M_PI - span;  // from the last ray round to the first
  // A full turn already (the last ray a spacing or less before the first one again).
  if (!(dtheta > 0.0) || unseen <= 1.5 * dtheta) return scan;
  const int added = static_cast<int>(std::ceil(unseen / dtheta)) - 1;  // rays strictly inside the gap
  const double spacing = unseen / (added + 1);
  const double rmax = scan.range_max;
  const Vec2 x = pose.position;
  const double r = knowledge_.robot.radius;
  const double w = params_.sensed_point_radius;

  // What is remembered within reach of the added rays.
  std::vector<Polygon> polygons;
  for (const auto& p : knowledge_.workspace.known) polygons.push_back(p.vertices);
  for (const auto& p : recognized_) polygons.push_back(p.vertices);
  std::vector<geometry::Disk> disks;
  // Only the points within reach: a cluster cut at that circle is still part of one convex
  // obstacle's returns, so its hull still lies inside the obstacle.
  for (const auto& c : clustersWithin(beliefs, x, rmax + w)) {
    std::vector<Vec2> corners;
    for (const auto& p : c.points)
      for (const Vec2& d : {Vec2(w, w), Vec2(-w, w), Vec2(-w, -w), Vec2(w, -w)}) corners.push_back(p + d);
    const Polygon hull = geometry::convexHull(corners);
    // A hull reaching the robot disk (two obstacles merged, noise) would put the scanner inside
    // it; its points stand alone then, as they do on the planning map.
    if (hull.size() >= 3 && geometry::signedDistance(hull, x) > r) {
      polygons.push_back(hull);
    } else {
      for (const auto& p : c.points)
        if ((p - x).norm() > r + w - params_.memory_overlap) disks.push_back(geometry::Disk{p, w});
    }
  }
  // An object disk that overlaps the robot disk by more than memory_overlap is contradicted by
  // the robot standing there (a prior mean never corrected, a belief off by more than the
  // contact): casting it would read as the body touching something and stop every drive.
  for (const auto& b : beliefs) {
    const double dist = (b.mean - x).norm();
    if (!b.held && dist < rmax + b.radius && dist > r + b.radius - params_.memory_overlap)
      disks.push_back(geometry::Disk{b.mean, b.radius});
  }

  Scan out = scan;
  out.angles.reserve(n + static_cast<std::size_t>(added));
  out.ranges.reserve(n + static_cast<std::size_t>(added));
  for (int k = 1; k <= added; ++k) {
    const double angle = scan.angles.back() + spacing * k;
    const Vec2 d = heading(pose.psi + angle);
    double range = rmax;
    if (const auto t = geometry::rayPolygonIntersection(x, d, knowledge_.workspace.boundary)) range = std::min(range, *t);
    for (const auto& poly : polygons)
      if (const auto t = geometry::rayPolygonIntersection(x, d, poly)) range = std::min(range, *t);
    for (const auto& disk : disks)
      if (const auto t = geometry::rayDiskIntersection(x, d, disk)) range = std::min(range, *t);
    out.angles.push_back(angle);
    out.ranges.push_back(range);
  }
  return out;
}

geometry::GridSearchResult SensedMap::search(const Vec2& from, double radius, int ignore_object,
                                             const std::vector<ObjectBeliefState>& beliefs,
                                             const std::optional<Vec2>& goal) const {
  const auto grid = geometry::GridSpec::covering(knowledge_.workspace.boundary, params_.corridor_cell);
  const Clearance field = clearance(ignore_object, beliefs);
  return geometry::gridBreadthFirst(grid, from, [&](const Vec2& c) { return field.at(c) >= radius; }, goal);
}

geometry::GridSearchResult SensedMap::cheapestPath(const Vec2& from, const Vec2& goal, double radius,
                                                   int ignore_object, const std::vector<ObjectBeliefState>& beliefs,
                                                   const geometry::InflationCost& inflation,
                                                   const std::function<bool(const Vec2&)>& blocked) const {
  const auto grid = geometry::GridSpec::covering(knowledge_.workspace.boundary, params_.corridor_cell);
  const Clearance field = clearance(ignore_object, beliefs);
  return geometry::gridCheapestPath(
      grid, from,
      [&](const Vec2& c) {
        if (blocked && blocked(c)) return std::numeric_limits<double>::infinity();
        return inflation.at(field.at(c) - radius);
      },
      goal);
}

}  // namespace rimp::reactive

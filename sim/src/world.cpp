#include "rimp/sim/world.hpp"

#include "rimp/sim/triangulation.hpp"

#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace rimp::sim {
namespace {

using geometry::Polygon;
using geometry::Vec2;

// Common z extent of every extruded body. Any positive value gives the planar distance because
// all prisms and cylinders share it.
constexpr double kHeight = 1.0;

fcl::Transform3d placement(const Vec2& p) {
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.translation() << p.x(), p.y(), 0.0;
  return tf;
}

// A convex counter-clockwise polygon extruded to a prism: bottom face, top face, one quad per
// edge, each listed counter-clockwise seen from outside (FCL's Convex face convention).
std::shared_ptr<fcl::Convexd> convexPrism(const Polygon& polygon) {
  const int n = static_cast<int>(polygon.size());
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  for (const auto& v : polygon) vertices->emplace_back(v.x(), v.y(), -0.5 * kHeight);
  for (const auto& v : polygon) vertices->emplace_back(v.x(), v.y(), 0.5 * kHeight);
  auto faces = std::make_shared<std::vector<int>>();
  faces->push_back(n);
  for (int i = n - 1; i >= 0; --i) faces->push_back(i);
  faces->push_back(n);
  for (int i = 0; i < n; ++i) faces->push_back(n + i);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    faces->insert(faces->end(), {4, i, j, n + j, n + i});
  }
  return std::make_shared<fcl::Convexd>(vertices, n + 2, faces);
}

double boxDistance(const Vec2& lo, const Vec2& hi, const Vec2& p) {
  const Vec2 d = (lo - p).cwiseMax(p - hi).cwiseMax(Vec2::Zero());
  return d.norm();
}

// Whether the ray origin + t direction (t >= 0) can meet the disk at some t <= range.
bool mayHitWithin(const Vec2& origin, const Vec2& direction, const Disk& disk, double range) {
  const Vec2 f = origin - disk.center;
  const double c = f.squaredNorm() - disk.radius * disk.radius;
  if (c <= 0.0) return true;  // the origin is inside it
  const double b = f.dot(direction);
  if (b >= 0.0) return false;  // outside and heading away from it
  const double a = direction.squaredNorm();
  const double disc = b * b - a * c;
  if (disc < 0.0) return false;  // passes beside it
  return (-b - std::sqrt(disc)) / a <= range;
}

}  // namespace

bool Exclusions::excludes(const ObstacleRef& ref) const {
  if (obstacle && *obstacle == ref) return true;
  if (ref.kind == ObstacleKind::Object)
    return std::find(objects.begin(), objects.end(), ref.index) != objects.end();
  return false;
}

struct World::Impl {
  // One convex FCL piece of a static obstacle, with its planar shape for the exact fallback.
  struct Piece {
    ObstacleRef ref;
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
    bool is_disk{false};
    Disk disk;
    Polygon polygon;
    Vec2 where{0.0, 0.0};  // placement of the geometry: the centre of a disk, 0 for a prism
    Vec2 lo, hi;           // planar bounding box
  };
  // A whole static obstacle for the ray and line-of-sight queries.
  struct Occluder {
    ObstacleRef ref;
    bool is_disk{false};
    Disk disk;
    Polygon polygon;
    Disk bound;  // a polygon's: a disk holding it, a little larger (castRay skips it with that)
  };
  struct Object {
    int id{0};
    double radius{0.0};
    Vec2 position{0.0, 0.0};
    std::shared_ptr<fcl::Cylinderd> geometry;
  };

  Polygon boundary;
  std::vector<std::string> known_names, recognizable_names, unknown_names;
  std::vector<scenario::NamedPolygon> recognizable;
  std::vector<Piece> pieces;
  std::vector<Occluder> occluders;
  std::vector<Object> objects;  // ascending id
  std::vector<int> object_ids;
  double tolerance{1e-4};
  mutable std::size_t fallbacks{0};

  bool hasId(int id) const {
    return std::any_of(objects.begin(), objects.end(), [id](const Object& o) { return o.id == id; });
  }

  const Object& object(int id) const {
    for (const auto& o : objects)
      if (o.id == id) return o;
    throw std::out_of_range("sim world: no movable object with id " + std::to_string(id));
  }
  Object& object(int id) { return const_cast<Object&>(static_cast<const Impl*>(this)->object(id)); }

  void addPolygon(ObstacleRef ref, const std::string& what, const Polygon& input) {
    const Polygon polygon = geometry::counterClockwise(input);
    occluders.push_back({ref, false, {}, polygon, geometry::enclosingDisk(polygon)});
    std::vector<Polygon> convex;
    if (geometry::isStrictlyConvex(polygon)) {
      convex.push_back(polygon);
    } else {
      std::vector<Triangle> triangles;
      try {
        triangles = triangulate(polygon);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("sim world: " + what + ": " + e.what());
      }
      for (const auto& t : triangles) convex.push_back({t[0], t[1], t[2]});
    }
    for (auto& c : convex) {
      Piece piece;
      piece.ref = ref;
      piece.geometry = convexPrism(c);
      std::tie(piece.lo, piece.hi) = geometry::boundingBox(c);
      piece.polygon = std::move(c);
      pieces.push_back(std::move(piece));
    }
  }

  void addDisk(ObstacleRef ref, const std::string& what, const Disk& disk) {
    if (!(disk.radius > 0.0) || !std::isfinite(disk.radius))
      throw std::invalid_argument("sim world: " + what + ": disk radius must be positive, got " +
                                  std::to_string(disk.radius));
    occluders.push_back({ref, true, disk, {}, disk});
    Piece piece;
    piece.ref = ref;
    piece.is_disk = true;
    piece.disk = disk;
    piece.where = disk.center;
    piece.geometry = std::make_shared<fcl::Cylinderd>(disk.radius, kHeight);
    piece.lo = disk.center - Vec2::Constant(disk.radius);
    piece.hi = disk.center + Vec2::Constant(disk.radius);
    pieces.push_back(std::move(piece));
  }

  // Exact planar signed distance from a disk body to a piece (negative when overlapping).
  static double planarDistance(const Disk& body, const Piece& piece) {
    if (piece.is_disk)
      return (body.center - piece.disk.center).norm() - body.radius - piece.disk.radius;
    return geometry::signedDistance(piece.polygon, body.center) - body.radius;
  }

  // Signed clearance of the boundary: negative when the body crosses a wall or is outside.
  double wallClearance(const Disk& body) const {
    const double d = geometry::distanceToBoundary(boundary, body.center);
    return geometry::contains(boundary, body.center) ? d - body.radius : -(d + body.radius);
  }

  std::shared_ptr<fcl::Cylinderd> shrunk(const Disk& body) const {
    if (!(body.radius > tolerance))
      throw std::invalid_argument("sim world: body radius " + std::to_string(body.radius) +
                                  " must exceed the contact tolerance " + std::to_string(tolerance));
    return std::make_shared<fcl::Cylinderd>(body.radius - tolerance, kHeight);
  }

  // True when the shrunk body overlaps the geometry placed at `where`.
  bool collide(const fcl::Cylinderd& body, const Vec2& at, const fcl::CollisionGeometryd& other,
               const Vec2& where, const Disk& planar_body, const Piece* planar_piece,
               const Object* planar_object) const {
    try {
      fcl::CollisionRequestd request;
      fcl::CollisionResultd result;
      fcl::collide(&body, placement(at), &other, placement(where), request, result);
      return result.isCollision();
    } catch (const std::exception&) {
      ++fallbacks;
      const double d = planar_piece ? planarDistance(planar_body, *planar_piece)
                                    : (planar_body.center - planar_object->position).norm() -
                                          planar_body.radius - planar_object->radius;
      return d < -tolerance;
    }
  }

  // Clearance of the real body from FCL's distance between the shrunk body and the geometry;
  // a shrunk body that still overlaps is answered by the exact planar signed distance.
  double distance(const fcl::Cylinderd& body, const Vec2& at, const fcl::CollisionGeometryd& other,
                  const Vec2& where, double planar) const {
    try {
      fcl::DistanceRequestd request;
      request.distance_tolerance = 1e-9;
      fcl::DistanceResultd result;
      const double d = fcl::distance(&body, placement(at), &other, placement(where), request, result);
      if (d < 0.0) return std::min(planar, -tolerance);
      return d - tolerance;
    } catch (const std::exception&) {
      ++fallbacks;
      return planar;
    }
  }
};

World::World(const scenario::ScenarioWithTruth& scenario, double contact_tolerance)
    : impl_(std::make_unique<Impl>()) {
  if (!(contact_tolerance > 0.0) || !std::isfinite(contact_tolerance))
    throw std::invalid_argument("sim world: contact tolerance must be positive");
  impl_->tolerance = contact_tolerance;
  const auto& ws = scenario.knowledge.workspace;
  impl_->boundary = geometry::counterClockwise(ws.boundary);
  if (impl_->boundary.size() < 3 || !geometry::isSimple(impl_->boundary))
    throw std::invalid_argument("sim world: workspace.boundary must be a simple polygon with at "
                                "least 3 vertices (got " +
                                std::to_string(ws.boundary.size()) + " vertices)");
  for (std::size_t i = 0; i < ws.known.size(); ++i)
    impl_->addPolygon({ObstacleKind::Known, static_cast<int>(i)},
                      "known polygon '" + ws.known[i].name + "'", ws.known[i].vertices);
  const auto& truth = scenario.truth;
  for (std::size_t i = 0; i < truth.recognizable.size(); ++i)
    impl_->addPolygon({ObstacleKind::Recognizable, static_cast<int>(i)},
                      "recognizable polygon '" + truth.recognizable[i].name + "'",
                      truth.recognizable[i].vertices);
  for (std::size_t i = 0; i < truth.unknown_obstacles.size(); ++i) {
    const auto& u = truth.unknown_obstacles[i];
    const ObstacleRef ref{ObstacleKind::Unknown, static_cast<int>(i)};
    const std::string what = "unknown obstacle '" + u.name + "'";
    if (u.is_disk)
      impl_->addDisk(ref, what, u.disk);
    else
      impl_->addPolygon(ref, what, u.polygon);
  }
  for (const auto& k : ws.known) impl_->known_names.push_back(k.name);
  for (const auto& r : truth.recognizable) {
    impl_->recognizable_names.push_back(r.name);
    impl_->recognizable.push_back({r.name, geometry::counterClockwise(r.vertices)});
  }
  for (const auto& u : truth.unknown_obstacles) impl_->unknown_names.push_back(u.name);

  std::map<int, Vec2> positions;
  for (const auto& [id, p] : truth.object_positions) {
    if (!positions.emplace(id, p).second)
      throw std::invalid_argument("sim world: truth.object_positions: object " +
                                  std::to_string(id) + " has more than one true position");
  }
  for (const auto& prior : scenario.knowledge.objects) {
    const auto it = positions.find(prior.id);
    if (it == positions.end())
      throw std::invalid_argument("sim world: object " + std::to_string(prior.id) +
                                  " has no true position in truth.object_positions");
    if (impl_->hasId(prior.id))
      throw std::invalid_argument("sim world: objects: id " + std::to_string(prior.id) +
                                  " appears twice");
    if (!(prior.radius > contact_tolerance) || !std::isfinite(prior.radius))
      throw std::invalid_argument("sim world: object " + std::to_string(prior.id) +
                                  ": radius must be positive, got " + std::to_string(prior.radius));
    Impl::Object o;
    o.id = prior.id;
    o.radius = prior.radius;
    o.position = it->second;
    o.geometry = std::make_shared<fcl::Cylinderd>(prior.radius, kHeight);
    impl_->objects.push_back(std::move(o));
    positions.erase(it);
  }
  if (!positions.empty())
    throw std::invalid_argument("sim world: truth.object_positions names object " +
                                std::to_string(positions.begin()->first) +
                                ", which is not among the objects");
  std::sort(impl_->objects.begin(), impl_->objects.end(),
            [](const auto& a, const auto& b) { return a.id < b.id; });
  for (const auto& o : impl_->objects) impl_->object_ids.push_back(o.id);
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

std::string World::describe(const ObstacleRef& ref) const {
  const auto name = [&](const std::vector<std::string>& names) {
    return ref.index >= 0 && static_cast<std::size_t>(ref.index) < names.size()
               ? "'" + names[static_cast<std::size_t>(ref.index)] + "'"
               : "#" + std::to_string(ref.index);
  };
  switch (ref.kind) {
    case ObstacleKind::Wall: return "wall";
    case ObstacleKind::Known: return "known polygon " + name(impl_->known_names);
    case ObstacleKind::Recognizable: return "recognizable polygon " + name(impl_->recognizable_names);
    case ObstacleKind::Unknown: return "unknown obstacle " + name(impl_->unknown_names);
    case ObstacleKind::Object: return "object " + std::to_string(ref.index);
  }
  return "?";
}

std::optional<ObstacleRef> World::collision(const Disk& body, const Exclusions& excluded) const {
  const Impl& w = *impl_;
  const ObstacleRef wall{ObstacleKind::Wall, -1};
  if (!excluded.excludes(wall) && w.wallClearance(body) < -w.tolerance) return wall;
  const auto cylinder = w.shrunk(body);
  for (const auto& piece : w.pieces) {
    if (excluded.excludes(piece.ref)) continue;
    if (boxDistance(piece.lo, piece.hi, body.center) >= body.radius) continue;
    if (w.collide(*cylinder, body.center, *piece.geometry, piece.where, body, &piece, nullptr))
      return piece.ref;
  }
  for (const auto& o : w.objects) {
    const ObstacleRef ref{ObstacleKind::Object, o.id};
    if (excluded.excludes(ref)) continue;
    if ((o.position - body.center).norm() >= o.radius + body.radius) continue;
    if (w.collide(*cylinder, body.center, *o.geometry, o.position, body, nullptr, &o)) return ref;
  }
  return std::nullopt;
}

BodyClearance World::clearance(const Disk& body, const Exclusions& excluded) const {
  const Impl& w = *impl_;
  BodyClearance c;
  const auto consider = [&c](double value, const ObstacleRef& ref, bool is_static) {
    if (value < c.overall) {
      c.overall = value;
      c.overall_with = ref;
    }
    if (is_static && value < c.obstacles) {
      c.obstacles = value;
      c.obstacles_with = ref;
    }
  };
  const ObstacleRef wall{ObstacleKind::Wall, -1};
  if (!excluded.excludes(wall)) consider(w.wallClearance(body), wall, true);
  const auto cylinder = w.shrunk(body);
  for (const auto& piece : w.pieces) {
    if (excluded.excludes(piece.ref)) continue;
    // The bounding box bounds the distance from below: skip pieces that cannot be nearer.
    if (boxDistance(piece.lo, piece.hi, body.center) - body.radius >= c.obstacles) continue;
    const double d = w.distance(*cylinder, body.center, *piece.geometry, piece.where,
                                Impl::planarDistance(body, piece));
    consider(d, piece.ref, true);
  }
  for (const auto& o : w.objects) {
    const ObstacleRef ref{ObstacleKind::Object, o.id};
    if (excluded.excludes(ref)) continue;
    const double planar = (o.position - body.center).norm() - o.radius - body.radius;
    if (planar - 1e-3 >= c.overall) continue;  // FCL would not change the minimum
    consider(w.distance(*cylinder, body.center, *o.geometry, o.position, planar), ref, false);
  }
  return c;
}

RayHit World::castRay(const Vec2& origin, const Vec2& direction, double max_range,
                      const Exclusions& excluded) const {
  const Impl& w = *impl_;
  RayHit hit;
  hit.range = max_range;
  const auto consider = [&](std::optional<double> t, const ObstacleRef& ref) {
    if (t && *t <= hit.range) {
      hit.range = *t;
      hit.what = ref;
    }
  };
  const ObstacleRef wall{ObstacleKind::Wall, -1};
  if (!excluded.excludes(wall))
    consider(geometry::rayPolygonIntersection(origin, direction, w.boundary), wall);
  for (const auto& o : w.occluders) {
    if (excluded.excludes(o.ref)) continue;
    // Most polygons are nowhere near a given ray: their bounding disk rules them out for a few
    // operations instead of a test of every edge (the scan's 360 rays per step, issue 14). A
    // polygon skipped so could not have given a hit at or below hit.range: the same hits.
    if (!o.is_disk && !mayHitWithin(origin, direction, o.bound, hit.range)) continue;
    consider(o.is_disk ? geometry::rayDiskIntersection(origin, direction, o.disk)
                       : geometry::rayPolygonIntersection(origin, direction, o.polygon),
             o.ref);
  }
  for (const auto& o : w.objects) {
    const ObstacleRef ref{ObstacleKind::Object, o.id};
    if (excluded.excludes(ref)) continue;
    consider(geometry::rayDiskIntersection(origin, direction, Disk{o.position, o.radius}), ref);
  }
  return hit;
}

bool World::segmentFree(const Vec2& a, const Vec2& b, const Exclusions& excluded) const {
  const Impl& w = *impl_;
  const ObstacleRef wall{ObstacleKind::Wall, -1};
  if (!excluded.excludes(wall)) {
    if (!geometry::contains(w.boundary, a) || !geometry::contains(w.boundary, b)) return false;
    const std::size_t n = w.boundary.size();
    for (std::size_t i = 0; i < n; ++i)
      if (geometry::segmentsIntersect(a, b, w.boundary[i], w.boundary[(i + 1) % n])) return false;
  }
  for (const auto& o : w.occluders) {
    if (excluded.excludes(o.ref)) continue;
    if (o.is_disk ? geometry::distanceToSegment(a, b, o.disk.center) < o.disk.radius
                  : geometry::segmentPolygonDistance(a, b, o.polygon) <= 0.0)
      return false;
  }
  for (const auto& o : w.objects) {
    if (excluded.excludes({ObstacleKind::Object, o.id})) continue;
    if (geometry::distanceToSegment(a, b, o.position) < o.radius) return false;
  }
  return true;
}

const std::vector<int>& World::objectIds() const { return impl_->object_ids; }

bool World::hasObject(int id) const {
  return std::binary_search(impl_->object_ids.begin(), impl_->object_ids.end(), id);
}

double World::objectRadius(int id) const { return impl_->object(id).radius; }

const Vec2& World::objectPosition(int id) const { return impl_->object(id).position; }

void World::setObjectPosition(int id, const Vec2& position) { impl_->object(id).position = position; }

std::size_t World::recognizableCount() const { return impl_->recognizable.size(); }

const scenario::NamedPolygon& World::recognizable(std::size_t index) const {
  return impl_->recognizable.at(index);
}

double World::contactTolerance() const { return impl_->tolerance; }

std::size_t World::fclFallbacks() const { return impl_->fallbacks; }

}  // namespace rimp::sim

// The simulator's ground-truth world: workspace walls, known, recognizable and unknown obstacles,
// and the movable objects, with collision and clearance queries for disk bodies (FCL) and ray and
// line-of-sight queries for the sensors (exact planar geometry).
//
// Planar bodies are extruded to prisms of one common height (2.5-D): a disk becomes an
// fcl::Cylinderd, a convex polygon an fcl::Convexd prism, a non-convex polygon one prism per
// ear-clipping triangle. With equal z extents every FCL distance is the planar distance.
// The workspace walls (the outside of the boundary polygon) are checked exactly in the plane:
// thin boxes along the edges would poke into the workspace at reflex corners.
//
// Contact tolerance: FCL's GJK distances are accurate to about 1e-6 m and its EPA (penetration
// depth) is unreliable for touching shapes, so a moving body is checked with its radius shrunk by
// `contact_tolerance`. A body closer than that to an obstacle is in contact (clearance reported
// as zero or slightly negative), not in collision; penetrating deeper is a collision. This is what
// lets a robot that has just released an object (touching it exactly) turn away from it.
#pragma once

#include "rimp/geometry/polygon.hpp"
#include "rimp/scenario/scenario.hpp"

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace rimp::sim {

using geometry::Disk;
using geometry::Polygon;
using geometry::Vec2;

enum class ObstacleKind { Wall, Known, Recognizable, Unknown, Object };

/// Names one obstacle of the world.
struct ObstacleRef {
  ObstacleKind kind{ObstacleKind::Wall};
  /// Index into the scenario's list (workspace.known, truth.recognizable, truth.unknown_obstacles);
  /// the object id for kind Object; -1 for the walls.
  int index{-1};
  bool operator==(const ObstacleRef& other) const {
    return kind == other.kind && index == other.index;
  }
  bool operator!=(const ObstacleRef& other) const { return !(*this == other); }
};

/// What a query ignores: movable objects by id (the body itself, the carried object) and at most
/// one obstacle (a recognizable polygon checked for its own visibility).
struct Exclusions {
  std::vector<int> objects;
  std::optional<ObstacleRef> obstacle;
  bool excludes(const ObstacleRef& ref) const;
};

/// Clearance of a disk body: the smallest distance between its boundary and any obstacle
/// (walls, polygons, unknown obstacles, and the movable objects not excluded), and the same over
/// the static obstacles only (walls, known, recognizable, unknown).
struct BodyClearance {
  double overall{std::numeric_limits<double>::infinity()};
  std::optional<ObstacleRef> overall_with;
  double obstacles{std::numeric_limits<double>::infinity()};
  std::optional<ObstacleRef> obstacles_with;
};

/// First obstacle along a ray, if any within the maximum range.
struct RayHit {
  double range{0.0};                ///< distance to the hit, or the maximum range
  std::optional<ObstacleRef> what;  ///< empty when nothing was hit within range
};

class World {
 public:
  /// Builds the collision geometry. Throws std::invalid_argument with the offending obstacle's
  /// name when a polygon cannot be triangulated, an object has no true position (or a true
  /// position names an unknown object), or a radius is not positive.
  World(const scenario::ScenarioWithTruth& scenario, double contact_tolerance);
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// "wall", "known polygon 'L'", "recognizable polygon 'shelf'", "unknown obstacle 'rock'",
  /// "object 2".
  std::string describe(const ObstacleRef& ref) const;

  /// The first obstacle the disk penetrates deeper than the contact tolerance, if any. FCL
  /// narrow phase after a bounding-box filter; walls exactly.
  std::optional<ObstacleRef> collision(const Disk& body, const Exclusions& excluded) const;

  /// Clearance of the disk against everything not excluded (FCL distance; walls exactly).
  BodyClearance clearance(const Disk& body, const Exclusions& excluded) const;

  /// Exact ray cast from `origin` along the unit vector `direction` up to `max_range`, against
  /// walls, every obstacle and the movable objects not excluded.
  RayHit castRay(const Vec2& origin, const Vec2& direction, double max_range,
                 const Exclusions& excluded) const;

  /// True when the closed segment [a, b] stays inside the workspace and touches no obstacle and
  /// no movable object that is not excluded (line of sight).
  bool segmentFree(const Vec2& a, const Vec2& b, const Exclusions& excluded) const;

  const std::vector<int>& objectIds() const;  ///< ascending
  bool hasObject(int id) const;
  double objectRadius(int id) const;          ///< throws std::out_of_range for an unknown id
  const Vec2& objectPosition(int id) const;   ///< throws std::out_of_range for an unknown id
  void setObjectPosition(int id, const Vec2& position);

  std::size_t recognizableCount() const;
  const scenario::NamedPolygon& recognizable(std::size_t index) const;

  double contactTolerance() const;
  /// FCL calls that threw and were answered by the planar fallback instead (expected 0).
  std::size_t fclFallbacks() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rimp::sim

// What the executor knows of the obstacles (one place): the known and recognized polygons and the
// unknown obstacles' scan returns, stored on a grid of cells with the time each was first seen,
// carved where later rays pass beyond them, clustered into convex hulls; the clearance queries
// every behaviour asks (is a disk free here, is this point in something sensed since t) and the
// map the informative planner is sent.
#pragma once

#include "rimp/geometry/grid_search.hpp"
#include "rimp/plan/plan_request.hpp"
#include "rimp/reactive/belief_tracker.hpp"
#include "rimp/reactive/executor_params.hpp"
#include "rimp/reactive/local_free_space.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

namespace rimp::reactive {

class SensedMap {
 public:
  struct Cluster {
    std::vector<Vec2> points;
    Polygon hull;        ///< convex hull of the points (CCW)
    double newest{0.0};  ///< when its newest point was first seen
  };

  SensedMap(const scenario::Knowledge& knowledge, const ExecutorParams& params);

  /// The polygons identified so far (replaces the list).
  void setRecognized(const std::vector<scenario::NamedPolygon>& recognized);
  const std::vector<scenario::NamedPolygon>& recognized() const { return recognized_; }

  /// Carves and adds the returns of one scan taken at `pose`; returns whether the map changed.
  /// Returns explained by the boundary, a familiar polygon or an object's belief are not stored.
  /// Forgets the stored returns within `radius` of `centre` (an object grasped there: its
  /// surface is gone from there). Returns whether any was stored.
  bool forgetAround(const Vec2& centre, double radius);

  bool update(const geometry::Pose2& pose, const Scan& scan, double time,
              const std::vector<ObjectBeliefState>& beliefs);

  /// Stored points less those the beliefs explain as movable objects, clustered over
  /// neighbouring cells. Unknown obstacles are convex (paper §II), so the hull of one obstacle's
  /// returns lies inside it, up to the scan noise.
  std::vector<Cluster> clusters(const std::vector<ObjectBeliefState>& beliefs) const;

  /// The clearance every disk query of the map uses (one implementation): at p, the distance to
  /// the nearest of the workspace boundary, the familiar polygons, the sensed points the beliefs
  /// do not explain as movable objects, and the objects other than `ignore_object` and the held
  /// one (their disks); negative outside the workspace or inside a polygon. Built once for many
  /// queries (a search); it refers to the map and the beliefs, which must outlive it unchanged.
  class Clearance {
   public:
    double at(const Vec2& p) const;

   private:
    friend class SensedMap;
    const scenario::Knowledge* knowledge_{nullptr};
    const std::vector<scenario::NamedPolygon>* recognized_{nullptr};
    const std::vector<geometry::Disk>* known_bounds_{nullptr};       ///< enclosingDisk of each
    const std::vector<geometry::Disk>* recognized_bounds_{nullptr};  ///< ... polygon, in order
    std::shared_ptr<const std::vector<Vec2>> points_;  ///< sensed points not explained as objects
    std::vector<geometry::Disk> objects_;      ///< objects in the way
  };
  Clearance clearance(int ignore_object, const std::vector<ObjectBeliefState>& beliefs) const;

  /// A disk of `radius` at p lies inside the workspace and clear of every familiar polygon,
  /// sensed point and object other than `ignore_object` (and the held one): clearance >= radius.
  bool freeForDisk(const Vec2& p, double radius, int ignore_object, const std::vector<ObjectBeliefState>& beliefs) const;

  /// Condition (iii): a disk of `radius` at p touches a return sensed after `since`, or p lies
  /// inside the hull of a cluster with such a return; recognized polygons count as sensed.
  bool nearSensedSince(const Vec2& p, double radius, double since, const std::vector<ObjectBeliefState>& beliefs) const;

  /// The map as the planner should see it: familiar polygons, sensed clusters (hulls, or small
  /// disks where a hull would reach the robot at `robot`), and the objects other than
  /// `except_object` as disks at their means (shrunk to clear the robot).
  plan::PlanningMap planningMap(int except_object, const std::vector<ObjectBeliefState>& beliefs,
                                       const Vec2& robot) const;

  /// The scan every drive of the law sees (issue 10, problem 6): the sensor's rays as they are,
  /// and, where its field of view leaves part of the turn unseen, rays added at the same spacing
  /// whose ranges are cast against what is remembered there: the workspace boundary, the
  /// familiar polygons, the sensed unknown obstacles (each cluster's hull widened by
  /// sensed_point_radius, or its points as small disks where the hull would reach the robot
  /// disk) and every object but the held one as a disk at its mean. The law and its safety
  /// filter then know in every direction what the executor knows (the reverse drive moves into
  /// the sector a 180 deg sensor never sees); a full-turn scan is returned unchanged. Remembered
  /// ranges are within range_max like real ones; nothing remembered reads as free (range_max).
  Scan completeScan(const geometry::Pose2& pose, const Scan& scan,
                    const std::vector<ObjectBeliefState>& beliefs) const;

  /// Breadth-first search on the corridor grid over the centres free for a disk of `radius`
  /// (see freeForDisk); with a goal it stops there.
  geometry::GridSearchResult search(const Vec2& from, double radius, int ignore_object,
                                    const std::vector<ObjectBeliefState>& beliefs,
                                    const std::optional<Vec2>& goal = std::nullopt) const;

  /// The guide's path (issue 10): the cheapest 8-connected path on the corridor grid for a disk of
  /// `radius` (cells of clearance below it are lethal), each cell costing `inflation` of its
  /// clearance beyond `radius` per metre, so the path keeps to the middle of doorways and gaps
  /// rather than hugging their jambs. `blocked` (optional) excludes further cells.
  geometry::GridSearchResult cheapestPath(const Vec2& from, const Vec2& goal, double radius, int ignore_object,
                                          const std::vector<ObjectBeliefState>& beliefs,
                                          const geometry::InflationCost& inflation,
                                          const std::function<bool(const Vec2&)>& blocked = nullptr) const;

  std::size_t size() const { return sensed_.size(); }

 private:
  /// clusters() of the stored points within `radius` of `centre` only.
  std::vector<Cluster> clustersWithin(const std::vector<ObjectBeliefState>& beliefs, const Vec2& centre,
                                      double radius) const;
  const scenario::Knowledge& knowledge_;
  const ExecutorParams& params_;
  std::vector<scenario::NamedPolygon> recognized_;
  // A disk enclosing each familiar polygon (known, recognized): the distance queries skip a
  // polygon that lies farther than what they have found already (issue 14), same results.
  std::vector<geometry::Disk> known_bounds_, recognized_bounds_;
  // The points clearance() keeps (those the beliefs do not explain), for the map revision and
  // the beliefs (mean, radius, held) they were filtered with: a step asks for them many times
  // (the guide's line of sight, searches, disk checks) with both unchanged, and filtering
  // walks every stored point against every belief (issue 14). Const queries share it, so a
  // SensedMap is not for concurrent use (nothing uses it so).
  struct BeliefKey {
    Vec2 mean;
    double radius;
    bool held;
    bool operator==(const BeliefKey& o) const { return mean == o.mean && radius == o.radius && held == o.held; }
  };
  struct PointsCache {
    std::uint64_t revision{0};
    std::vector<BeliefKey> beliefs;
    std::shared_ptr<const std::vector<Vec2>> points;
  };
  mutable std::optional<PointsCache> points_cache_;
  std::uint64_t revision_{0};  ///< counts the changes of sensed_
  // Sensed unknown-obstacle points on a grid: cell -> (point, time first seen).
  std::map<std::pair<long, long>, std::pair<Vec2, double>> sensed_;
};

}  // namespace rimp::reactive

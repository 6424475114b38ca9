// Planar geometry shared by every rimp library: polygons, segments, disks.
// Plain Eigen types only; no DDS, no FCL (collision queries with FCL live next to the
// code that needs them, e.g. the simulator's world and the planner's validity checker).
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace rimp::geometry {

using Vec2 = Eigen::Vector2d;

/// A simple polygon given by its vertices, counter-clockwise, not closed (first != last).
using Polygon = std::vector<Vec2>;

/// A disk (movable objects, the robot's body, unknown round obstacles).
struct Disk {
  Vec2 center{0.0, 0.0};
  double radius{0.0};
};

/// A rigid placement in the plane: position and heading psi (radians, CCW from +x).
struct Pose2 {
  Vec2 position{0.0, 0.0};
  double psi{0.0};
};

/// Signed area (shoelace): positive for counter-clockwise vertex order.
double signedArea(const Polygon& polygon);

/// Returns the polygon with counter-clockwise vertex order.
Polygon counterClockwise(Polygon polygon);

/// Vertex centroid is not the area centroid; this is the area centroid.
Vec2 centroid(const Polygon& polygon);

/// True when no two non-adjacent edges touch and adjacent edges meet only at their shared
/// vertex; polygons with fewer than 3 vertices or (near) zero area are not simple.
bool isSimple(const Polygon& polygon);

/// Strictly convex: every vertex turns the same way with a non-zero turn (no collinear
/// vertices), and the polygon is simple. The paper's unknown obstacles must be strongly
/// convex; a strictly convex polygon is the polygonal stand-in used in scenarios.
bool isStrictlyConvex(const Polygon& polygon);

/// Convex hull (Andrew's monotone chain): counter-clockwise, without collinear points.
Polygon convexHull(std::vector<Vec2> points);

/// The pockets of a simple polygon: the regions of its convex hull outside it, one per hull
/// edge that is not a polygon edge, each counter-clockwise (empty for a convex polygon).
/// A workspace whose walls bend it inwards is its hull with the pockets as obstacles.
std::vector<Polygon> hullPockets(const Polygon& polygon);

/// Point-in-polygon (even-odd); points on the boundary count as inside.
bool contains(const Polygon& polygon, const Vec2& point);

/// Euclidean distance from a point to the polygon's boundary (0 on the boundary).
double distanceToBoundary(const Polygon& polygon, const Vec2& point);

/// Signed distance: negative inside, positive outside.
double signedDistance(const Polygon& polygon, const Vec2& point);

/// Closest point to p on the segment [a, b].
Vec2 closestPointOnSegment(const Vec2& a, const Vec2& b, const Vec2& p);

/// Distance from p to the segment [a, b].
double distanceToSegment(const Vec2& a, const Vec2& b, const Vec2& p);

/// Closed segments [a, b] and [c, d] share at least one point.
bool segmentsIntersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d);

/// Minimum distance between segments [a, b] and [c, d] (0 when they intersect).
double segmentDistance(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d);

/// Minimum distance from the segment [a, b] to the polygon's region (0 when it enters or
/// touches the polygon).
double segmentPolygonDistance(const Vec2& a, const Vec2& b, const Polygon& polygon);

/// Distance along the ray origin + t * direction (direction need not be unit; t is in units of
/// |direction|) to the first boundary crossing of the polygon, if any, for t >= 0.
std::optional<double> rayPolygonIntersection(const Vec2& origin, const Vec2& direction,
                                             const Polygon& polygon);

/// Same for a disk.
std::optional<double> rayDiskIntersection(const Vec2& origin, const Vec2& direction,
                                          const Disk& disk);

/// Sutherland–Hodgman clip of a polygon by the half-plane {q : (q - a)·n >= 0}. For a subject
/// that is convex, or star-shaped about a point inside the half-plane, the output is exactly the
/// intersection (it stays star-shaped, so no degenerate bridges appear).
Polygon clipHalfPlane(const Polygon& polygon, const Vec2& a, const Vec2& n);

/// When removeCollinearVertices drops a vertex b between a and c.
struct CollinearTolerance {
  double repeat{0.0};          ///< |b - a| <= repeat: a repeated vertex [m]
  double relative_turn{0.0};   ///< |cross(b - a, c - b)| <= relative_turn * max(|b - a|, |c - b|) ...
  double absolute_turn{0.0};   ///< ... or <= absolute_turn [m^2]: the boundary goes on straight
  bool keep_spikes{false};     ///< keep a collinear vertex where the boundary turns back
};

/// Drops repeated and collinear vertices, one at a time, until none is left (or fewer than 3).
Polygon removeCollinearVertices(Polygon polygon, const CollinearTolerance& tolerance);

/// Axis-aligned bounding box {min, max}.
std::pair<Vec2, Vec2> boundingBox(const Polygon& polygon);

/// A disk holding the polygon (centred on its bounding box, out to the farthest vertex), widened
/// by far more than rounding: a point at distance d from its centre is at least d - radius from
/// the polygon, safely, so a nearest-obstacle or ray query can skip the polygon on that bound
/// and still get exactly the result of testing it.
Disk enclosingDisk(const Polygon& polygon);

/// Wraps an angle to (-pi, pi].
double wrapAngle(double angle);

/// "(x, y)" with 3 decimals, for messages.
std::string toString(const Vec2& point);

}  // namespace rimp::geometry

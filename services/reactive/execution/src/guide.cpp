#include "rimp/reactive/guide.hpp"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <optional>

namespace rimp::reactive {

GuideAnswer NoGuide::next(const GuideRequest& q) {
  GuideAnswer a;
  a.target = q.goal;
  a.remaining = (q.body - q.goal).norm();
  a.new_leg = !started_;
  a.refreshed = started_ && (goal_ - q.goal).norm() > 1e-9;
  started_ = true;
  goal_ = q.goal;
  return a;
}

namespace {

/// Length of the way from `from` to path[first], then along the path to its end.
double pathLength(const std::vector<Vec2>& path, const Vec2& from, std::size_t first = 0) {
  if (first >= path.size()) return 0.0;
  double length = (path[first] - from).norm();
  for (std::size_t k = first; k + 1 < path.size(); ++k) length += (path[k + 1] - path[k]).norm();
  return length;
}

}  // namespace

std::size_t GridGuide::nearest(const Vec2& body) const {
  std::size_t nearest = 0;
  for (std::size_t k = 0; k < path_.size(); ++k)
    if ((path_[k] - body).norm() < (path_[nearest] - body).norm()) nearest = k;
  return nearest;
}

bool GridGuide::stillClear(const GuideRequest& q, double radius) const {
  for (std::size_t k = nearest(q.body); k + 1 < path_.size(); ++k)
    if (!reach_(path_[k], path_[k + 1], radius, q.ignore_object)) return false;
  return true;
}

GuideAnswer GridGuide::next(const GuideRequest& q) {
  GuideAnswer a;
  a.new_leg = path_.empty();
  const bool same_goal = !path_.empty() && (path_.back() - q.goal).norm() <= 1e-9;
  if (same_goal && q.now - path_time_ > params_.refresh && reach_ && path_radius_ > 0.0) {
    if (stillClear(q, path_radius_)) {
      // A route still clear of everything sensed is kept (hysteresis): with the clearance cost
      // two routes round an obstacle can cost nearly the same, and replacing one by the other at
      // every refresh rebased the progress measure each time, so the body went back and forth
      // without ever stalling (replan_waypoint.yaml).
      path_time_ = q.now;
    } else if (q.narrow_radius > 0.0 && q.narrow_radius < path_radius_ && stillClear(q, q.narrow_radius)) {
      // No longer room to turn somewhere ahead (an obstacle sensed beside the route), but the
      // body still passes lengthwise. The route with room to turn found from here instead can be
      // a long detour; from a point of that one the short way, seen without the new obstacle's
      // far side, had room again, and the carried pair went back and forth between the two for
      // the whole time limit (issue 10, the bar's clutter 8). So the route is kept, lengthwise,
      // unless the wide one is no longer than params.detour_factor times its remaining length.
      bool found = false;
      auto wide = search_(q.body, q.goal, q.radius, q.ignore_object, found);
      const double remaining = pathLength(path_, q.body, nearest(q.body));
      const double detour = found ? pathLength(wide, q.body) : 0.0;
      if (found && detour <= params_.detour_factor * remaining) {
        path_ = std::move(wide);
        path_radius_ = q.radius;
        path_.back() = q.goal;
        a.refreshed = true;
      } else {
        spdlog::info("reactive: the route to {} has no room to turn ahead any more; kept lengthwise (clearance "
                     "{:.2f} m, {:.1f} m to go){}",
                     geometry::toString(q.goal), q.narrow_radius, remaining,
                     found ? fmt::format(" rather than a {:.1f} m detour with room to turn", detour)
                           : std::string(" (none with room to turn)"));
        path_radius_ = q.narrow_radius;
      }
      path_time_ = q.now;
    }
  }
  if (path_.empty() || q.now - path_time_ > params_.refresh || !same_goal) {
    a.refreshed = true;
    // First a path wide enough to turn the body in place anywhere on it; failing that (a gap
    // the body passes only lengthwise) one for `narrow_radius`; failing that, straight on.
    bool found = false;
    path_radius_ = q.radius;
    path_ = search_(q.body, q.goal, q.radius, q.ignore_object, found);
    if (!found && q.narrow_radius > 0.0) {
      path_radius_ = q.narrow_radius;
      path_ = search_(q.body, q.goal, q.narrow_radius, q.ignore_object, found);
    }
    // Straight on: the goal alone, so progress is the straight distance from wherever the body is.
    if (!found) {
      path_ = {q.goal};
      path_radius_ = 0.0;
    }
    path_.back() = q.goal;
    path_time_ = q.now;
    spdlog::debug("reactive: path from {} to {}: {} cells", geometry::toString(q.body), geometry::toString(q.goal),
                  path_.size());
  }
  const std::size_t nearest = this->nearest(q.body);
  a.remaining = pathLength(path_, q.body, nearest);
  // The look-ahead point must lie outside the familiar polygons as the law dilates them (for
  // its body radius): a grid cell centre that clears the polygon by the grid's disk can still
  // be inside the law's dilated, simplified polygon near a corner, and the law stops dead on
  // such a target. So the farthest usable path point within the look-ahead is taken.
  auto usable = [&](const Vec2& p) { return !usable_ || usable_(p, q.law_radius); };
  if (reach_ && path_radius_ > 0.0) {
    // Line of sight (issue 10): the greedy law heads straight for its target, so a target past a
    // doorway seen at an angle sends the pair's front end into the jamb it cuts towards (the
    // capsule's ends stick out of the law's disk). The farthest path point within the look-ahead
    // that the body reaches straight with the path's own clearance is taken; where none is (the
    // body off its path, pressed against something), the next path point leads it back.
    std::size_t last = path_.size() - 1;  // the first point at or past the look-ahead, else the goal
    double along = 0.0;
    for (std::size_t k = nearest; k + 1 < path_.size(); ++k) {
      along += (path_[k + 1] - path_[k]).norm();
      if (along >= params_.lookahead) {
        last = k + 1;
        break;
      }
    }
    // The straight way needs the body's own clearance at least: a narrow path's lethal
    // clearance lies below the law's radius (half a cell less, so that no gap is lost to where
    // the grid falls), and a chord with that clearance passes a pillar beside a doorway closer
    // than the body fits; the law pressed the robot against it there and stayed (issue 10).
    const double sight = std::max(path_radius_, q.law_radius);
    const std::size_t next = std::min(nearest + 1, path_.size() - 1);
    std::optional<std::size_t> seen, near_usable;
    for (std::size_t k = last; k > next; --k) {
      if (!usable(path_[k])) continue;
      near_usable = k;
      if (!seen && reach_(q.body, path_[k], sight, q.ignore_object)) seen = k;
    }
    // None in sight: the next path point, or the nearest usable one after it (never a target
    // inside the law's dilated polygons where a usable one exists: the law stops dead on it).
    a.target = path_[seen ? *seen : (usable(path_[next]) || !near_usable ? next : *near_usable)];
    return a;
  }
  double along = 0.0;
  std::optional<Vec2> pick;
  a.target = q.goal;
  for (std::size_t k = nearest; k + 1 < path_.size(); ++k) {
    along += (path_[k + 1] - path_[k]).norm();
    if (along >= params_.lookahead) {
      a.target = (usable(path_[k + 1]) || !pick) ? path_[k + 1] : *pick;
      return a;
    }
    if (usable(path_[k + 1])) pick = path_[k + 1];
  }
  return a;
}

}  // namespace rimp::reactive

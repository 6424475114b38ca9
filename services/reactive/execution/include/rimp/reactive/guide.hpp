// The global guide (Nav2's global planner slot): where the reactive law is sent on the way to a
// goal. `grid` (a reconstruction, not the paper's): a grid path (cheapest under a clearance cost) for a disk wide
// enough to turn the body, whose look-ahead point is the law's target, so that the greedy law is
// led around dead ends it cannot leave alone. `none`: the goal itself, the paper's controller
// alone (rimp-reactive --guide none).
#pragma once

#include "rimp/geometry/polygon.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace rimp::reactive {

using geometry::Vec2;

struct GuideRequest {
  Vec2 body;                  ///< the point the law moves (robot centre, or x_c carrying)
  Vec2 goal;
  double radius{0.0};         ///< disk the path must fit (room to turn)
  double narrow_radius{0.0};  ///< ... failing that, this one (0: none); failing that, straight on
  double law_radius{0.0};     ///< the law's body radius (its dilated familiar polygons)
  int ignore_object{0};       ///< the object the body is about to grasp or carries
  double now{0.0};
};

struct GuideAnswer {
  Vec2 target;             ///< the law's target this step
  double remaining{0.0};   ///< distance still to go along the guide (the progress measure)
  bool new_leg{false};     ///< first answer since reset(): the progress clock restarts
  bool refreshed{false};   ///< the guide changed its route: progress is measured anew
};

class GlobalGuide {
 public:
  virtual ~GlobalGuide() = default;
  virtual const char* name() const = 0;
  virtual GuideAnswer next(const GuideRequest& request) = 0;
  /// The next request starts a new leg (from wherever the body then is).
  virtual void reset() = 0;
  /// The route being followed (body to goal), empty for none.
  virtual const std::vector<Vec2>& route() const = 0;
};

/// The goal itself; remaining is the straight distance.
class NoGuide final : public GlobalGuide {
 public:
  const char* name() const override { return "none"; }
  GuideAnswer next(const GuideRequest& request) override;
  void reset() override { started_ = false; }
  const std::vector<Vec2>& route() const override { return empty_; }

 private:
  bool started_{false};
  Vec2 goal_{0.0, 0.0};
  std::vector<Vec2> empty_;
};

struct GridGuideParams {
  double lookahead{1.0};  ///< [m]
  double refresh{5.0};    ///< [s]
  /// A route that lost its room to turn ahead but still passes lengthwise is kept unless the
  /// route with room to turn from here is no longer than this times its remaining length.
  double detour_factor{1.5};
};

class GridGuide final : public GlobalGuide {
 public:
  /// A path of cell centres from `from` to `goal` for a disk of `radius` (found = false: none).
  using PathSearch = std::function<std::vector<Vec2>(const Vec2& from, const Vec2& goal, double radius,
                                                     int ignore_object, bool& found)>;
  /// Whether a point is usable as the law's target for a body of law_radius (outside the law's
  /// dilated familiar polygons).
  using Usable = std::function<bool(const Vec2& p, double law_radius)>;
  /// Whether a disk moving along the segment [from, to] keeps the clearance `radius` (or, where
  /// it starts closer to something, no less than it has at `from`) to every obstacle but
  /// `ignore_object`.
  using Reach = std::function<bool(const Vec2& from, const Vec2& to, double radius, int ignore_object)>;

  /// reach (optional): the look-ahead point is the farthest path point within the look-ahead
  /// that the body reaches in a straight line with the path's own clearance (line of sight);
  /// without it, the point the look-ahead distance along the path falls on.
  GridGuide(PathSearch search, Usable usable, GridGuideParams params, Reach reach = nullptr)
      : search_(std::move(search)), usable_(std::move(usable)), reach_(std::move(reach)), params_(params) {}
  const char* name() const override { return "grid"; }
  GuideAnswer next(const GuideRequest& request) override;
  void reset() override { path_.clear(); }
  const std::vector<Vec2>& route() const override { return path_; }

 private:
  /// The route from the point nearest the body on is still clear for a disk of `radius`
  /// (reach_ along each step).
  bool stillClear(const GuideRequest& q, double radius) const;
  /// The path point nearest the body.
  std::size_t nearest(const Vec2& body) const;
  PathSearch search_;
  Usable usable_;
  Reach reach_;
  GridGuideParams params_;
  std::vector<Vec2> path_;
  double path_radius_{0.0};  ///< the disk the path was found for (0: the straight-on fallback)
  double path_time_{-1e9};
};

}  // namespace rimp::reactive

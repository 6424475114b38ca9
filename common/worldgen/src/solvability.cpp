// Solvability on a grid: the robot disk and the carried pair in free space (the truth's
// obstacles and objects), step after step.
//
// Robot: grid points whose clearance to every static obstacle is at least r + kRobotMargin and
// whose distance to every present object is at least r + rho + kRobotMargin; 4-connected, so a
// straight move between neighbours stays within h/2 of a checked point (h/2 <= kRobotMargin).
// Carried pair: the state (grid point g, heading k of kHeadings) holds the robot at g and the
// object at g + (r + rho) u_k, as the simulator holds it (simulator.hpp, Gripper). Moves: a grid
// neighbour at the same heading, or the next heading at the same point. A unicycle that turns in
// place can follow any path of this graph up to the margins (it is small-time locally
// controllable), so a path here is a certificate, not a guess; the margins make the checked
// free space closed under the in-between poses.
#include "rimp/worldgen/generate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <sstream>

namespace rimp::worldgen {
namespace {

using geometry::Vec2;
constexpr double kPi = 3.14159265358979323846;
constexpr int kHeadings = 64;          // (r + rho) 2 pi / 64 < 0.05 m between headings at r + rho = 0.5 m
constexpr double kRobotMargin = 0.02;  // [m] >= h/2 at the default grid
constexpr double kObjectMargin = 0.01; // [m] on top of the conservative lookup (- h/sqrt 2)
constexpr double kGraspStandoff = 0.05;  // [m] grasp pose this far beyond contact (< grasp_tolerance)
constexpr double kReleaseTolerance = 0.1;  // [m] object centre this close to the release target

struct Body {
  Vec2 c;
  double radius;
};

class ClearanceField {
 public:
  ClearanceField(const scenario::ScenarioWithTruth& s, double h) : h_(h) {
    const auto& k = s.knowledge;
    outline_ = k.workspace.outline.empty() ? k.workspace.boundary : k.workspace.outline;
    const auto [lo, hi] = geometry::boundingBox(outline_);
    origin_ = lo;
    nx_ = static_cast<int>(std::ceil((hi.x() - lo.x()) / h)) + 1;
    ny_ = static_cast<int>(std::ceil((hi.y() - lo.y()) / h)) + 1;
    for (const auto& p : k.workspace.known) polygons_.push_back(p.vertices);
    for (const auto& u : s.truth.unknown_obstacles) {
      if (u.is_disk) {
        disks_.push_back({u.disk.center, u.disk.radius});
      } else {
        polygons_.push_back(u.polygon);
      }
    }
    for (const auto& p : s.truth.recognizable) polygons_.push_back(p.vertices);
    value_.resize(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_));
    for (int j = 0; j < ny_; ++j)
      for (int i = 0; i < nx_; ++i) value_[index(i, j)] = static_cast<float>(exact(point(i, j)));
  }

  double exact(const Vec2& p) const {
    double d = geometry::contains(outline_, p) ? geometry::distanceToBoundary(outline_, p)
                                               : -geometry::distanceToBoundary(outline_, p);
    for (const auto& poly : polygons_) d = std::min(d, geometry::signedDistance(poly, p));
    for (const auto& disk : disks_) d = std::min(d, (p - disk.c).norm() - disk.radius);
    return d;
  }
  /// Clearance at a grid point.
  double at(int i, int j) const { return value_[index(i, j)]; }
  Vec2 point(int i, int j) const { return origin_ + Vec2(i * h_, j * h_); }
  std::size_t index(int i, int j) const { return static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i); }
  std::pair<int, int> nearest(const Vec2& p) const {
    return {std::clamp(static_cast<int>(std::lround((p.x() - origin_.x()) / h_)), 0, nx_ - 1),
            std::clamp(static_cast<int>(std::lround((p.y() - origin_.y()) / h_)), 0, ny_ - 1)};
  }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double h() const { return h_; }

 private:
  double h_;
  Vec2 origin_;
  int nx_{0}, ny_{0};
  geometry::Polygon outline_;
  std::vector<geometry::Polygon> polygons_;
  std::vector<Body> disks_;
  std::vector<float> value_;
};

bool clearOf(const Vec2& p, double radius, const std::vector<Body>& others) {
  for (const auto& o : others)
    if ((p - o.c).norm() < radius + o.radius) return false;
  return true;
}

constexpr std::int32_t kUnreached = -1;

}  // namespace

Solvability checkSolvable(const scenario::ScenarioWithTruth& s, const std::vector<Step>& steps, bool movable_obstacles,
                          double grid) {
  Solvability out;
  const auto& k = s.knowledge;
  const double r = k.robot.radius;
  const ClearanceField field(s, grid);
  const int nx = field.nx(), ny = field.ny();
  const std::size_t cells = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  std::vector<std::pair<int, Vec2>> positions = s.truth.object_positions;
  auto radiusOf = [&](int id) {
    const auto* o = k.object(id);
    return o ? o->radius : 0.0;
  };
  auto positionOf = [&](int id) -> Vec2& {
    for (auto& [i, p] : positions)
      if (i == id) return p;
    throw GenerateError("checkSolvable: no object " + std::to_string(id), true);
  };
  Vec2 robot = k.robot.initial_pose.position;
  const int dirs[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};

  for (std::size_t si = 0; si < steps.size(); ++si) {
    const Step& step = steps[si];
    const auto* region = k.region(step.region);
    if (region == nullptr || k.object(step.object) == nullptr) {
      out.why = "step " + std::to_string(si + 1) + " names an unknown object or region";
      return out;
    }
    const double rho = radiusOf(step.object);
    const Vec2 object = positionOf(step.object);
    std::vector<Body> others;  // obstacles for the pair: every other present object
    std::vector<Body> lying;   // obstacles for the robot alone: all objects, the target included
    for (const auto& [id, p] : positions) {
      if (id != step.object && movable_obstacles) others.push_back({p, radiusOf(id)});
      if (id == step.object || movable_obstacles) lying.push_back({p, radiusOf(id)});
    }

    // 1. The robot disk from where it stands.
    auto robotFree = [&](int i, int j) {
      return field.at(i, j) >= r + kRobotMargin && clearOf(field.point(i, j), r + kRobotMargin, lying);
    };
    std::vector<std::int32_t> depth(cells, kUnreached);
    {
      // The nearest free grid point to the robot (the robot itself is free; the grid may not be).
      auto [si0, sj0] = field.nearest(robot);
      int best_i = -1, best_j = -1;
      double best = std::numeric_limits<double>::infinity();
      for (int dj = -3; dj <= 3; ++dj)
        for (int di = -3; di <= 3; ++di) {
          const int i = si0 + di, j = sj0 + dj;
          if (i < 0 || j < 0 || i >= nx || j >= ny || !robotFree(i, j)) continue;
          const double d = (field.point(i, j) - robot).norm();
          if (d < best) best = d, best_i = i, best_j = j;
        }
      if (best_i < 0) {
        out.why = "step " + std::to_string(si + 1) + ": no free grid point next to the robot at " + geometry::toString(robot);
        return out;
      }
      std::deque<std::pair<int, int>> queue{{best_i, best_j}};
      depth[field.index(best_i, best_j)] = 0;
      while (!queue.empty()) {
        auto [i, j] = queue.front();
        queue.pop_front();
        for (const auto& d : dirs) {
          const int a = i + d[0], b = j + d[1];
          if (a < 0 || b < 0 || a >= nx || b >= ny || depth[field.index(a, b)] != kUnreached || !robotFree(a, b)) continue;
          depth[field.index(a, b)] = depth[field.index(i, j)] + 1;
          queue.emplace_back(a, b);
        }
      }
    }

    // 2. The carried pair, from every reachable grasp pose. The pair's obstacles in one field:
    // the static clearance and the other objects' disks (still 1-Lipschitz, so the
    // conservative lookup holds); the object's grid offset per heading is fixed.
    const double arm = r + rho;
    std::vector<Vec2> u(kHeadings);
    std::vector<int> di(kHeadings), dj(kHeadings);
    for (int h = 0; h < kHeadings; ++h) {
      u[h] = Vec2(std::cos(2 * kPi * h / kHeadings), std::sin(2 * kPi * h / kHeadings));
      di[h] = static_cast<int>(std::lround(arm * u[h].x() / grid));
      dj[h] = static_cast<int>(std::lround(arm * u[h].y() / grid));
    }
    std::vector<float> pair_field(cells);
    std::vector<std::uint8_t> robot_ok(cells);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const Vec2 g = field.point(i, j);
        double d = field.at(i, j);
        for (const auto& o : others) d = std::min(d, (g - o.c).norm() - o.radius);
        pair_field[field.index(i, j)] = static_cast<float>(d);
        robot_ok[field.index(i, j)] = d >= r + kRobotMargin;
      }
    const double slack = grid * 0.70711;  // the grid point nearest q is within h/sqrt 2 of it
    auto pairFree = [&](int i, int j, int h) {
      if (!robot_ok[field.index(i, j)]) return false;
      const int a = i + di[h], b = j + dj[h];
      if (a < 0 || b < 0 || a >= nx || b >= ny) return false;
      return pair_field[field.index(a, b)] - slack >= rho + kObjectMargin;
    };
    const std::size_t states = cells * kHeadings;
    std::vector<std::int32_t> pdepth(states, kUnreached);
    std::deque<std::size_t> queue;
    double approach = std::numeric_limits<double>::infinity();
    for (int h = 0; h < kHeadings; ++h) {
      const Vec2 p = object - (arm + kGraspStandoff) * u[h];
      const auto [i, j] = field.nearest(p);
      if ((field.point(i, j) - p).norm() > grid || depth[field.index(i, j)] == kUnreached) continue;
      // Holding the object where it lies: the pair with the object at its true position.
      const Vec2 q = field.point(i, j) + arm * u[h];
      if ((q - object).norm() > kGraspStandoff + grid) continue;
      if (!pairFree(i, j, h)) continue;
      const std::size_t st = field.index(i, j) * kHeadings + static_cast<std::size_t>(h);
      if (pdepth[st] != kUnreached) continue;
      pdepth[st] = 0;
      queue.push_back(st);
      approach = std::min(approach, depth[field.index(i, j)] * grid);
    }
    if (queue.empty()) {
      std::ostringstream why;
      why << "step " << si + 1 << ": the robot reaches no grasp pose of object " << step.object << " at "
          << geometry::toString(object);
      out.why = why.str();
      return out;
    }
    const Vec2 target = region->centroid();
    std::size_t reached = states;
    while (!queue.empty() && reached == states) {
      const std::size_t st = queue.front();
      queue.pop_front();
      const std::size_t cell = st / kHeadings;
      const int h = static_cast<int>(st % kHeadings);
      const int i = static_cast<int>(cell % static_cast<std::size_t>(nx)), j = static_cast<int>(cell / static_cast<std::size_t>(nx));
      auto visit = [&](int a, int b, int hh) {
        const std::size_t next = field.index(a, b) * kHeadings + static_cast<std::size_t>(hh);
        if (pdepth[next] != kUnreached || !pairFree(a, b, hh)) return;
        pdepth[next] = pdepth[st] + 1;
        if ((field.point(a, b) + arm * u[hh] - target).norm() <= kReleaseTolerance) reached = next;
        queue.push_back(next);
      };
      for (const auto& d : dirs) {
        const int a = i + d[0], b = j + d[1];
        if (a >= 0 && b >= 0 && a < nx && b < ny) visit(a, b, h);
      }
      visit(i, j, (h + 1) % kHeadings);
      visit(i, j, (h + kHeadings - 1) % kHeadings);
    }
    if (reached == states) {
      out.why = "step " + std::to_string(si + 1) + ": object " + std::to_string(step.object) +
                " cannot be carried to the release target " + geometry::toString(target) + " of " + step.region;
      return out;
    }
    out.approach_lengths.push_back(approach);
    out.carry_lengths.push_back(pdepth[reached] * grid);
    const std::size_t cell = reached / kHeadings;
    robot = field.point(static_cast<int>(cell % static_cast<std::size_t>(nx)), static_cast<int>(cell / static_cast<std::size_t>(nx)));
    positionOf(step.object) = robot + arm * u[reached % kHeadings];
  }
  out.ok = true;
  return out;
}

}  // namespace rimp::worldgen

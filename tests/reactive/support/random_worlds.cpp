#include "random_worlds.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rimp::reactive::testing {
namespace {
constexpr double kPi = 3.14159265358979323846;

double clearanceTo(const RandomWorld& w, const Vec2& p) {
  double c = geometry::distanceToBoundary(w.workspace, p);
  for (const Polygon& q : w.familiar) c = std::min(c, geometry::signedDistance(q, p));
  for (const Disk& d : w.unknown) c = std::min(c, (p - d.center).norm() - d.radius);
  return c;
}
}  // namespace

Polygon randomStarPolygon(std::mt19937_64& rng, const Vec2& center, double r_min, double r_max,
                          int n) {
  std::uniform_real_distribution<double> jitter(-0.3, 0.3), rad(r_min, r_max);
  const double phase = std::uniform_real_distribution<double>(0.0, 2.0 * kPi)(rng);
  Polygon p;
  for (int i = 0; i < n; ++i) {
    const double a = phase + 2.0 * kPi * (i + jitter(rng)) / n;
    const double r = rad(rng);
    p.push_back(center + r * Vec2(std::cos(a), std::sin(a)));
  }
  return geometry::counterClockwise(p);
}

RandomWorld randomFamiliarWorld(std::mt19937_64& rng, int familiar_count, double size,
                                int wall_count) {
  RandomWorld w;
  w.size = size;
  w.workspace = {Vec2(0, 0), Vec2(size, 0), Vec2(size, size), Vec2(0, size)};
  std::uniform_int_distribution<int> nv(5, 9);
  std::uniform_real_distribution<double> outer(0.8, 1.4);
  std::vector<std::pair<Vec2, double>> placed;
  int attempts = 0;
  while (static_cast<int>(w.familiar.size()) < familiar_count) {
    if (++attempts > 20000) throw std::runtime_error("randomFamiliarWorld: cannot place polygons");
    const double R = outer(rng);
    const double margin = R + w.radius + 0.8;
    std::uniform_real_distribution<double> uc(margin, size - margin);
    Vec2 c(uc(rng), uc(rng));
    const bool on_wall = static_cast<int>(w.familiar.size()) < wall_count;
    if (on_wall) {
      // Centred on one of the four walls, away from the corners.
      const int side = std::uniform_int_distribution<int>(0, 3)(rng);
      const double s = std::uniform_real_distribution<double>(2.5, size - 2.5)(rng);
      const Vec2 onwall[4] = {Vec2(s, 0), Vec2(size, s), Vec2(s, size), Vec2(0, s)};
      c = onwall[side];
    }
    bool ok = true;
    for (const auto& [pc, pr] : placed) ok = ok && (c - pc).norm() > R + pr + 2 * w.radius + 0.8;
    if (!ok) continue;
    placed.emplace_back(c, R);
    w.familiar.push_back(randomStarPolygon(rng, c, 0.4 * R, R, nv(rng)));
  }
  return w;
}

void addUnknownDisksStartAndGoal(std::mt19937_64& rng, RandomWorld& w, int unknown_count) {
  std::uniform_real_distribution<double> u(0.0, w.size), rad(0.2, 0.5);
  int attempts = 0;
  while (static_cast<int>(w.unknown.size()) < unknown_count) {
    if (++attempts > 20000) throw std::runtime_error("addUnknownDisksStartAndGoal: cannot place disks");
    const Disk d{Vec2(u(rng), u(rng)), rad(rng)};
    // Keep unknown disks clear of familiar collars (h is the identity near them) and of each
    // other by more than a body diameter, so the convex-obstacle assumptions hold.
    if (clearanceTo(w, d.center) > d.radius + w.radius + 1.1) w.unknown.push_back(d);
  }
  auto freePoint = [&]() {
    for (int k = 0; k < 20000; ++k) {
      const Vec2 p(u(rng), u(rng));
      if (clearanceTo(w, p) > w.radius + 0.4) return p;
    }
    throw std::runtime_error("addUnknownDisksStartAndGoal: no free point");
  };
  do {
    w.start.position = freePoint();
    w.goal = freePoint();
  } while ((w.start.position - w.goal).norm() < 0.5 * w.size);
  w.start.psi = std::uniform_real_distribution<double>(-kPi, kPi)(rng);
}

}  // namespace rimp::reactive::testing

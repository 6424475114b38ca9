// The world generator: families of random scenarios (generate.hpp).
//
// Every world is built by rejection sampling: walls first, then the start, the regions, the
// objects, the obstacles that hide objects, the other obstacles; each new item must keep its
// drawn gap to everything placed before (and to the boundary). Gaps are drawn per item from
// [g_min, g_min + spread]: g_min = 2r + 0.3 m normally, 2r + 0.08 m in hard mode, so the robot
// disk fits between any two obstacles, with a few centimetres to spare at the tightest. The
// draw is then written to YAML, loaded back and checked on a grid (solvability.cpp).
#include "rimp/worldgen/generate.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

namespace rimp::worldgen {
namespace {

using geometry::Polygon;
using geometry::Vec2;
constexpr double kPi = 3.14159265358979323846;

// Seeded randomness with portable transforms (std:: distributions differ between libraries).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int integer(int lo, int hi) { return lo + static_cast<int>(engine_() % static_cast<std::uint64_t>(hi - lo + 1)); }
  bool chance(double p) { return uniform() < p; }
  double normal() {
    const double u1 = std::max(uniform(), 1e-300), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }

 private:
  std::mt19937_64 engine_;
};

std::uint64_t mix(std::uint64_t x) {  // splitmix64: one attempt's seed from (seed, family, attempt)
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double rd(double x) { return std::round(x * 1000.0) / 1000.0; }  // the file's 3 decimals
Vec2 rd(const Vec2& p) { return {rd(p.x()), rd(p.y())}; }

enum class Kind { Wall, Obstacle, Object, Region, Start };

// A placed item: a disk, or a polygon with its bounding disk.
struct Item {
  Kind kind;
  bool is_disk{true};
  Vec2 c;
  double radius{0.0};
  Polygon poly;
  double gap{0.0};  // the gap this item asked for when it was placed
};

double polygonGap(const Polygon& a, const Polygon& b) {
  for (const auto& v : a)
    if (geometry::contains(b, v)) return -1.0;
  for (const auto& v : b)
    if (geometry::contains(a, v)) return -1.0;
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j)
      d = std::min(d, geometry::segmentDistance(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()]));
  return d;
}

double itemGap(const Item& a, const Item& b) {
  if (a.is_disk && b.is_disk) return (a.c - b.c).norm() - a.radius - b.radius;
  if (a.is_disk) return geometry::signedDistance(b.poly, a.c) - a.radius;
  if (b.is_disk) return geometry::signedDistance(a.poly, b.c) - b.radius;
  return polygonGap(a.poly, b.poly);
}

Polygon rectangle(const Vec2& lo, const Vec2& hi) {
  return {rd(lo), rd(Vec2(hi.x(), lo.y())), rd(hi), rd(Vec2(lo.x(), hi.y()))};
}

Polygon square(const Vec2& c, double side) {
  return rectangle(c - Vec2(side / 2, side / 2), c + Vec2(side / 2, side / 2));
}

// A thin rotated rectangle (the hidden family's slab): centre, unit direction of its length.
Polygon slab(const Vec2& c, const Vec2& along, double length, double thickness) {
  const Vec2 across(-along.y(), along.x());
  const Vec2 a = along * (length / 2), b = across * (thickness / 2);
  return {rd(c - a - b), rd(c + a - b), rd(c + a + b), rd(c - a + b)};
}

// A strictly convex polygon of 5-8 vertices inside the circle (c, radius), the vertices at
// least a fraction of a turn apart so rounding to the file's decimals keeps it strictly convex.
std::optional<Polygon> rock(Rng& rng, const Vec2& c, double radius) {
  const int n = rng.integer(5, 8);
  std::vector<double> angles;
  const double base = rng.uniform(0, 2 * kPi);
  for (int i = 0; i < n; ++i) angles.push_back(base + 2 * kPi * (i + rng.uniform(-0.25, 0.25)) / n);
  std::vector<Vec2> points;
  for (double a : angles) points.push_back(rd(c + radius * rng.uniform(0.8, 1.0) * Vec2(std::cos(a), std::sin(a))));
  Polygon hull = geometry::convexHull(points);
  if (hull.size() < 4 || !geometry::isStrictlyConvex(hull)) return std::nullopt;
  return hull;
}

struct Settings {
  double width{10.0}, height{10.0};
  double r{0.25};
  double g_min{0.8}, g_spread{0.5};
  double fov{2 * kPi};
  double range{3.0};
  double object_radius_lo{0.2}, object_radius_hi{0.25};
  double sigma_major_lo{0.2}, sigma_major_hi{0.4}, sigma_minor_lo{0.2}, sigma_minor_hi{0.4};
  double mahalanobis_lo{0.0}, mahalanobis_hi{2.0};
  double region_lo{1.1}, region_hi{1.5};
  double obstacle_radius_lo{0.25}, obstacle_radius_hi{0.6};
  double door_lo{1.2}, door_hi{1.6};
};

class Builder {
 public:
  Builder(Rng& rng, const Settings& st, bool hard) : rng_(rng), st_(st), hard_(hard) {
    boundary_ = rectangle({0, 0}, {st.width, st.height});
  }

  Rng& rng() { return rng_; }
  const Settings& settings() const { return st_; }
  const Polygon& boundary() const { return boundary_; }

  double drawGap() {
    // Hard worlds lean to the tightest gaps (u^2): several pairs sit near 2r + 0.08 m.
    const double u = rng_.uniform();
    return st_.g_min + st_.g_spread * (hard_ ? u * u : u);
  }

  // The gap an item of kind `a` must keep to an item of kind `b`.
  double required(const Item& a, const Item& b) const {
    auto any = [&](Kind k) { return a.kind == k || b.kind == k; };
    if (any(Kind::Start)) return 0.45;   // room to turn at the start
    if (any(Kind::Region)) {
      if (a.kind == Kind::Region && b.kind == Kind::Region) return 0.6;
      return 0.3;
    }
    return std::min(a.gap, b.gap);  // each drew its gap; the pair keeps the smaller
  }

  double boundaryGap(const Item& it) const {
    if (it.is_disk) {
      if (!geometry::contains(boundary_, it.c)) return -1.0;
      return geometry::distanceToBoundary(boundary_, it.c) - it.radius;
    }
    double d = std::numeric_limits<double>::infinity();
    for (const auto& v : it.poly) {
      if (!geometry::contains(boundary_, v)) return -1.0;
      d = std::min(d, geometry::distanceToBoundary(boundary_, v));
    }
    return d;
  }

  bool fits(const Item& it, const std::vector<const Item*>& except = {}) const {
    const double to_boundary = it.kind == Kind::Region ? 0.3 : it.kind == Kind::Start ? 0.45 : it.gap;
    if (it.kind != Kind::Wall && boundaryGap(it) < to_boundary) return false;
    for (const auto& other : items_) {
      if (std::find(except.begin(), except.end(), &other) != except.end()) continue;
      if (itemGap(it, other) < required(it, other)) return false;
    }
    return true;
  }

  void add(Item it) { items_.push_back(std::move(it)); }
  const std::vector<Item>& items() const { return items_; }

  // A uniformly drawn centre in [lo, hi] where a disk of `radius` fits; nullopt after `tries`.
  std::optional<Item> disk(Kind kind, double radius, double gap, Vec2 lo, Vec2 hi, int tries = 300) {
    for (int t = 0; t < tries; ++t) {
      Item it{kind, true, rd(Vec2(rng_.uniform(lo.x(), hi.x()), rng_.uniform(lo.y(), hi.y()))), radius, {}, gap};
      if (fits(it)) return it;
    }
    return std::nullopt;
  }

  Vec2 lo() const { return {0.0, 0.0}; }
  Vec2 hi() const { return {st_.width, st_.height}; }

 private:
  Rng& rng_;
  Settings st_;
  bool hard_;
  Polygon boundary_;
  std::vector<Item> items_;
};

struct Draft {
  scenario::ScenarioWithTruth s;
  std::vector<Step> steps;
  bool movable_obstacles{true};
  Judge judge;
  std::vector<std::string> notes;
  std::vector<double> mahalanobis;
};

class Failed : public std::runtime_error {  // this draw failed; the next attempt may not
 public:
  using std::runtime_error::runtime_error;
};

template <class T>
T need(std::optional<T> v, const std::string& what) {
  if (!v) throw Failed("no room for " + what);
  return std::move(*v);
}

// The prior of an object at `truth`: a random SPD covariance, the mean L z away from the truth
// with |z| (the Mahalanobis distance of the truth from the prior) drawn in [lo, hi]. `accept`
// can refuse a mean (e.g. not in another room); nullopt when no direction is accepted.
template <class Accept>
std::optional<scenario::ObjectPrior> prior(Rng& rng, const Settings& st, const Polygon& boundary, int id, double rho,
                                           const Vec2& truth, double lo, double hi, Accept accept, double& drawn) {
  const double s1 = rng.uniform(st.sigma_major_lo, st.sigma_major_hi);
  const double s2 = rng.uniform(st.sigma_minor_lo, st.sigma_minor_hi);
  const double a = rng.uniform(0, kPi);
  Eigen::Matrix2d R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  Eigen::Matrix2d cov = R * Eigen::Vector2d(s1 * s1, s2 * s2).asDiagonal() * R.transpose();
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) cov(i, j) = std::round(cov(i, j) * 1e5) / 1e5;
  cov(1, 0) = cov(0, 1);
  const Eigen::Matrix2d L = cov.llt().matrixL();
  const double m = rng.uniform(lo, hi);
  for (int t = 0; t < 40; ++t) {
    const double phi = rng.uniform(0, 2 * kPi);
    const Vec2 mean = rd(Vec2(truth + L * (m * Vec2(std::cos(phi), std::sin(phi)))));
    if (!geometry::contains(boundary, mean) || geometry::distanceToBoundary(boundary, mean) < 0.05) continue;
    if (!accept(mean)) continue;
    scenario::ObjectPrior p;
    p.id = id;
    p.radius = rho;
    p.mean = mean;
    p.covariance = cov;
    drawn = std::sqrt((mean - truth).dot(cov.inverse() * (mean - truth)));
    return p;
  }
  return std::nullopt;
}

std::string regionName(int i) { return "r" + std::to_string(i); }

std::string nestedSequence(const std::vector<Step>& steps) {
  // F(grasp_1 && F(release_1_r1 && F(grasp_2 && F release_2_r2)))
  std::string inner;
  for (std::size_t i = steps.size(); i-- > 0;) {
    const std::string g = "grasp_" + std::to_string(steps[i].object);
    const std::string rel = "release_" + std::to_string(steps[i].object) + "_" + steps[i].region;
    inner = inner.empty() ? "F(" + g + " && F " + rel + ")" : "F(" + g + " && F(" + rel + " && " + inner + "))";
  }
  return inner;
}

std::string conjunction(const std::vector<Step>& steps) {
  std::string f;
  for (const auto& s : steps) {
    if (!f.empty()) f += " && ";
    f += "F(grasp_" + std::to_string(s.object) + " && F release_" + std::to_string(s.object) + "_" + s.region + ")";
  }
  return f;
}

std::string fmt(double x, int decimals = 2) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  return buf;
}

// One attempt at a world of the family; throws Failed when this draw does not fit.
Draft draw(const Options& opt, Rng& rng) {
  const bool hard = opt.hard;
  Settings st;
  if (opt.family == Family::Clutter) st.width = st.height = hard ? 12.0 : 13.0;
  if (hard) {
    st.g_min = 2 * st.r + 0.08;
    st.g_spread = 0.35;
    st.fov = rng.chance(0.5) ? kPi : 1.5 * kPi;
    st.object_radius_lo = 0.15;
    st.object_radius_hi = 0.3;
    st.sigma_major_lo = 0.3, st.sigma_major_hi = 0.55;  // correlated: elongated, tilted ellipses
    st.sigma_minor_lo = 0.1, st.sigma_minor_hi = 0.25;
    st.mahalanobis_hi = 3.5;
    st.region_lo = 0.9, st.region_hi = 1.2;
    st.door_lo = 0.8, st.door_hi = 1.1;
  }
  if (opt.family == Family::Prior) st.mahalanobis_hi = hard ? 3.5 : 3.0;
  if (opt.family == Family::Clutter) {
    st.g_min = hard ? 2 * st.r + 0.08 : 2 * st.r + 0.12;
    st.g_spread = hard ? 0.15 : 0.15;
    st.obstacle_radius_lo = 0.15, st.obstacle_radius_hi = 0.35;
    st.region_lo = 0.9, st.region_hi = 1.1;
  }
  Builder b(rng, st, hard);
  Draft d;
  auto& k = d.s.knowledge;
  auto& truth = d.s.truth;
  k.robot.radius = st.r;
  k.sensor.fov = st.fov;
  k.sensor.range = st.range;
  k.workspace.boundary = b.boundary();
  k.workspace.outline = b.boundary();

  // Sizes by family.
  int task_objects = 1, all_objects = 1, obstacles = 4, rooms = 0;
  switch (opt.family) {
    case Family::Pick: obstacles = hard ? 6 : 4; break;
    case Family::Sequence: task_objects = opt.objects > 0 ? opt.objects : 3; obstacles = hard ? 8 : 5; break;
    case Family::Rotation: task_objects = opt.objects > 0 ? opt.objects : 3; obstacles = hard ? 6 : 4; break;
    case Family::Rooms: task_objects = opt.objects > 0 ? opt.objects : 2; obstacles = hard ? 5 : 3; rooms = hard ? 3 : rng.integer(2, 3); break;
    case Family::Hidden: task_objects = opt.objects > 0 ? opt.objects : 1; obstacles = hard ? 4 : 2; break;
    case Family::Prior: task_objects = opt.objects > 0 ? opt.objects : 2; obstacles = hard ? 6 : 4; break;
    case Family::Patrol: obstacles = hard ? 6 : 4; break;
    case Family::Clutter: all_objects = opt.objects > 0 ? opt.objects : 20; task_objects = std::min(3, all_objects); obstacles = 30; break;
  }
  if (opt.family != Family::Clutter) all_objects = task_objects;
  if (opt.obstacles >= 0) obstacles = opt.obstacles;

  // Rooms: vertical walls 0.2 m thick from the south to the north boundary, one doorway each.
  std::vector<double> wall_x;
  if (rooms > 0) {
    for (int w = 1; w < rooms; ++w) {
      const double x = rd(st.width * w / rooms + rng.uniform(-0.4, 0.4));
      const double door = rd(rng.uniform(st.door_lo, st.door_hi));
      const double y0 = rd(rng.uniform(1.0, st.height - 1.0 - door));
      wall_x.push_back(x);
      for (int part = 0; part < 2; ++part) {
        Item it{Kind::Wall, false, {}, 0.0, {}, 0.0};
        it.poly = part == 0 ? rectangle({x - 0.1, 0.0}, {x + 0.1, y0}) : rectangle({x - 0.1, y0 + door}, {x + 0.1, st.height});
        it.c = geometry::centroid(it.poly);
        b.add(it);
        scenario::NamedPolygon np;
        np.name = "wall_" + std::to_string(w) + (part == 0 ? "_south" : "_north");
        np.vertices = it.poly;
        k.workspace.known.push_back(np);
      }
      d.notes.push_back("wall " + std::to_string(w) + " at x = " + fmt(x) + " with a doorway of " + fmt(door) +
                        " m at y = " + fmt(y0) + ".." + fmt(y0 + door));
    }
  }
  auto roomOf = [&](const Vec2& p) {
    int room = 0;
    for (double x : wall_x) room += p.x() > x ? 1 : 0;
    return room;
  };
  auto roomBox = [&](int room, Vec2& lo, Vec2& hi) {
    lo = {room == 0 ? 0.0 : wall_x[static_cast<std::size_t>(room - 1)] + 0.1, 0.0};
    hi = {room == rooms - 1 || rooms == 0 ? st.width : wall_x[static_cast<std::size_t>(room)] - 0.1, st.height};
  };

  // Start.
  Vec2 start_lo = b.lo(), start_hi = b.hi();
  if (rooms > 0) roomBox(0, start_lo, start_hi);
  const Item start = need(b.disk(Kind::Start, st.r, 0.45, start_lo, start_hi), "the start");
  b.add(start);
  k.robot.initial_pose.position = start.c;
  k.robot.initial_pose.psi = rd(rng.uniform(-kPi, kPi));

  // Regions and objects.
  const int n_regions = opt.family == Family::Patrol ? 2 : task_objects;
  std::vector<std::size_t> region_item;
  std::vector<int> object_room(static_cast<std::size_t>(all_objects) + 1, -1);
  if (rooms > 0)
    for (int i = 1; i <= task_objects; ++i) object_room[static_cast<std::size_t>(i)] = rng.integer(0, rooms - 1);
  for (int i = 1; i <= n_regions; ++i) {
    const double side = rd(rng.uniform(st.region_lo, st.region_hi));
    Vec2 lo = b.lo(), hi = b.hi();
    if (rooms > 0) {  // another room than the object's
      int room = rng.integer(0, rooms - 2);
      if (room >= object_room[static_cast<std::size_t>(i)]) ++room;
      roomBox(room, lo, hi);
    }
    std::optional<Item> placed;
    for (int t = 0; t < 300 && !placed; ++t) {
      const Vec2 c = rd(Vec2(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y())));
      Item it{Kind::Region, false, c, side * 0.7072, square(c, side), 0.0};
      if (!b.fits(it)) continue;
      // Patrol: the two regions far apart, so a cycle is a real drive.
      if (opt.family == Family::Patrol && i == 2 && (c - geometry::centroid(k.regions[0].polygon)).norm() < 4.0) continue;
      placed = it;
    }
    if (!placed) throw Failed("no room for region " + regionName(i));
    region_item.push_back(b.items().size());
    b.add(*placed);
    k.regions.push_back({regionName(i), placed->poly});
  }

  std::vector<Item> objects(static_cast<std::size_t>(all_objects) + 1);
  for (int i = 1; i <= all_objects; ++i) {
    const double rho = rd(rng.uniform(st.object_radius_lo, st.object_radius_hi));
    const double gap = b.drawGap();
    Item it;
    if (opt.family == Family::Rotation) {
      // On the release target of its own region, which the previous object must reach.
      it = Item{Kind::Object, true, geometry::centroid(k.regions[static_cast<std::size_t>(i - 1)].polygon), rho, {}, gap};
      // The region it sits on is the only item it may overlap.
      if (!b.fits(it, {&b.items()[region_item[static_cast<std::size_t>(i - 1)]]})) {
        throw Failed("object " + std::to_string(i) + " does not fit on its region");
      }
    } else {
      Vec2 lo = b.lo(), hi = b.hi();
      if (rooms > 0 && i <= task_objects) roomBox(object_room[static_cast<std::size_t>(i)], lo, hi);
      // Hard: overlapping priors, the next object drawn near the previous one.
      if (hard && i > 1 && i <= task_objects && rng.chance(0.5)) {
        const Vec2 prev = objects[static_cast<std::size_t>(i - 1)].c;
        lo = lo.cwiseMax(prev - Vec2(1.6, 1.6));
        hi = hi.cwiseMin(prev + Vec2(1.6, 1.6));
      }
      std::optional<Item> placed;
      for (int t = 0; t < 300 && !placed; ++t) {
        Item cand{Kind::Object, true, rd(Vec2(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()))), rho, {}, gap};
        if (!b.fits(cand)) continue;
        if (opt.family == Family::Hidden && (cand.c - start.c).norm() < 3.5) continue;  // far enough to hide
        placed = cand;
      }
      if (!placed) throw Failed("no room for object " + std::to_string(i));
      it = *placed;
    }
    b.add(it);
    objects[static_cast<std::size_t>(i)] = it;
    truth.object_positions.emplace_back(i, it.c);
  }

  // Hidden: a slab across the line from the start to each object, on the start's side.
  int n_unknown = 0;
  auto addUnknownPolygon = [&](const std::string& name, const Polygon& poly) {
    scenario::UnknownObstacle u;
    u.name = name + "_" + std::to_string(++n_unknown);
    u.polygon = poly;
    truth.unknown_obstacles.push_back(u);
  };
  if (opt.family == Family::Hidden) {
    for (int i = 1; i <= task_objects; ++i) {
      const Item& o = objects[static_cast<std::size_t>(i)];
      const Vec2 dir = (o.c - start.c).normalized();
      bool ok = false;
      for (int t = 0; t < 60 && !ok; ++t) {
        const double thickness = 0.25, length = rng.uniform(hard ? 1.8 : 1.4, hard ? 2.6 : 2.2);
        const double gap = b.drawGap();
        const double dist = o.radius + thickness / 2 + gap + rng.uniform(0.0, 0.3);
        const double tilt = rng.uniform(-0.3, 0.3);
        const Vec2 along = Vec2(-dir.y(), dir.x()) * std::cos(tilt) + dir * std::sin(tilt);
        Item it{Kind::Obstacle, false, rd(Vec2(o.c - dist * dir)), length / 2, {}, gap};
        it.poly = slab(it.c, along, length, thickness);
        if (!geometry::isStrictlyConvex(it.poly) || !b.fits(it)) continue;
        b.add(it);
        addUnknownPolygon("slab", it.poly);
        ok = true;
      }
      if (!ok) throw Failed("no room for the slab hiding object " + std::to_string(i));
    }
  }

  // Known boxes (pick, sequence, prior, patrol): 0-2 axis-aligned rectangles the map holds.
  if (opt.family == Family::Pick || opt.family == Family::Sequence || opt.family == Family::Prior ||
      opt.family == Family::Patrol) {
    const int boxes = rng.integer(0, 2);
    for (int i = 0; i < boxes; ++i) {
      const Vec2 size(rng.uniform(0.4, 1.2), rng.uniform(0.4, 1.2));
      std::optional<Item> placed;
      for (int t = 0; t < 200 && !placed; ++t) {
        const Vec2 c = rd(Vec2(rng.uniform(0.0, st.width), rng.uniform(0.0, st.height)));
        Item it{Kind::Obstacle, false, c, size.norm() / 2, rectangle(c - size / 2, c + size / 2), b.drawGap()};
        if (b.fits(it)) placed = it;
      }
      if (!placed) continue;  // a box is optional
      b.add(*placed);
      k.workspace.known.push_back({"box_" + std::to_string(i + 1), placed->poly, false});
    }
  }

  // Unknown obstacles: rocks (convex polygons) and pillars (disks).
  int placed_unknown = 0;
  for (int i = 0; i < obstacles; ++i) {
    const double radius = rng.uniform(st.obstacle_radius_lo, st.obstacle_radius_hi);
    const bool pillar = rng.chance(0.4);
    const double gap = b.drawGap();
    for (int t = 0; t < 200; ++t) {
      const Vec2 c = rd(Vec2(rng.uniform(0.0, st.width), rng.uniform(0.0, st.height)));
      Item it{Kind::Obstacle, true, c, rd(radius), {}, gap};
      if (!pillar) {
        auto poly = rock(rng, c, radius);
        if (!poly) continue;
        it.is_disk = false;
        it.poly = *poly;
      }
      if (!b.fits(it)) continue;
      b.add(it);
      if (pillar) {
        scenario::UnknownObstacle u;
        u.name = "pillar_" + std::to_string(++n_unknown);
        u.is_disk = true;
        u.disk = {it.c, it.radius};
        truth.unknown_obstacles.push_back(u);
      } else {
        addUnknownPolygon("rock", it.poly);
      }
      ++placed_unknown;
      break;
    }
  }
  // Clutter is 30 obstacles: fewer is another world, not this family's.
  if (opt.family == Family::Clutter && placed_unknown < obstacles) throw Failed("no room for 30 obstacles");
  if (placed_unknown < obstacles) d.notes.push_back(std::to_string(placed_unknown) + " of " + std::to_string(obstacles) + " unknown obstacles found room");

  // Priors.
  for (int i = 1; i <= all_objects; ++i) {
    const Item& o = objects[static_cast<std::size_t>(i)];
    const bool task_object = i <= task_objects;
    double lo = st.mahalanobis_lo, hi = task_object ? st.mahalanobis_hi : (hard ? 2.0 : 1.0);
    Settings ps = st;
    if (!task_object) ps.sigma_major_lo = ps.sigma_minor_lo = 0.1, ps.sigma_major_hi = ps.sigma_minor_hi = 0.2;
    auto notInKnown = [&](const Vec2& m) {
      if (hard) return true;  // hard: a mean may even lie inside a wall
      for (const auto& p : k.workspace.known)
        if (geometry::contains(p.vertices, m)) return false;
      return true;
    };
    double drawn = 0.0;
    std::optional<scenario::ObjectPrior> p;
    // Hard rooms: the first object's mean in another room than its truth, when a draw allows.
    if (rooms > 0 && hard && i == 1) {
      p = prior(rng, ps, b.boundary(), i, o.radius, o.c, 2.0, 3.5, [&](const Vec2& m) { return roomOf(m) != roomOf(o.c); }, drawn);
      if (p) d.notes.push_back("object 1's prior mean lies in another room than its truth");
    }
    if (!p) p = prior(rng, ps, b.boundary(), i, o.radius, o.c, lo, hi, notInKnown, drawn);
    if (!p) throw Failed("no prior mean inside the workspace for object " + std::to_string(i));
    k.objects.push_back(*p);
    if (task_object) d.mahalanobis.push_back(drawn);
  }

  // Task.
  switch (opt.family) {
    case Family::Rotation:
      for (int i = 1; i <= task_objects; ++i) d.steps.push_back({i, regionName(i % task_objects + 1)});
      k.task = conjunction(d.steps);
      d.movable_obstacles = false;  // Fix mode moves the occupants
      break;
    case Family::Patrol: {
      d.judge.cycles = 2;
      d.judge.cycle_object = 1;
      d.judge.cycle_regions = {"r1", "r2"};
      k.task = "G F (grasp_1 && F release_1_r1) && G F (grasp_1 && F release_1_r2)";
      for (int c = 0; c < d.judge.cycles; ++c) {
        d.steps.push_back({1, "r1"});
        d.steps.push_back({1, "r2"});
      }
      break;
    }
    default:
      for (int i = 1; i <= task_objects; ++i) d.steps.push_back({i, regionName(i)});
      k.task = nestedSequence(d.steps);
      break;
  }
  return d;
}

std::string familyPurpose(Family f) {
  switch (f) {
    case Family::Pick: return "one pick-and-place among unknown obstacles and 0-2 known boxes";
    case Family::Sequence: return "K pick-and-place steps in a fixed order (nested F)";
    case Family::Rotation: return "every object starts on the release target of the object before it: Fix mode (DisassembleObject) is needed";
    case Family::Rooms: return "rooms behind known walls with one doorway each: non-convex free space, objects and their regions in different rooms";
    case Family::Hidden: return "an unknown slab between the start and each object hides it from the start side";
    case Family::Prior: return "prior errors: the truth 0-3 sigma (Mahalanobis) from the prior mean, uniformly";
    case Family::Patrol: return "a recurrent task (G F): shuttle object 1 between r1 and r2; judged by the cycles completed by the time limit";
    case Family::Clutter: return "20 objects (3 in the task, the others movable obstacles) among 30 unknown obstacles";
  }
  return "";
}

}  // namespace

const std::vector<std::string>& familyNames() {
  static const std::vector<std::string> names{"pick", "sequence", "rotation", "rooms", "hidden", "prior", "patrol", "clutter"};
  return names;
}

std::string toString(Family family) { return familyNames()[static_cast<std::size_t>(family)]; }

std::optional<Family> parseFamily(const std::string& name) {
  const auto& names = familyNames();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<Family>(i);
  if (name == "swap") return Family::Rotation;
  return std::nullopt;
}

World generate(const Options& options) {
  Options opt = options;
  const int max_objects = opt.family == Family::Clutter ? 30 : 6;
  if (opt.objects < 0 || opt.objects > max_objects)
    throw GenerateError("--objects must be between 1 and " + std::to_string(max_objects) + " for " + toString(opt.family) +
                        " (got " + std::to_string(opt.objects) + ")", true);
  if ((opt.family == Family::Pick || opt.family == Family::Patrol) && opt.objects > 1)
    throw GenerateError(toString(opt.family) + " moves one object; --objects cannot be " + std::to_string(opt.objects), true);
  if (opt.family == Family::Rotation && opt.objects == 1)
    throw GenerateError("rotation needs at least 2 objects (2 is a swap)", true);
  if (opt.family == Family::Clutter && opt.objects > 0 && opt.objects < 3)
    throw GenerateError("clutter needs at least 3 objects (3 are in the task)", true);
  if (opt.obstacles > 60) throw GenerateError("--obstacles must be at most 60 (got " + std::to_string(opt.obstacles) + ")", true);
  if (opt.time_limit < 0 || !std::isfinite(opt.time_limit)) throw GenerateError("the time limit must be positive", true);
  if (opt.max_attempts < 1) throw GenerateError("max_attempts must be at least 1", true);

  std::string last = "nothing tried";
  for (int attempt = 0; attempt < opt.max_attempts; ++attempt) {
    Rng rng(mix(opt.seed * 0x100000001b3ULL + static_cast<std::uint64_t>(opt.family) * 7919ULL + static_cast<std::uint64_t>(attempt) * 104729ULL + (opt.hard ? 1ULL : 0ULL)));
    Draft d;
    try {
      d = draw(opt, rng);
    } catch (const Failed& e) {
      last = e.what();
      continue;
    }
    auto& k = d.s.knowledge;
    const std::string name = toString(opt.family) + (opt.hard ? "_hard" : "") + "_" + std::to_string(opt.seed);
    k.name = name;
    k.description = "Generated world: " + familyPurpose(opt.family) + (opt.hard ? " (hard)" : "") + ".";
    k.sim.seed = opt.seed;

    // Solvability on the world as it will be read back, then the time limit from its paths.
    std::string text = toYaml(d.s, {});
    scenario::ScenarioWithTruth loaded;
    try {
      loaded = scenario::parseScenarioWithTruth(text, name + ".yaml");
    } catch (const scenario::ScenarioError& e) {
      last = std::string("the loader refused the draw: ") + e.what();
      continue;
    }
    const Solvability sol = checkSolvable(loaded, d.steps, d.movable_obstacles);
    if (!sol.ok) {
      last = "not solvable: " + sol.why;
      continue;
    }
    double path = 0.0;
    for (double x : sol.approach_lengths) path += x;
    for (double x : sol.carry_lengths) path += x;
    // 0.1 m/s over the grid paths (4-connected, so longer than the drive), 60 s per step for
    // localizing, grasping and releasing, 150 s more per step where Fix mode must run.
    double limit = 150.0 + path / 0.1 + 60.0 * static_cast<double>(d.steps.size()) +
                   (opt.family == Family::Rotation ? 150.0 * static_cast<double>(d.steps.size()) : 0.0);
    limit = std::clamp(std::ceil(limit / 50.0) * 50.0, 300.0, 3000.0);
    // A patrol always runs to its limit: allow its cycles about three times over, no more.
    if (opt.family == Family::Patrol)
      limit = std::clamp(std::ceil((60.0 + path / 0.15 + 40.0 * static_cast<double>(d.steps.size())) / 50.0) * 50.0, 200.0, 1500.0);
    if (opt.time_limit > 0) limit = opt.time_limit;
    k.sim.time_limit = limit;
    loaded.knowledge.sim.time_limit = limit;

    World w;
    w.options = opt;
    w.steps = d.steps;
    w.judge = d.judge;
    w.attempt = attempt;
    std::ostringstream cmd;
    cmd << "rimp generate " << toString(opt.family) << " --seed " << opt.seed;
    if (opt.objects > 0) cmd << " --objects " << opt.objects;
    if (opt.obstacles >= 0) cmd << " --obstacles " << opt.obstacles;
    if (opt.hard) cmd << " --hard";
    if (opt.time_limit > 0) cmd << " --time-limit " << opt.time_limit;
    w.notes.push_back(name + ".yaml: written by `" + cmd.str() + "` (draw " + std::to_string(attempt + 1) + ").");
    w.notes.push_back("Family " + toString(opt.family) + ": " + familyPurpose(opt.family) + ".");
    double gmin = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < d.mahalanobis.size(); ++i) gmin = std::min(gmin, d.mahalanobis[i]);
    std::string m;
    for (double x : d.mahalanobis) m += (m.empty() ? "" : ", ") + fmt(x);
    w.notes.push_back("Truth from the prior mean (Mahalanobis, task objects): " + m + "; field of view " +
                      fmt(k.sensor.fov * 180.0 / kPi, 0) + " deg.");
    for (const auto& n : d.notes) w.notes.push_back(n + ".");
    std::string lengths;
    for (double x : sol.carry_lengths) lengths += (lengths.empty() ? "" : ", ") + fmt(x, 1);
    w.notes.push_back(std::string("Solvable by construction: on a 0.04 m grid the robot disk reaches a grasp pose of every task object and the carried pair its release target, in the task's order") +
                      (d.movable_obstacles ? "" : " (other objects ignored: Fix mode moves them)") + "; carry paths " + lengths + " m.");
    w.notes.push_back("sim.time_limit " + fmt(limit, 0) + " s (" + (opt.time_limit > 0 ? "given" : "estimated from the grid paths") + ").");
    if (d.judge.cycles > 0) {
      w.notes.push_back("Accomplished (patrol): at least " + std::to_string(d.judge.cycles) +
                        " cycles by the time limit, a cycle being one successful release of object 1 in each of r1 and r2, with no collision and object 1 last released where it stands.");
      w.notes.push_back("judge: patrol object=" + std::to_string(d.judge.cycle_object) + " regions=r1,r2 cycles=" +
                        std::to_string(d.judge.cycles));
    } else {
      w.notes.push_back("judge: task");
    }
    w.yaml = toYaml(d.s, w.notes);
    try {
      w.scenario = scenario::parseScenarioWithTruth(w.yaml, name + ".yaml");
    } catch (const scenario::ScenarioError& e) {
      last = std::string("the loader refused the draw: ") + e.what();
      continue;
    }
    return w;
  }
  throw GenerateError("no solvable " + toString(opt.family) + (opt.hard ? " (hard)" : "") + " world for seed " +
                      std::to_string(opt.seed) + " in " + std::to_string(opt.max_attempts) + " draws; the last: " + last, false);
}

}  // namespace rimp::worldgen

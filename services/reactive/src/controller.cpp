#include "rimp/reactive/controller.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace rimp::reactive {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
Vec2 unit(double a) { return Vec2(std::cos(a), std::sin(a)); }

// Calls fn(k) for every ray whose relative angle lies in [lo, hi] (hi - lo < 2 pi), with the
// scan's angles sorted in [angles.front(), angles.front() + 2 pi).
template <class Fn>
void visitRays(const std::vector<double>& angles, double lo, double hi, Fn&& fn) {
  const double a0 = angles.front();
  double a = a0 + std::fmod(lo - a0, kTwoPi);
  if (a < a0) a += kTwoPi;
  const double b = a + (hi - lo);
  auto run = [&](double from, double to) {
    auto it = std::lower_bound(angles.begin(), angles.end(), from);
    for (; it != angles.end() && *it <= to; ++it) fn(static_cast<std::size_t>(it - angles.begin()));
  };
  run(a, std::min(b, a0 + kTwoPi));
  if (b > a0 + kTwoPi) run(a0, b - kTwoPi);
}

std::size_t nearestRay(const std::vector<double>& angles, double alpha) {
  const double a0 = angles.front();
  double a = a0 + std::fmod(alpha - a0, kTwoPi);
  if (a < a0) a += kTwoPi;
  auto it = std::lower_bound(angles.begin(), angles.end(), a);
  std::size_t k = it == angles.end() ? angles.size() - 1 : static_cast<std::size_t>(it - angles.begin());
  auto dist = [&](std::size_t j) { return std::abs(geometry::wrapAngle(angles[j] - a)); };
  std::size_t best = k;
  if (k > 0 && dist(k - 1) < dist(best)) best = k - 1;
  if (dist(0) < dist(best)) best = 0;
  if (dist(angles.size() - 1) < dist(best)) best = angles.size() - 1;
  return best;
}

std::optional<double> raySegment(const Vec2& o, const Vec2& d, const Vec2& p, const Vec2& q) {
  const Vec2 e = q - p;
  const double den = cross(d, e);
  if (std::abs(den) < 1e-15) return std::nullopt;
  const Vec2 w = p - o;
  const double t = cross(w, e) / den;
  const double s = cross(w, d) / den;
  if (t < 0.0 || s < 0.0 || s > 1.0) return std::nullopt;
  return t;
}

// The model-space scan always covers the full turn: the model disks and the walls are known
// in every direction, even outside a narrow field of view (whose unseen rays stay free).
std::vector<double> virtualAngles(const Scan& scan, bool& scan_is_full_turn) {
  const std::size_t n = scan.angles.size();
  const double dtheta = (scan.angles.back() - scan.angles.front()) / static_cast<double>(n - 1);
  scan_is_full_turn = scan.angles.back() - scan.angles.front() + 1.5 * dtheta >= kTwoPi;
  if (scan_is_full_turn) return scan.angles;
  const std::size_t m = static_cast<std::size_t>(std::ceil(kTwoPi / dtheta - 1e-9));
  std::vector<double> a(m);
  for (std::size_t k = 0; k < m; ++k) a[k] = scan.angles.front() + kTwoPi * static_cast<double>(k) / m;
  return a;
}

// The model-space scan from (y, heading) sees the model disks (at disk_offset beyond their
// surface when they stand for obstacles already dilated by the body) and the walls; the walls
// bound the model space everywhere, also behind masked rays (a polygon purged into the wall
// hides it from the real scan).
void addModelObstacles(Scan& virt, const DiffeoMap& map, const Vec2& y, double heading, double disk_offset) {
  const double rmax = virt.range_max;
  for (const Disk& d : map.modelDisks()) {
    const Vec2 dc = d.center - y;
    const double dist = dc.norm();
    if (dist - d.radius + disk_offset >= rmax) continue;
    if (dist <= d.radius) {
      std::fill(virt.ranges.begin(), virt.ranges.end(), 0.0);
      return;
    }
    const double bearing = std::atan2(dc.y(), dc.x()) - heading;
    const double half = std::asin(std::min(1.0, d.radius / dist));
    visitRays(virt.angles, bearing - half, bearing + half, [&](std::size_t k) {
      const auto t = geometry::rayDiskIntersection(y, unit(heading + virt.angles[k]), d);
      if (t) virt.ranges[k] = std::min(virt.ranges[k], *t + disk_offset);
    });
  }
  for (std::size_t k = 0; k < virt.angles.size(); ++k) {
    const auto t = geometry::rayPolygonIntersection(y, unit(heading + virt.angles[k]), map.workspace());
    if (t) virt.ranges[k] = std::min(virt.ranges[k], *t);
  }
}

// ReactiveParams::floor_model_returns: no rebased return closer than `floor`.
void floorReturns(Scan& virt, double floor) {
  for (double& v : virt.ranges) v = std::max(v, floor);
}

// Diagnostics: the nearest return of the scan a local free space is built from.
void noteNearest(Command& cmd, const Scan& virt) {
  cmd.nearest_return = virt.range_max;
  for (std::size_t k = 0; k < virt.ranges.size(); ++k)
    if (virt.ranges[k] < cmd.nearest_return) {
      cmd.nearest_return = virt.ranges[k];
      cmd.nearest_bearing = virt.angles[k];
    }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
ReactiveParams ReactiveParams::fromScenario(const scenario::RobotSpec& robot,
                                            const scenario::ControllerParams& controller) {
  ReactiveParams p;
  p.controller = controller;
  p.v_max = robot.v_max;
  p.omega_max = robot.omega_max;
  return p;
}

void ReactiveParams::validate() const {
  auto bad = [](const std::string& what) { throw std::invalid_argument("ReactiveParams: " + what); };
  if (!(controller.k_v > 0.0)) bad("k_v must be > 0");
  if (!(controller.k_omega > 0.0)) bad("k_omega must be > 0");
  if (!(v_max > 0.0)) bad("v_max must be > 0");
  if (!(omega_max > 0.0)) bad("omega_max must be > 0");
  if (!(controller.goal_tolerance > 0.0)) bad("goal_tolerance must be > 0");
  if (!(rebase_gap > 0.0)) bad("rebase_gap must be > 0");
  if (!(safety_horizon > 0.0)) bad("safety_horizon must be > 0");
  if (safety_samples < 1) bad("safety_samples must be >= 1");
  if (!(contact_tolerance >= 0.0)) bad("contact_tolerance must be >= 0");
  diffeo().validate();
}

DiffeoParams ReactiveParams::diffeo() const {
  DiffeoParams d = DiffeoParams::fromController(controller);
  d.preprocess = preprocess;
  return d;
}

// ---------------------------------------------------------------------------------------------
// Convex corners of unknown obstacles the scan has no return at (see safetyScale):
// - between adjacent returns p = hits[j] and q = hits[j + 1] on one surface (apart by no more
//   than their gaps), each with a neighbour on the same surface beyond it: the lines through
//   (hits[j - 1], p) and (q, hits[j + 2]) meet at the corner when the two edges are straight.
//   The meeting point counts when it lies on the scanner's side of the chord pq, no farther from
//   it than the chord is long (an interior angle of about 53 degrees or more), and between the
//   two rays; a straight wall (parallel lines) or a concave corner gives none.
// - past the last return of an edge: a return p whose neighbour on one side is on p's surface,
//   while the neighbour ray o on the other side shows nothing, a depth jump (a silhouette) or a
//   return off the edge's line (another edge). The edge may go on past p up to ray o, which did
//   not hit it before: the point where its line meets that ray, at most 1.5 ray spacings (at p's
//   range) from p, counts (the corner lies on the edge between p and it).
std::vector<Vec2> scanCorners(const std::vector<Vec2>& hits, const std::vector<double>& gaps, const Vec2& scanner,
                              double heading, const std::vector<double>& angles, double dtheta, bool full_turn) {
  std::vector<Vec2> out;
  const std::size_t n = hits.size();
  if (n < 3) return out;
  auto valid = [&](std::size_t j) { return j < n && !std::isnan(hits[j].x()); };
  auto step = [&](std::size_t j, int dir) -> std::size_t {
    if (dir > 0) return j + 1 < n ? j + 1 : (full_turn ? 0 : n);
    return j > 0 ? j - 1 : (full_turn ? n - 1 : n);
  };
  auto joined = [&](std::size_t a, std::size_t b) {
    return valid(a) && valid(b) && a != b && (hits[a] - hits[b]).norm() <= std::max(gaps[a], gaps[b]);
  };
  auto cross = [](const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); };
  for (std::size_t j = 0; j < n; ++j) {
    if (!valid(j)) continue;
    const Vec2& p = hits[j];
    // Interior corners, between j and j + 1.
    const std::size_t j2 = step(j, +1), j0 = step(j, -1), j3 = j2 < n ? step(j2, +1) : n;
    if (joined(j, j2) && joined(j0, j) && joined(j2, j3) && j3 != j && j0 != j2) {
      const Vec2 &a = hits[j0], &q = hits[j2], &b = hits[j3];
      const Vec2 d1 = p - a, d2 = q - b;  // along each edge towards the corner
      const double den = cross(d1, d2);
      if (std::abs(den) > 1e-12 * d1.norm() * d2.norm()) {
        const double t = cross(b - a, d2) / den;
        const double u = cross(b - a, d1) / den;
        const Vec2 c = a + t * d1;
        const Vec2 chord = q - p;
        const double len = chord.norm();
        if (t > 1.0 && u > 1.0 && len > 0.0) {  // beyond p along the one edge, beyond q along the other
          const double side_c = cross(chord, c - p) / len, side_s = cross(chord, scanner - p) / len;
          const bool between = cross(p - scanner, c - scanner) * cross(c - scanner, q - scanner) > 0.0;
          if (side_c * side_s > 0.0 && std::abs(side_c) <= len && between) out.push_back(c);
        }
      }
    }
    // An edge seen up to j (through m and j) may go on past j up to the next ray o: where o
    // shows nothing, a depth jump (a silhouette), or another edge (a corner with one return on
    // that edge). Where o's return lies on the edge's line (a straight wall), nothing is added.
    for (const int dir : {+1, -1}) {
      const std::size_t o = step(j, dir), m = step(j, -dir);
      if (o >= n || !joined(m, j)) continue;
      const Vec2 along = p - hits[m];
      const double len = along.norm();
      if (!(len > 0.0)) continue;
      const Vec2 e = along / len;
      const Vec2 ray(std::cos(heading + angles[o]), std::sin(heading + angles[o]));
      // scanner + s ray = p + t e
      const double den = cross(ray, e);
      if (std::abs(den) < 1e-12) continue;
      const Vec2 w = p - scanner;
      const double t = cross(ray, w) / -den;
      const double s_ray = cross(w, e) / den;
      if (!(t > 0.0) || !(s_ray > 0.0)) continue;
      // That ray hit something nearer, or the edge's line itself (within a millimetre per metre).
      if (valid(o) && s_ray >= (1.0 - 1e-3) * (hits[o] - scanner).norm()) continue;
      // No farther than one and a half ray spacings at p's range: an edge that grazes the next
      // ray would otherwise reach far into free space (round a wall's end the pair could not
      // turn and stalled, the bar's rooms-hard 44), and a corner lies within a ray spacing.
      out.push_back(p + std::min(t, 1.5 * w.norm() * dtheta) * e);
    }
  }
  return out;
}

std::vector<double> rebaseReturns(const std::vector<Vec2>& hits, const std::vector<double>& gaps,
                                  const Vec2& origin, double heading,
                                  const std::vector<double>& angles, double range_max,
                                  bool full_turn) {
  std::vector<double> out(angles.size(), range_max);
  const std::size_t n = hits.size();
  auto valid = [&](std::size_t j) { return !std::isnan(hits[j].x()); };
  auto relAngle = [&](const Vec2& p) {
    const Vec2 d = p - origin;
    return std::atan2(d.y(), d.x()) - heading;
  };
  for (std::size_t j = 0; j < n; ++j) {
    if (!valid(j)) continue;
    // The return itself, on its nearest ray (isolated returns are not lost).
    const std::size_t k = nearestRay(angles, relAngle(hits[j]));
    out[k] = std::min(out[k], (hits[j] - origin).norm());
    const std::size_t j2 = j + 1 < n ? j + 1 : (full_turn ? 0 : n);
    if (j2 >= n || j2 == j || !valid(j2)) continue;
    const Vec2& p = hits[j];
    const Vec2& q = hits[j2];
    if ((q - p).norm() > std::max(gaps[j], gaps[j2])) continue;  // depth discontinuity
    const double ap = relAngle(p);
    const double diff = geometry::wrapAngle(relAngle(q) - ap);
    const double lo = diff >= 0.0 ? ap : ap + diff;
    visitRays(angles, lo, lo + std::abs(diff), [&](std::size_t r) {
      const auto t = raySegment(origin, unit(heading + angles[r]), p, q);
      if (t) out[r] = std::min(out[r], *t);
    });
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
ReactiveController::ReactiveController(const Polygon& workspace, double body_radius,
                                       ReactiveParams params)
    : workspace_(geometry::counterClockwise(workspace)), radius_(body_radius), params_(params) {
  params_.validate();
  if (!(body_radius > 0.0)) {
    throw std::invalid_argument("ReactiveController: body radius must be > 0");
  }
  auto set = std::make_shared<MapSet>();
  set->maps[radius_] = DiffeoMap::build(workspace_, {}, radius_, params_.diffeo());
  maps_ = set;
}

bool ReactiveController::setFamiliarPolygons(const std::vector<Polygon>& familiar,
                                             const std::vector<double>& carried_radii) {
  const auto current = std::atomic_load(&maps_);
  if (current && current->familiar == familiar && current->radii == carried_radii) return false;
  auto set = std::make_shared<MapSet>();
  set->familiar = familiar;
  set->radii = carried_radii;
  set->maps[radius_] = DiffeoMap::build(workspace_, familiar, radius_, params_.diffeo());
  for (double rho : carried_radii) {
    if (!(rho > 0.0)) throw std::invalid_argument("ReactiveController: carried radius must be > 0");
    set->maps[carriedBodyRadius(rho)] =
        DiffeoMap::build(workspace_, familiar, carriedBodyRadius(rho), params_.diffeo());
  }
  std::atomic_store(&maps_, std::shared_ptr<const MapSet>(std::move(set)));
  return true;
}

double ReactiveController::carriedBodyRadius(double rho) const {
  return params_.carry_as_capsule ? std::min(radius_ + rho, std::max(radius_, rho) + params_.capsule_margin)
                                  : radius_ + rho;
}

std::shared_ptr<const DiffeoMap> ReactiveController::map(double body_radius) const {
  const auto set = std::atomic_load(&maps_);
  for (const auto& [r, m] : set->maps) {
    if (std::abs(r - body_radius) < 1e-9) return m;
  }
  return nullptr;
}

Command ReactiveController::step(const Observation& o) const {
  validateScan(o.scan);
  if (!o.pose.position.allFinite() || !std::isfinite(o.pose.psi) || !o.target.allFinite()) {
    throw std::invalid_argument("ReactiveController::step: pose or target is not finite");
  }
  // Turning in place: the bare disk's set does not change, so it needs neither the map nor the
  // filter. The carried pair's object swings round the robot centre: the filter below scales
  // that turn (v = 0) so that the object disk stays in its own sensed local free space.
  if (o.drive == DriveMode::kTurn) {
    Command c = stepTurn(o);
    if (!o.carried_radius || !params_.safety_filter || c.omega == 0.0) return c;
    c.safety_scale = safetyScale(o, 0.0, c.omega);
    c.omega *= c.safety_scale;
    c.model_omega *= c.safety_scale;
    return c;
  }
  const double rho = o.carried_radius.value_or(0.0);
  const double law_radius = o.carried_radius ? carriedBodyRadius(rho) : radius_;
  const auto m = map(law_radius);
  if (!m) {
    std::ostringstream why;
    why << "ReactiveController::step: no diffeomorphism built for body radius " << law_radius
        << " (carrying an object of radius " << rho << "); pass it to setFamiliarPolygons";
    throw std::invalid_argument(why.str());
  }
  // Within the tolerance of the target, stop (for a carried object: its disk's centre).
  const Vec2 body_centre = o.pose.position + rho * unit(o.pose.psi);
  if ((body_centre - o.target).norm() <= params_.controller.goal_tolerance) {
    Command c;
    c.status = CommandStatus::kReached;
    c.model_position = body_centre;
    return c;
  }
  if (m->insideObstacle(o.target)) {
    Command c;
    c.status = CommandStatus::kTargetInsideObstacle;
    c.model_position = body_centre;
    return c;
  }
  Command c;
  if (o.drive == DriveMode::kReverse && !o.carried_radius) {
    // The reversed unicycle (x, psi + pi) with fore-aft speed -v: same kinematics, same law.
    // The scan's angles are relative to the heading, so they shift by -pi (still increasing).
    Observation r = o;
    r.pose.psi = geometry::wrapAngle(o.pose.psi + kPi);
    for (double& a : r.scan.angles) a -= kPi;
    c = stepUnicycle(r, *m);
    c.v = -c.v;
    c.model_velocity = -c.model_velocity;
  } else {
    // The carrying law moves x_c as a fully actuated point, backwards as well as forwards
    // (v = e_psi . u_c has either sign): for the carried pair the reverse drive is that law
    // towards the target behind it, guarded like every drive by the filter below.
    c = o.carried_radius ? stepCarrying(o, *m, rho) : stepUnicycle(o, *m);
  }
  if (params_.safety_filter && c.status == CommandStatus::kMoving && (c.v != 0.0 || c.omega != 0.0)) {
    c.safety_scale = safetyScale(o, c.v, c.omega);
    if (c.safety_scale < params_.safety_turn_below && c.v != 0.0 && c.omega != 0.0) {
      // (reconstruction) Nearly stopped by the filter: keep the law's turn alone if that is
      // safe. The carried pair then lines up with the law's direction (its ω turns the heading
      // towards u_c) instead of pressing its end against the obstacle; a turn in place cannot
      // bring the bare robot closer to anything, and for the pair the filter checks it.
      const double turn = safetyScale(o, 0.0, c.omega);
      if (turn > c.safety_scale) {
        c.v = 0.0;
        c.omega *= turn;
        c.safety_scale = turn;
        c.safety_turn_only = true;
        c.model_velocity.setZero();
        c.model_omega = 0.0;
        return c;
      }
    }
    c.v *= c.safety_scale;
    c.omega *= c.safety_scale;
    c.model_velocity *= c.safety_scale;
    c.model_omega *= c.safety_scale;
  }
  return c;
}

// The safety filter (reconstruction; see ReactiveParams::safety_filter). The law is provably
// safe only under its assumptions (unknown obstacles convex and away from the collars; the
// carried pair inside one disk); this check is made against the real scan in physical space
// for the actual body, so it holds without them. Each disk of the body (the robot, r at x;
// carrying, also the object, rho at x + (r + rho) e_psi) gets the Arslan–Koditschek local free
// space of its own centre (robot: the scan; object: the returns rebased to its centre), a set
// of centres from which that disk touches nothing sensed. The factor is the largest s in
// [0, 1] (bisection) for which every sampled pose of the arc of (s v, s omega) over the
// horizon keeps each centre inside its LF. s = 0 when a disk already touches something.
//
// Why this keeps every drive safe (issue 10, problem 6: forward, reverse, turn in place, and the
// carried pair in each), with respect to the returns of the scan it is given (the executor
// completes a narrow field of view from what it remembers, SensedMap::completeScan):
// 1. LF(c) of a disk of radius a = radius + safety_margin is convex and every centre q in it has
//    the disk B(q, a) clear of the returns (Arslan–Koditschek: the max-margin half-planes of the
//    range minima, the footprint at ½(R_k − a) on every ray).
// 2. The filter accepts s only if the samples t_i = i h / N (h = safety_horizon, N =
//    safety_samples) of the exact arc of (s v, s omega) keep each centre in its LF; by convexity
//    so does every chord between consecutive samples.
// 3. A point at distance d from the robot centre moves on a circle at speed at most
//    |v| + d |omega|; over a chord of duration h / N its arc leaves the chord by at most the
//    sagitta (|v| + d |omega|) |omega| (h / N)² / 8 (v = 0.4 m/s, omega = 1 rad/s, d = 0.6 m,
//    h = 0.1 s, N = 4: 8e-5 m), below safety_margin: the true disk of radius r (or rho) stays
//    clear over the whole horizon.
// 4. A command is held for one control period, at most h (the executor raises h to sim.dt), and the next
//    step filters again from the pose reached; the reverse drive (v < 0) and the turn (v = 0)
//    are arcs like any other, so the argument does not depend on the sign of v. A body touching
//    something (LF empty) gets s = 0, except for the bare robot's turn in place, which sweeps no
//    new area and is not filtered.
double ReactiveController::safetyScale(const Observation& o, double v, double omega) const {
  const Scan& scan = o.scan;
  const double rmax = scan.range_max;
  const std::size_t n = scan.ranges.size();
  const Vec2 x = o.pose.position;
  const double psi = o.pose.psi;
  const double rho = o.carried_radius.value_or(0.0);
  const bool carrying = o.carried_radius.has_value();
  const double offset = radius_ + rho;  // robot centre to object centre
  const Vec2 object_centre = x + offset * unit(psi);
  const double dtheta = (scan.angles.back() - scan.angles.front()) / static_cast<double>(n - 1);

  // Every return is a real obstacle except one on the carried object's own surface as a
  // scanner at x would see it: within rho + margin of its centre and on the half facing x (the
  // simulator's rays pass through the object, so this masks nothing there). Masking the whole
  // ring instead would punch a hole into an obstacle the object touches, and the rebased scan
  // would show free space through it.
  Scan own = scan;
  std::vector<Vec2> hits(n, Vec2(std::nan(""), std::nan("")));
  std::vector<double> gaps(n, params_.rebase_gap);
  for (std::size_t j = 0; j < n; ++j) {
    const double rj = scan.ranges[j];
    if (std::isnan(rj) || rj < scan.range_cutoff || rj >= rmax) continue;
    const Vec2 p = x + rj * unit(psi + scan.angles[j]);
    if (carrying && (p - object_centre).norm() < rho + params_.safety_carried_margin &&
        (p - object_centre).dot(x - object_centre) > 0.0) {
      own.ranges[j] = rmax;
      continue;
    }
    hits[j] = p;
    gaps[j] = std::max(params_.rebase_gap, 2.5 * rj * dtheta);
  }
  // The disks are inflated by safety_margin: the rebased chords between returns lie inside a
  // convex obstacle's surface, and the scan is noisy.
  const double margin = params_.safety_margin;
  if (radius_ + rho + margin >= rmax) return 0.0;
  // Contact (within the scan noise, and within the margin) reads as touching: the filter then
  // lets the body move only so that its clearance to every return does not decrease.
  LocalFreeSpaceOptions contact;
  contact.contact_tolerance = params_.contact_tolerance + margin;
  const auto lf_robot = LocalFreeSpace::fromScan(o.pose, own, radius_ + margin, contact);
  if (lf_robot.empty()) return 0.0;
  std::optional<LocalFreeSpace> lf_object;
  if (carrying) {
    Scan at_object;
    bool full_turn = true;
    at_object.angles = virtualAngles(scan, full_turn);
    at_object.range_max = rmax;
    at_object.range_cutoff = 0.0;
    at_object.ranges = rebaseReturns(hits, gaps, object_centre, psi, at_object.angles, rmax, full_turn);
    lf_object = LocalFreeSpace::fromScan(geometry::Pose2{object_centre, psi}, at_object, rho + margin, contact);
    if (lf_object->empty()) return 0.0;
  }
  // (reconstruction) The familiar polygons and the boundary are known exactly: the filter keeps
  // both disks clear of them by their own geometry too, not only at the returns. A scan samples
  // a doorway jamb's corner only between two rays (about 4 cm apart at 0.8 m), and the carried
  // object was pushed into one it never had a return from (issue 10, generated rooms-hard).
  // Where a disk starts closer than its radius + margin, its clearance may only grow.
  std::vector<const Polygon*> known;
  if (params_.safety_familiar) {
    const auto set = std::atomic_load(&maps_);
    const double reach = offset + rho + margin + (std::abs(v) + std::abs(omega) * offset) * params_.safety_horizon;
    if (set)
      for (const auto& poly : set->familiar)
        if (geometry::signedDistance(poly, x) <= reach) known.push_back(&poly);
  }
  auto knownClearance = [&](const Vec2& p) {
    double c = -geometry::signedDistance(workspace_, p);
    for (const Polygon* poly : known) c = std::min(c, geometry::signedDistance(*poly, p));
    return c;
  };
  // (reconstruction) A convex corner of an unknown obstacle that points at the body between two
  // rays has no return of its own: the chord between the two returns lies inside the obstacle,
  // and the corner stands out of it by up to half the chord (a right angle), about 1.3 cm at
  // 0.55 m with 101 rays over 270 degrees. Turning in place with a carried object beside such
  // a corner, each return's clearance grew while the object ran into the corner (issue 10, the
  // bar's pick-hard 41 under --guide none: 358 steps in contact with a rock). Where two returns
  // on either side of the chord continue straight edges, the edges' lines meet at the corner
  // itself; such corners count like the familiar geometry below (a disk within its radius +
  // margin of one may only get farther).
  std::vector<Vec2> corners;
  if (params_.safety_corners)
    corners = scanCorners(hits, gaps, x, psi, scan.angles, dtheta,
                          scan.angles.back() - scan.angles.front() + 1.5 * dtheta >= 2.0 * M_PI);
  const double corner_reach =
      offset + rho + margin + (std::abs(v) + std::abs(omega) * offset) * params_.safety_horizon;
  // Corners of the familiar polygons and the boundary are checked by their exact geometry
  // below: one reconstructed within its own error (a ray spacing and a half) of them is theirs.
  corners.erase(std::remove_if(corners.begin(), corners.end(),
                               [&](const Vec2& c) {
                                 return (c - x).norm() > corner_reach ||
                                        (params_.safety_familiar &&
                                         knownClearance(c) < margin + 1.5 * (c - x).norm() * dtheta);
                               }),
                corners.end());
  auto cornerClearance = [&](const Vec2& p, double body) {
    double c = std::numeric_limits<double>::infinity();
    for (const auto& k : corners) c = std::min(c, (k - p).norm() - body);
    return c;
  };
  const double robot_corner_start = cornerClearance(x, radius_);
  const double object_corner_start = carrying ? cornerClearance(object_centre, rho) : 0.0;
  const double robot_start = params_.safety_familiar ? knownClearance(x) : 0.0;
  const double object_start = params_.safety_familiar && carrying ? knownClearance(object_centre) : 0.0;
  auto keepsClear = [&](double start, double now, double need) {
    return now >= std::min(start, need) - 1e-9;
  };
  const double horizon = params_.safety_horizon;
  const int samples = params_.safety_samples;
  auto safe = [&](double s) {
    const double vs = s * v;
    const double ws = s * omega;
    for (int i = 1; i <= samples; ++i) {
      const double t = horizon * static_cast<double>(i) / samples;
      // Exact unicycle arc from (x, psi).
      const double psi_t = psi + ws * t;
      Vec2 x_t;
      if (std::abs(ws * t) < 1e-9) {
        x_t = x + vs * t * unit(psi);
      } else {
        x_t = x + (vs / ws) * Vec2(std::sin(psi_t) - std::sin(psi), std::cos(psi) - std::cos(psi_t));
      }
      if ((x_t - x).norm() > 1e-12 && !geometry::contains(lf_robot.polygon(), x_t)) return false;
      if (params_.safety_familiar && !keepsClear(robot_start, knownClearance(x_t), radius_ + margin)) return false;
      if (!corners.empty() && !keepsClear(robot_corner_start, cornerClearance(x_t, radius_), margin)) return false;
      if (lf_object) {
        const Vec2 c_t = x_t + offset * unit(psi_t);
        if ((c_t - object_centre).norm() > 1e-12 && !geometry::contains(lf_object->polygon(), c_t)) return false;
        if (params_.safety_familiar && !keepsClear(object_start, knownClearance(c_t), rho + margin)) return false;
        if (!corners.empty() && !keepsClear(object_corner_start, cornerClearance(c_t, rho), margin)) return false;
      }
    }
    return true;
  };
  if (safe(1.0)) return 1.0;
  double lo = 0.0;
  double hi = 1.0;
  for (int it = 0; it < 14; ++it) {
    const double mid = 0.5 * (lo + hi);
    (safe(mid) ? lo : hi) = mid;
  }
  return lo;
}

// DriveMode::kTurn: the unicycle law of reactive.md §1 with its linear goal held at x (v = 0)
// and the target as angular goal, ω = k_ω θ with the gain scaled so that |ω| <= 0.6 ω_max as
// in §3 step 7. No free space is needed: a disk turning about its centre sweeps no new area.
Command ReactiveController::stepTurn(const Observation& o) const {
  Command c;
  const Vec2 d = o.target - o.pose.position;
  c.model_position = o.pose.position;
  c.model_target = o.target;
  if (d.squaredNorm() == 0.0) return c;
  const double theta = std::atan2(d.y(), d.x()) - o.pose.psi;
  const double th = geometry::wrapAngle(theta);
  double kw = params_.controller.k_omega;
  if (th != 0.0) kw = std::min(kw, 0.6 * params_.omega_max / std::abs(th));
  c.omega = std::clamp(kw * th, -params_.omega_max, params_.omega_max);
  c.model_omega = c.omega;
  return c;
}

// §3: the bare robot, unicycle law in model space pulled back with Dh and D²h.
Command ReactiveController::stepUnicycle(const Observation& o, const DiffeoMap& map) const {
  const auto& cp = params_.controller;
  const Vec2 x = o.pose.position;
  const double psi = o.pose.psi;
  const Vec2 e = unit(psi);
  const Scan& scan = o.scan;
  const double rmax = scan.range_max;
  Command cmd;

  // 2. Mask rays ending inside a dilated familiar polygon (those obstacles live in h).
  const std::size_t n = scan.ranges.size();
  std::vector<double> ranges(n);
  std::vector<Vec2> hits(n, Vec2(std::nan(""), std::nan("")));
  std::vector<double> gaps(n);
  const double dtheta = (scan.angles.back() - scan.angles.front()) / static_cast<double>(n - 1);
  double physical_nearest = rmax;  // of the unknown returns, from x
  for (std::size_t j = 0; j < n; ++j) {
    const double rj = scan.ranges[j];
    ranges[j] = (std::isnan(rj) || rj < scan.range_cutoff) ? rmax : std::min(rj, rmax);
    if (ranges[j] >= rmax) continue;
    const Vec2 p = x + ranges[j] * unit(psi + scan.angles[j]);
    if (map.insideObstacle(p)) {
      ranges[j] = rmax;
      ++cmd.masked_rays;
      continue;
    }
    hits[j] = p;
    gaps[j] = std::max(params_.rebase_gap, 2.5 * ranges[j] * dtheta);
    physical_nearest = std::min(physical_nearest, ranges[j]);
  }
  // Unknown returns inside a collar move with h (reconstruction; h is the identity elsewhere).
  bool hits_moved = false;
  if (params_.map_unknown_returns) {
    for (auto& p : hits) {
      if (std::isnan(p.x())) continue;
      const Vec2 hp = map.map(p);
      if ((hp - p).norm() > 1e-12) hits_moved = true;
      p = hp;
    }
  }

  // 3. h(x), Dh(x), D²h(x); model heading φ = angle of Dh e_ψ.
  const auto ev = map.evaluate(x, 2);
  cmd.det_Dh = ev.Dh.determinant();
  cmd.model_position = ev.h;
  if (!ev.valid || map.insideObstacle(x) || !(cmd.det_Dh > 0.0)) {
    cmd.status = CommandStatus::kInsideObstacle;
    return cmd;
  }
  const Vec2 a = ev.Dh * e;
  const double phi = std::atan2(a.y(), a.x());
  const Vec2 y = ev.h;
  const Vec2 ystar = map.map(o.target);
  cmd.model_target = ystar;

  // 4. Virtual scan at (h(x), φ): real unknown-obstacle returns rebased to the model pose
  // (h is the identity near them), per-ray min with the model disks and the walls.
  Scan virt;
  bool full_turn = true;
  virt.angles = virtualAngles(scan, full_turn);
  virt.range_max = rmax;
  virt.range_cutoff = 0.0;
  const bool identity_here = full_turn && !hits_moved && (y - x).norm() < 1e-12 &&
                             std::abs(geometry::wrapAngle(phi - psi)) < 1e-12;
  virt.ranges = identity_here
                    ? ranges
                    : rebaseReturns(hits, gaps, y, phi, virt.angles, rmax, full_turn);
  if (params_.floor_model_returns) floorReturns(virt, std::min(radius_, physical_nearest));
  addModelObstacles(virt, map, y, phi, params_.model_disks_are_dilated ? radius_ : 0.0);

  // 5. LF in model space, goals, model commands.
  LocalFreeSpaceOptions lf_options;
  lf_options.contact_tolerance = params_.contact_tolerance;
  const auto lf = LocalFreeSpace::fromScan(geometry::Pose2{y, phi}, virt, radius_, lf_options);
  noteNearest(cmd, virt);
  if (lf.empty()) {
    cmd.status = CommandStatus::kBlocked;
    return cmd;
  }
  const auto goals = unicycleGoals(lf, phi, ystar, params_.angular_goal);
  const Vec2 ephi = unit(phi);
  const Vec2 ephi_perp(-ephi.y(), ephi.x());
  const double tV = std::max(0.0, ephi.dot(goals.linear - y));
  const Vec2 da = goals.angular - y;
  const double theta = da.squaredNorm() > 0.0 ? std::atan2(ephi_perp.dot(da), ephi.dot(da)) : 0.0;

  // 6-7. Pull back with gain scaling: v = v̂/‖a‖, ω = (ω̂ - v b)/(det Dh/‖a‖²),
  // b = (a1 c2 - a2 c1)/‖a‖², c_m = e_ψᵀ ∇²h_m e_ψ.
  const double na2 = a.squaredNorm();
  const double na = std::sqrt(na2);
  const double g = cmd.det_Dh / na2;
  const double c1 = e.dot(ev.D2h[0] * e);
  const double c2 = e.dot(ev.D2h[1] * e);
  const double b = (a.x() * c2 - a.y() * c1) / na2;
  double kv = cp.k_v;
  if (tV > 0.0) kv = std::min(kv, params_.v_max * na / tV);
  if (tV * std::abs(b) > 0.0) kv = std::min(kv, 0.4 * params_.omega_max * g * na / (tV * std::abs(b)));
  double kw = cp.k_omega;
  if (std::abs(theta) > 0.0) kw = std::min(kw, 0.6 * params_.omega_max * g / std::abs(theta));
  const double v_hat = kv * tV;
  const double w_hat = kw * theta;
  double v = v_hat / na;
  double w = (w_hat - v * b) / g;
  // Backstop only: the scaled gains already respect the limits.
  v = std::clamp(v, 0.0, params_.v_max);
  w = std::clamp(w, -params_.omega_max, params_.omega_max);
  cmd.v = v;
  cmd.omega = w;
  cmd.model_velocity = v_hat * ephi;
  cmd.model_omega = w_hat;
  return cmd;
}

// §4: robot + gripped disk object as one disk of radius r + ρ centred at x_c = x + ρ e_ψ,
// fully actuated law for x_c, mapped back through T(ψ)⁻¹.
Command ReactiveController::stepCarrying(const Observation& o, const DiffeoMap& map,
                                         double rho) const {
  const auto& cp = params_.controller;
  const Vec2 x = o.pose.position;
  const double psi = o.pose.psi;
  const Vec2 e = unit(psi);
  const Vec2 eperp(-e.y(), e.x());
  const double body = carriedBodyRadius(rho);
  const Vec2 xc = x + rho * e;
  const Vec2 object_centre = x + (radius_ + rho) * e;
  const Scan& scan = o.scan;
  const double rmax = scan.range_max;
  const std::size_t n = scan.ranges.size();
  const double dtheta = (scan.angles.back() - scan.angles.front()) / static_cast<double>(n - 1);
  Command cmd;

  // Mask rays that see the carried object or a dilated familiar polygon.
  std::vector<Vec2> hits(n, Vec2(std::nan(""), std::nan("")));
  std::vector<double> gaps(n, params_.rebase_gap);
  double physical_nearest = rmax;  // of the unknown returns, from x_c
  for (std::size_t j = 0; j < n; ++j) {
    const double rj = scan.ranges[j];
    if (std::isnan(rj) || rj < scan.range_cutoff || rj >= rmax) continue;
    const Vec2 p = x + rj * unit(psi + scan.angles[j]);
    if ((p - object_centre).norm() <= rho + params_.carried_mask_margin || map.insideObstacle(p)) {
      ++cmd.masked_rays;
      continue;
    }
    hits[j] = params_.map_unknown_returns ? map.map(p) : p;  // see stepUnicycle
    gaps[j] = std::max(params_.rebase_gap, 2.5 * rj * dtheta);
    physical_nearest = std::min(physical_nearest, (p - xc).norm());
  }
  const auto ev = map.evaluate(xc, 1);
  cmd.det_Dh = ev.Dh.determinant();
  cmd.model_position = ev.h;
  if (!ev.valid || map.insideObstacle(xc) || !(cmd.det_Dh > 0.0)) {
    cmd.status = CommandStatus::kInsideObstacle;
    return cmd;
  }
  const Vec2 y = ev.h;
  const Vec2 ystar = map.map(o.target);
  cmd.model_target = ystar;

  // The scan is taken at x, the body is centred at x_c: rebase the returns to h(x_c).
  Scan virt;
  bool full_turn = true;
  virt.angles = virtualAngles(scan, full_turn);
  virt.range_max = rmax;
  virt.range_cutoff = 0.0;
  virt.ranges = rebaseReturns(hits, gaps, y, psi, virt.angles, rmax, full_turn);
  if (params_.floor_model_returns) floorReturns(virt, std::min(body, physical_nearest));
  addModelObstacles(virt, map, y, psi, params_.model_disks_are_dilated ? body : 0.0);
  if (body >= rmax) {
    throw std::invalid_argument("ReactiveController::step: body radius r + rho exceeds the scan range");
  }
  LocalFreeSpaceOptions lf_options;
  lf_options.contact_tolerance = params_.contact_tolerance;
  const auto lf = LocalFreeSpace::fromScan(geometry::Pose2{y, psi}, virt, body, lf_options);
  noteNearest(cmd, virt);
  if (lf.empty()) {
    cmd.status = CommandStatus::kBlocked;
    return cmd;
  }
  // Fully actuated law in model space (unclipped: scaling happens on (v, ω) below).
  const Vec2 u_hat = -cp.k_v * (y - lf.project(ystar));
  const Vec2 uc = ev.Dh.partialPivLu().solve(u_hat);
  double v = e.dot(uc);
  double w = eperp.dot(uc) / rho;
  // A positive scalar on the whole field keeps its direction and the guarantees.
  double s = 1.0;
  if (std::abs(v) > params_.v_max) s = std::min(s, params_.v_max / std::abs(v));
  if (std::abs(w) > params_.omega_max) s = std::min(s, params_.omega_max / std::abs(w));
  cmd.v = s * v;
  cmd.omega = s * w;
  cmd.model_velocity = s * u_hat;
  return cmd;
}

}  // namespace rimp::reactive

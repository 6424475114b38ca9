#include "rimp/reactive/belief_tracker.hpp"

#include "rimp/estimation/kalman.hpp"
#include "rimp/estimation/negative_information.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rimp::reactive {
namespace {

Eigen::Matrix2d rotation(double psi) {
  Eigen::Matrix2d r;
  r << std::cos(psi), -std::sin(psi), std::sin(psi), std::cos(psi);
  return r;
}

}  // namespace

MissPolicy MissPolicy::fromSettings(const scenario::ExecutorSettings& s, const scenario::SensorSpec& sensor) {
  MissPolicy p;
  p.enabled = s.negative_information;
  p.p_detect = s.miss_detection_probability;
  p.viewpoint_spacing = s.miss_viewpoint_spacing;
  p.fov = sensor.fov;
  p.widening = s.miss_widening;
  p.max_widenings = s.max_miss_widenings;
  return p;
}

BeliefTracker::BeliefTracker(const scenario::Knowledge& knowledge, double held_covariance, MissPolicy misses)
    : robot_radius_(knowledge.robot.radius), eps_(knowledge.thresholds.eps), held_covariance_(held_covariance),
      misses_(misses) {
  for (const auto& o : knowledge.objects) {
    ObjectBeliefState b;
    b.id = o.id;
    b.radius = o.radius;
    b.mean = o.mean;
    b.covariance = o.covariance;
    b.localized = o.covariance.determinant() <= eps_;
    beliefs_.push_back(b);
  }
}

const ObjectBeliefState* BeliefTracker::belief(int id) const {
  for (const auto& b : beliefs_)
    if (b.id == id) return &b;
  return nullptr;
}

void BeliefTracker::setTaskRegion(int id, const std::string& region) {
  for (auto& b : beliefs_)
    if (b.id == id) b.task_region = region;
}

void BeliefTracker::restoreBeliefs(const std::vector<ObjectBeliefState>& beliefs, double held_drift) {
  history_.clear();  // the restored beliefs hold whatever misses were applied before
  const double drift2 = held_drift * held_drift;
  for (const auto& r : beliefs)
    for (auto& b : beliefs_) {
      if (b.id != r.id) continue;
      const double radius = b.radius;  // the scenario's, not the state file's
      b = r;
      b.radius = radius;
      if (b.held && held_drift > 0.0) {
        // Still in the gripper (the next update pins it again) or set down since the save,
        // anywhere within held_drift of the mean: readings then pull it to where it is. (A held
        // belief's covariance is the gripper's isotropic pin; the widened one is isotropic too.)
        b.covariance = Eigen::Matrix2d::Identity() * std::max(drift2, b.covariance.diagonal().maxCoeff());
        b.localized = b.covariance.determinant() <= eps_;
      }
    }
}

bool BeliefTracker::update(const geometry::Pose2& pose, int held_object, const std::vector<CameraReading>& camera) {
  bool changed = false;
  const Vec2 ahead(std::cos(pose.psi), std::sin(pose.psi));
  for (auto& b : beliefs_) {
    const bool held = held_object == b.id;
    if (held) {
      b.mean = pose.position + (robot_radius_ + b.radius) * ahead;
      b.covariance = Eigen::Matrix2d::Identity() * held_covariance_;
      changed = changed || !b.held;
      b.held = true;
      b.localized = true;
    } else if (b.held) {
      // Released by the robot: it lies where the gripper left it (paper, Remark 1).
      b.held = false;
      b.placed = true;
      changed = true;
    }
  }
  const Eigen::Matrix2d rot = rotation(pose.psi);
  for (const auto& reading : camera) {
    for (auto& b : beliefs_) {
      if (b.id != reading.object_id || b.held) continue;
      // y = Rot(psi)^T (p - x) + v  <=>  z = x + Rot(psi) y = p + Rot(psi) v: a direct reading
      // of p with noise Rot R Rot^T (M = I in world coordinates).
      const Vec2 z = pose.position + rot * reading.y;
      const Eigen::Matrix2d Rz = rot * reading.R * rot.transpose();
      const Vec2 innovation = z - b.mean;
      estimation::josephUpdate(b.covariance, Eigen::Matrix2d::Identity(), Rz, &b.mean, &innovation);
      history_.erase(b.id);  // the misses so far are part of this posterior now
      b.localized = b.covariance.determinant() <= eps_;
      changed = true;
    }
  }
  return changed;
}

bool FreeSpace::contains(const Vec2& p) const {
  if (boundary.size() >= 3 && !geometry::contains(boundary, p)) return false;
  for (const auto& o : obstacles)
    if (geometry::contains(o, p)) return false;
  for (const auto& d : taken)
    if ((p - d.center).norm() < d.radius) return false;
  return true;
}

Vec2 FreeSpace::nearestFree(const Vec2& p, double radius) const {
  const auto out_of = [&](const Polygon& polygon, const Vec2& q) {
    // From q (inside the obstacle, or outside the boundary) to the nearest edge point, and on by
    // the radius: the disk then touches that edge from the free side.
    Vec2 best = q;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < polygon.size(); ++k) {
      const Vec2 c = geometry::closestPointOnSegment(polygon[k], polygon[(k + 1) % polygon.size()], q);
      if ((c - q).norm() < best_d) {
        best_d = (c - q).norm();
        best = c;
      }
    }
    return best_d > 0.0 ? Vec2(best + radius * (best - q) / best_d) : best;
  };
  Vec2 q = p;
  if (boundary.size() >= 3 && !geometry::contains(boundary, q)) q = out_of(boundary, q);
  for (const auto& o : obstacles)
    if (geometry::contains(o, q)) q = out_of(o, q);
  for (const auto& d : taken) {
    const Vec2 away = q - d.center;
    if (away.norm() >= d.radius) continue;
    // Radially out, a millimetre past the rim (any way out of the centre itself).
    const Vec2 e = away.norm() > 0.0 ? Vec2(away.normalized()) : Vec2(1.0, 0.0);
    q = d.center + (d.radius + 1e-3) * e;
  }
  return q;
}

MissResult BeliefTracker::missed(const geometry::Pose2& viewpoint, int object, std::function<bool(const Vec2&)> visible,
                                 const FreeSpace& space) {
  MissResult r;
  const auto skip = [&r](std::string why) {
    r.why = std::move(why);
    return r;
  };
  ObjectBeliefState* b = nullptr;
  for (auto& x : beliefs_)
    if (x.id == object) b = &x;
  if (!misses_.enabled) return skip("negative information is off");
  if (b == nullptr) return skip("no such object");
  if (b->held || b->placed) return skip("held or placed by the robot");
  // A localized object was seen; not seeing it again says more about the view (an occluder the
  // map does not have yet) than about where it is.
  if (b->localized) return skip("localized");
  r.mean_before = r.mean_after = b->mean;
  r.det_before = r.det_after = b->covariance.determinant();
  MissHistory& h = history_[object];
  // Once per viewpoint. Misses from one viewpoint are not independent: with p_d = 1 a second one
  // is the same indicator likelihood again and adds nothing; with p_d < 1, what made the camera
  // miss from a pose (an occluder, the light) makes it miss from that pose again. Viewpoints
  // apart by the spacing, or facing half a field of view apart, see other regions along other
  // lines of sight: their misses are treated as independent.
  const bool full_view = misses_.fov >= 2.0 * M_PI;
  for (const auto& v : h.views) {
    const bool near = (v.position - viewpoint.position).norm() < misses_.viewpoint_spacing;
    const bool same_way = full_view || std::abs(geometry::wrapAngle(v.psi - viewpoint.psi)) < 0.5 * misses_.fov;
    if (near && same_way) return skip("a miss from this viewpoint was counted at " + geometry::toString(v.position));
  }
  if (estimation::missedDetectionUpdate(b->mean, b->covariance, visible, misses_.p_detect).seen_mass < 1e-6)
    return skip("the view held none of the belief");
  // The misses since the last reading are applied together to the belief they started from:
  // prior x prod_j (1 - p_d 1_Vj), moment-matched once. Truncating the moment-matched Gaussian
  // again at each miss (assumed-density filtering) would let the regions already seen leak back
  // into it, and a later plan return to look there again. What the object cannot be in (walls,
  // outside the workspace) is ruled out with them: prior knowledge, not evidence, but the
  // truncation must not push the mean there.
  if (h.views.empty()) {
    h.mean = b->mean;
    h.covariance = b->covariance;
  }
  h.views.push_back(viewpoint);
  h.seen.push_back(std::move(visible));
  const double keep = 1.0 - misses_.p_detect;
  const auto kept = [&](const Vec2& p) {
    if (!space.contains(p)) return 0.0;
    double k = 1.0;
    for (const auto& v : h.seen)
      if (v(p)) k *= keep;
    return k;
  };
  Eigen::Matrix2d base = h.covariance;
  auto u = estimation::weightedMissUpdate(h.mean, base, kept);
  // The views held (almost) all of the belief and saw nothing: the prior was overconfident (the
  // object lies in its tails, or elsewhere). The truncation would keep only what the grid cannot
  // resolve, so the belief is widened around its mean first: the search widens.
  constexpr double kAllOfIt = 0.999;  // missedDetectionUpdate's default max_mass
  const auto all_seen = [&](const estimation::MissUpdate& x) { return x.seen_mass > kAllOfIt * (1.0 - keep); };
  while (all_seen(u) && r.widenings < misses_.max_widenings) {
    base *= misses_.widening * misses_.widening;
    ++r.widenings;
    u = estimation::weightedMissUpdate(h.mean, base, kept);
  }
  h.covariance = base;  // a widened prior stays widened for the misses to come
  r.seen_mass = u.seen_mass;
  const bool truncated = u.changed && !all_seen(u);
  if (!truncated && r.widenings == 0) {
    h.views.pop_back();
    h.seen.pop_back();
    return skip("the views held all of the belief (no widening allowed)");
  }
  Eigen::Matrix2d cov = truncated ? u.covariance : base;
  // Only a reading localizes: a sliver of the prior left outside the view is not a located object.
  const double det = cov.determinant();
  if (det <= eps_) cov *= std::sqrt(eps_ * (1.0 + 1e-6) / std::max(det, 1e-300));
  // The moment-matched mean of what is left can lie where a view saw nothing (views over the
  // middle of the belief leave a ring around them, whose mean is its hole): a plan around that
  // mean looks there again, and a request from x* repeats itself (an object drawn two sigma
  // from its prior mean, a short range). The belief is then centred
  // on the most probable point left, where the next plan looks; its covariance stays the
  // moment-matched one, so the planner still searches around it.
  Vec2 centre = truncated ? u.mean : h.mean;
  if (truncated && kept(centre) < 1.0) {
    centre = u.mode;
    r.at_mode = true;
  }
  b->mean = space.nearestFree(centre, b->radius);
  b->covariance = cov;
  b->localized = false;
  r.applied = true;
  r.mean_after = b->mean;
  r.det_after = cov.determinant();
  return r;
}

}  // namespace rimp::reactive

#include "rimp/reactive/belief_tracker.hpp"

#include "rimp/estimation/kalman.hpp"

#include <cmath>

namespace rimp::reactive {
namespace {

Eigen::Matrix2d rotation(double psi) {
  Eigen::Matrix2d r;
  r << std::cos(psi), -std::sin(psi), std::sin(psi), std::cos(psi);
  return r;
}

}  // namespace

BeliefTracker::BeliefTracker(const scenario::Knowledge& knowledge, double held_covariance)
    : robot_radius_(knowledge.robot.radius), eps_(knowledge.thresholds.eps), held_covariance_(held_covariance) {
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

void BeliefTracker::restoreBeliefs(const std::vector<ObjectBeliefState>& beliefs) {
  for (const auto& r : beliefs)
    for (auto& b : beliefs_) {
      if (b.id != r.id) continue;
      const double radius = b.radius;  // the scenario's, not the state file's
      b = r;
      b.radius = radius;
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
      b.localized = b.covariance.determinant() <= eps_;
      changed = true;
    }
  }
  return changed;
}

}  // namespace rimp::reactive

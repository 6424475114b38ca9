// The online belief (paper §V): one Kalman filter per object, updated with every camera reading;
// the held object rides in the gripper; a released one is remembered where it was set down
// (paper, Remark 1).
#pragma once

#include "rimp/reactive/execution_types.hpp"
#include "rimp/scenario/scenario.hpp"

#include <string>
#include <vector>

namespace rimp::reactive {

/// What the reactive controller knows of one object (the online belief).
struct ObjectBeliefState {
  int id{0};
  double radius{0.0};
  Vec2 mean{0.0, 0.0};
  Eigen::Matrix2d covariance{Eigen::Matrix2d::Identity()};
  bool localized{false};  ///< det covariance <= eps
  bool held{false};
  bool placed{false};     ///< released by the robot: position remembered (paper Remark 1)
  /// The region the task's last ReleaseObject put it in, empty when none (never released by a
  /// task action, or grasped by one since). Fix mode's own releases leave it alone: an object
  /// with a task region stands where the task wants it, and Fix mode avoids moving it.
  std::string task_region;
};

class BeliefTracker {
 public:
  /// Starts from the scenario's priors. held_covariance: the held object's covariance (times I).
  BeliefTracker(const scenario::Knowledge& knowledge, double held_covariance);

  /// One step: the held object follows the gripper, each reading updates its object's filter.
  /// Returns whether any belief changed.
  bool update(const geometry::Pose2& pose, int held_object, const std::vector<CameraReading>& camera);

  const std::vector<ObjectBeliefState>& beliefs() const { return beliefs_; }
  const ObjectBeliefState* belief(int id) const;
  /// Records the task's release of `id` in `region` (empty: a task grasp took it out again).
  void setTaskRegion(int id, const std::string& region);
  /// Replaces the beliefs (a restarted process resuming); objects not listed keep theirs.
  void restoreBeliefs(const std::vector<ObjectBeliefState>& beliefs);

 private:
  double robot_radius_;
  double eps_;
  double held_covariance_;
  std::vector<ObjectBeliefState> beliefs_;
};

}  // namespace rimp::reactive

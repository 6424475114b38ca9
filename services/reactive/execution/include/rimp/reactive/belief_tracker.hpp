// The online belief (paper §V): one Kalman filter per object, updated with every camera reading;
// the held object rides in the gripper; a released one is remembered where it was set down
// (paper, Remark 1). Negative information (ours, issue 10): a viewpoint that should have seen an
// object and did not removes what it saw from that object's belief (missed()).
#pragma once

#include "rimp/reactive/execution_types.hpp"
#include "rimp/scenario/scenario.hpp"

#include <functional>
#include <map>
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

/// How a miss updates a belief (the executor section's negative_information keys).
struct MissPolicy {
  bool enabled{true};
  double p_detect{1.0};           ///< chance an object in view is measured
  double viewpoint_spacing{0.5};  ///< [m] a new viewpoint lies this far from every earlier one...
  double fov{2.0 * M_PI};         ///< [rad] ...or faces at least half the camera's field of view away
  double widening{2.0};           ///< sigma factor when the view held all of the belief
  int max_widenings{3};
  static MissPolicy fromSettings(const scenario::ExecutorSettings& settings, const scenario::SensorSpec& sensor);
};

/// Where an object can be: inside the boundary (none: anywhere) and outside every obstacle.
struct FreeSpace {
  Polygon boundary;
  std::vector<Polygon> obstacles;
  /// Disks the object's centre cannot enter: other objects where they are known to stand, each
  /// of their radius plus the object's own (two objects do not overlap).
  std::vector<geometry::Disk> taken;
  bool contains(const Vec2& p) const;
  /// p, or when it lies outside the free space the nearest point a disk of `radius` around it
  /// clears the wall it was in, or just outside the taken disk it was in (one pass over
  /// boundary, obstacles and taken disks).
  Vec2 nearestFree(const Vec2& p, double radius) const;
};

/// What one miss did to a belief, with the values (logged by the caller).
struct MissResult {
  bool applied{false};     ///< the belief changed
  std::string why;         ///< why it was not applied (empty when it was)
  double seen_mass{0.0};   ///< belief mass the view held (after widening), times p_d
  int widenings{0};
  bool at_mode{false};     ///< the moment-matched mean lay where a view saw nothing: centred on the mode
  Vec2 mean_before{0.0, 0.0}, mean_after{0.0, 0.0};
  double det_before{0.0}, det_after{0.0};
};

class BeliefTracker {
 public:
  /// Starts from the scenario's priors. held_covariance: the held object's covariance (times I).
  BeliefTracker(const scenario::Knowledge& knowledge, double held_covariance, MissPolicy misses = {});

  /// One step: the held object follows the gripper, each reading updates its object's filter.
  /// Returns whether any belief changed.
  bool update(const geometry::Pose2& pose, int held_object, const std::vector<CameraReading>& camera);

  /// The camera looked from `viewpoint` and did not see `object`; `visible` is what it saw (the
  /// planner's sensor model over the map known now). The belief becomes the moment-matched
  /// Gaussian of prior x (1 - p_d 1_V) (estimation::missedDetectionUpdate). Applied at most once
  /// per viewpoint (see the policy), never to a held, placed or localized object, and never so
  /// that the object becomes localized: only a reading localizes an object.
  /// `space`: where an object can be at all (the workspace less the familiar polygons); what lies
  /// outside it is removed with the miss, and a moment-matched mean that falls outside it (mass
  /// left on both sides of a wall) is moved to the nearest point where the object fits. A
  /// moment-matched mean that a counted view saw, or that lies outside `space` (a ring left
  /// around the views: its mean is in the hole), is replaced by the most probable point left
  /// (MissUpdate::mode; MissResult::at_mode), so the next plan looks where the object can be.
  /// All misses since the object's last reading are applied together to the belief of then
  /// (`visible` is kept for that: it must own what it needs).
  MissResult missed(const geometry::Pose2& viewpoint, int object, std::function<bool(const Vec2&)> visible,
                    const FreeSpace& space = {});

  const std::vector<ObjectBeliefState>& beliefs() const { return beliefs_; }
  const ObjectBeliefState* belief(int id) const;
  /// Records the task's release of `id` in `region` (empty: a task grasp took it out again).
  void setTaskRegion(int id, const std::string& region);
  /// Replaces the beliefs (a restarted process resuming); objects not listed keep theirs.
  /// held_drift [m]: how far the gripper can have carried a held object between the save and
  /// the kill. A belief saved "held" keeps its last carried mean, but its covariance is widened
  /// to at least held_drift^2 I: if the release was applied after the save, the object stands up
  /// to that far from the mean, and with the gripper's pinned covariance no reading could move
  /// it there (a restarted controller grasped at a stale mean and was refused for good).
  void restoreBeliefs(const std::vector<ObjectBeliefState>& beliefs, double held_drift = 0.0);

 private:
  double robot_radius_;
  double eps_;
  double held_covariance_;
  MissPolicy misses_;
  std::vector<ObjectBeliefState> beliefs_;
  /// Per object, the misses since its last reading: the belief they started from, the views.
  struct MissHistory {
    Vec2 mean{0.0, 0.0};
    Eigen::Matrix2d covariance{Eigen::Matrix2d::Identity()};
    std::vector<geometry::Pose2> views;
    std::vector<std::function<bool(const Vec2&)>> seen;
  };
  std::map<int, MissHistory> history_;
};

}  // namespace rimp::reactive

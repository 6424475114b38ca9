// Small worlds for the executor's unit tests, written here (not shipped scenarios): a 10 m
// square, one known wall, two objects and a region; the Fix-mode world (three objects, two
// regions); and synthetic scans of straight segments.
#pragma once

#include "rimp/reactive/execution_types.hpp"
#include "rimp/reactive/local_free_space.hpp"
#include "rimp/scenario/scenario.hpp"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace rimp::test {

inline std::string worldYaml(const std::string& extra = "") {
  return R"(
robot: {radius: 0.25, v_max: 0.4, omega_max: 1.0, initial_pose: [1.0, 1.0, 0.0]}
sensor: {range: 3.0, rays: 101}
workspace:
  boundary: [[0, 0], [10, 0], [10, 10], [0, 10]]
  known:
    - {name: wall, vertices: [[5, 0], [5.4, 0], [5.4, 6], [5, 6]]}
regions:
  - {name: r1, polygon: [[7.5, 1], [9, 1], [9, 2.5], [7.5, 2.5]]}
objects:
  - {id: 1, radius: 0.2, prior: {mean: [2, 7], covariance: [[0.4, 0], [0, 0.4]]}}
  - {id: 2, radius: 0.2, prior: {mean: [8.25, 1.75], covariance: [[1e-4, 0], [0, 1e-4]]}}
task: F(grasp_1 && F release_1_r1)
truth:
  objects: [{id: 1, position: [2, 7]}, {id: 2, position: [8.25, 1.75]}]
)" + extra;
}

inline scenario::Knowledge world(const std::string& extra = "") {
  return scenario::parseKnowledge(worldYaml(extra), "world.yaml");
}

// The Fix-mode world: three objects and two regions (r1 holds two objects side by side, r2 only
// one); object 1 is the carried one, object 2 stands on r1's centre, object 3 at `third`.
inline scenario::Knowledge fixModeWorld(const std::string& third) {
  return scenario::parseKnowledge(R"(
robot: {radius: 0.25, v_max: 0.4, omega_max: 1.0, initial_pose: [1.0, 1.0, 0.0]}
sensor: {range: 3.0, rays: 101}
workspace:
  boundary: [[0, 0], [10, 0], [10, 10], [0, 10]]
regions:
  - {name: r1, polygon: [[2.2, 2.2], [3.8, 2.2], [3.8, 3.0], [2.2, 3.0]]}
  - {name: r2, polygon: [[7.8, 7.8], [8.3, 7.8], [8.3, 8.3], [7.8, 8.3]]}
objects:
  - {id: 1, radius: 0.2, prior: {mean: [5, 5], covariance: [[1e-6, 0], [0, 1e-6]]}}
  - {id: 2, radius: 0.2, prior: {mean: [3.0, 2.6], covariance: [[1e-6, 0], [0, 1e-6]]}}
  - {id: 3, radius: 0.2, prior: {mean: )" + third + R"(, covariance: [[1e-6, 0], [0, 1e-6]]}}
task: F(grasp_1 && F release_1_r2)
truth:
  objects: [{id: 1, position: [5, 5]}, {id: 2, position: [3.0, 2.6]}, {id: 3, position: )" + third + R"(}]
)",
                                        "fixmode.yaml");
}

using Segment = std::pair<geometry::Vec2, geometry::Vec2>;

/// A full-turn scan of 101 rays from `pose` that sees the segments only.
inline reactive::Scan scanOf(const geometry::Pose2& pose, const std::vector<Segment>& segs, double rmax = 3.0) {
  reactive::Scan s;
  s.range_max = rmax;
  for (int i = 0; i < 101; ++i) {
    const double angle = -M_PI + 2.0 * M_PI * (i + 0.5) / 101.0;
    const geometry::Vec2 d(std::cos(pose.psi + angle), std::sin(pose.psi + angle));
    double range = rmax;
    for (const auto& [a, b] : segs) {
      const geometry::Vec2 e = b - a;
      const double den = d.x() * e.y() - d.y() * e.x();
      if (std::abs(den) < 1e-12) continue;
      const geometry::Vec2 w = a - pose.position;
      const double t = (w.x() * e.y() - w.y() * e.x()) / den;
      const double u = (w.x() * d.y() - w.y() * d.x()) / den;
      if (t > 0.0 && u >= 0.0 && u <= 1.0) range = std::min(range, t);
    }
    s.angles.push_back(angle);
    s.ranges.push_back(range);
  }
  return s;
}

/// One step's input at `pose` with `held` in the gripper at time t; its scan sees nothing.
inline reactive::StepInput inputAt(const geometry::Pose2& pose, int held = 0, double t = 0.0) {
  reactive::StepInput in;
  in.time = t;
  in.pose = pose;
  in.held_object = held;
  in.scan = scanOf(pose, {});
  return in;
}

}  // namespace rimp::test

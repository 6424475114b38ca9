// Scenarios built in code for the simulator tests (independent of the YAML loader).
#pragma once

#include "rimp/scenario/scenario.hpp"

#include <cmath>
#include <string>

namespace rimp::sim::test {

using geometry::Polygon;
using geometry::Vec2;

/// An empty axis-aligned rectangular room [0, width] x [0, height]; robot of radius 0.25 at
/// `start`, full-circle sensor of range 3 with 101 rays, noise-free scanner, 5 % camera noise.
inline scenario::ScenarioWithTruth room(double width = 10.0, double height = 10.0,
                                        Vec2 start = {2.0, 5.0}, double psi = 0.0) {
  scenario::ScenarioWithTruth s;
  auto& k = s.knowledge;
  k.name = "sim-test";
  k.robot.radius = 0.25;
  k.robot.v_max = 0.4;
  k.robot.omega_max = 1.0;
  k.robot.initial_pose.position = start;
  k.robot.initial_pose.psi = psi;
  k.sensor.range = 3.0;
  k.sensor.fov = 2.0 * M_PI;
  k.sensor.rays = 101;
  k.sensor.noise_fraction = 0.05;
  k.sensor.noise_floor = 0.01;
  k.sensor.scan_noise_std = 0.0;
  k.workspace.boundary = {{0.0, 0.0}, {width, 0.0}, {width, height}, {0.0, height}};
  k.sim.dt = 0.05;
  return s;
}

inline Polygon square(Vec2 centre, double half) {
  return {centre + Vec2(-half, -half), centre + Vec2(half, -half), centre + Vec2(half, half),
          centre + Vec2(-half, half)};
}

/// The familiar L-shaped polygon of the closed-loop reference run (non-convex).
inline Polygon lShape() { return {{4, 2}, {7, 2}, {7, 3}, {5, 3}, {5, 6}, {4, 6}}; }

inline void addObject(scenario::ScenarioWithTruth& s, int id, double radius, Vec2 truth) {
  scenario::ObjectPrior prior;
  prior.id = id;
  prior.radius = radius;
  prior.mean = truth;
  s.knowledge.objects.push_back(prior);
  s.truth.object_positions.emplace_back(id, truth);
}

inline void addKnown(scenario::ScenarioWithTruth& s, const std::string& name, Polygon polygon) {
  s.knowledge.workspace.known.push_back({name, std::move(polygon)});
}

inline void addRecognizable(scenario::ScenarioWithTruth& s, const std::string& name,
                            Polygon polygon) {
  s.truth.recognizable.push_back({name, std::move(polygon)});
}

inline void addUnknownDisk(scenario::ScenarioWithTruth& s, const std::string& name, Vec2 centre,
                           double radius) {
  scenario::UnknownObstacle u;
  u.name = name;
  u.is_disk = true;
  u.disk = {centre, radius};
  s.truth.unknown_obstacles.push_back(u);
}

inline void addUnknownPolygon(scenario::ScenarioWithTruth& s, const std::string& name,
                              Polygon polygon) {
  scenario::UnknownObstacle u;
  u.name = name;
  u.polygon = std::move(polygon);
  s.truth.unknown_obstacles.push_back(u);
}

}  // namespace rimp::sim::test

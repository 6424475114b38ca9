#include "rimp/sim/simulator.hpp"

#include "rimp/sim/unicycle.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

namespace rimp::sim {
namespace {

using geometry::Vec2;

constexpr double kTwoPi = 2.0 * M_PI;

// SplitMix64 finalizer: decorrelates (seed, step, stream) before seeding a generator.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// One generator per (seed, step, sensor): sensor noise of step k does not depend on how often
// or in which order the sensors were read.
enum Stream : std::uint64_t { kScanStream = 1, kCameraStream = 2 };
std::mt19937_64 streamGenerator(std::uint64_t seed, std::uint64_t step, Stream stream) {
  return std::mt19937_64(mix(mix(mix(seed) ^ step) ^ stream));
}

std::string fmt(double value) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.4g", value);
  return buffer;
}

void require(bool ok, const std::string& field, const std::string& why) {
  if (!ok) throw std::invalid_argument("simulator: " + field + ": " + why);
}

Vec2 heading(double psi) { return {std::cos(psi), std::sin(psi)}; }

nlohmann::json finiteOrNull(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json poseJson(const Pose2& pose) {
  return {{"x", pose.position.x()}, {"y", pose.position.y()}, {"psi", pose.psi}};
}

}  // namespace

const char* toString(GripperState state) {
  return state == GripperState::Holding ? "holding" : "open";
}

const char* toString(GripperAction action) {
  return action == GripperAction::Release ? "release" : "grasp";
}

Simulator::Simulator(const scenario::ScenarioWithTruth& scenario)
    : Simulator(scenario, scenario.knowledge.sim.seed) {}

Simulator::Simulator(const scenario::ScenarioWithTruth& scenario, std::uint64_t seed)
    : knowledge_(scenario.knowledge), world_(scenario, kContactTolerance), seed_(seed) {
  const auto& robot = knowledge_.robot;
  const auto& sensor = knowledge_.sensor;
  const auto& sim = knowledge_.sim;
  const auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  const auto nonNegative = [](double x) { return std::isfinite(x) && x >= 0.0; };
  require(positive(sim.dt), "sim.dt", "must be a positive number of seconds, got " + fmt(sim.dt));
  require(robot.radius > kContactTolerance && std::isfinite(robot.radius), "robot.radius",
          "must be positive, got " + fmt(robot.radius));
  require(nonNegative(robot.v_max), "robot.v_max", "must be >= 0, got " + fmt(robot.v_max));
  require(nonNegative(robot.omega_max), "robot.omega_max",
          "must be >= 0, got " + fmt(robot.omega_max));
  require(positive(sensor.range), "sensor.range", "must be positive, got " + fmt(sensor.range));
  require(positive(sensor.fov), "sensor.fov", "must be positive, got " + fmt(sensor.fov));
  require(sensor.rays >= 1, "sensor.rays", "must be at least 1, got " + std::to_string(sensor.rays));
  require(nonNegative(sensor.noise_fraction), "sensor.noise_fraction",
          "must be >= 0, got " + fmt(sensor.noise_fraction));
  require(nonNegative(sensor.noise_floor), "sensor.noise_floor",
          "must be >= 0, got " + fmt(sensor.noise_floor));
  require(nonNegative(sensor.scan_noise_std), "sensor.scan_noise_std",
          "must be >= 0, got " + fmt(sensor.scan_noise_std));
  require(nonNegative(sim.grasp_tolerance), "sim.grasp_tolerance",
          "must be >= 0, got " + fmt(sim.grasp_tolerance));
  require(nonNegative(sim.grasp_facing), "sim.grasp_facing",
          "must be >= 0, got " + fmt(sim.grasp_facing));
  require(robot.initial_pose.position.allFinite() && std::isfinite(robot.initial_pose.psi),
          "robot.initial_pose", "must be finite");

  pose_ = robot.initial_pose;
  pose_.psi = geometry::wrapAngle(pose_.psi);
  if (const auto hit = world_.collision(Disk{pose_.position, robot.radius}, {}))
    throw std::invalid_argument("simulator: robot.initial_pose " + geometry::toString(pose_.position) +
                                ": the robot (radius " + fmt(robot.radius) + ") collides with " +
                                world_.describe(*hit));
  for (int id : world_.objectIds()) {
    const Disk disk{world_.objectPosition(id), world_.objectRadius(id)};
    Exclusions self;
    self.objects = {id};
    if (const auto hit = world_.collision(disk, self))
      throw std::invalid_argument("simulator: truth.object_positions: object " + std::to_string(id) +
                                  " at " + geometry::toString(disk.center) + " (radius " +
                                  fmt(disk.radius) + ") overlaps " + world_.describe(*hit));
    if ((disk.center - pose_.position).norm() < disk.radius + robot.radius - kContactTolerance)
      throw std::invalid_argument("simulator: truth.object_positions: object " + std::to_string(id) +
                                  " at " + geometry::toString(disk.center) +
                                  " overlaps the robot's initial pose");
  }
  is_recognized_.assign(world_.recognizableCount(), false);
  recordClearance();
  updateRecognition();
}

CommandResult Simulator::setCommand(double v, double omega) {
  ++summary_.commands;
  CommandResult result;
  if (!std::isfinite(v) || !std::isfinite(omega)) {
    ++summary_.refused_commands;
    result.refused = true;
    result.reason = "refused non-finite command (v = " + fmt(v) + ", omega = " + fmt(omega) +
                    "): zero applied";
  } else {
    const double v_max = knowledge_.robot.v_max;
    const double omega_max = knowledge_.robot.omega_max;
    result.v = std::clamp(v, -v_max, v_max);
    result.omega = std::clamp(omega, -omega_max, omega_max);
    if (result.v != v || result.omega != omega) {
      ++summary_.clamped_commands;
      result.clamped = true;
      result.reason = "clamped (v = " + fmt(v) + ", omega = " + fmt(omega) + ") to (" +
                      fmt(result.v) + ", " + fmt(result.omega) + ") by v_max = " + fmt(v_max) +
                      ", omega_max = " + fmt(omega_max);
    }
  }
  v_cmd_ = result.v;
  omega_cmd_ = result.omega;
  return result;
}

Simulator::Bodies Simulator::bodiesAt(const Pose2& pose) const {
  Bodies bodies;
  const double r = knowledge_.robot.radius;
  bodies.robot = Disk{pose.position, r};
  if (held_ != 0) {
    const double rho = world_.objectRadius(held_);
    bodies.held = Disk{pose.position + (r + rho) * heading(pose.psi), rho};
  }
  return bodies;
}

std::optional<std::pair<std::string, ObstacleRef>> Simulator::collisionAt(const Pose2& pose) const {
  const Bodies bodies = bodiesAt(pose);
  Exclusions excluded;
  if (held_ != 0) excluded.objects = {held_};
  if (const auto hit = world_.collision(bodies.robot, excluded))
    return std::make_pair(std::string("robot"), *hit);
  if (bodies.held) {
    if (const auto hit = world_.collision(*bodies.held, excluded))
      return std::make_pair("held object " + std::to_string(held_), *hit);
  }
  return std::nullopt;
}

BodyClearance Simulator::clearanceAt(const Pose2& pose) const {
  const Bodies bodies = bodiesAt(pose);
  Exclusions excluded;
  if (held_ != 0) excluded.objects = {held_};
  BodyClearance c = world_.clearance(bodies.robot, excluded);
  if (bodies.held) {
    const BodyClearance h = world_.clearance(*bodies.held, excluded);
    if (h.overall < c.overall) {
      c.overall = h.overall;
      c.overall_with = h.overall_with;
    }
    if (h.obstacles < c.obstacles) {
      c.obstacles = h.obstacles;
      c.obstacles_with = h.obstacles_with;
    }
  }
  return c;
}

BodyClearance Simulator::currentClearance() const { return clearanceAt(pose_); }

void Simulator::recordClearance() {
  const BodyClearance c = clearanceAt(pose_);
  const double t = static_cast<double>(k_) * knowledge_.sim.dt;
  if (c.overall < summary_.min_clearance) {
    summary_.min_clearance = c.overall;
    summary_.min_clearance_with = c.overall_with ? world_.describe(*c.overall_with) : "";
    summary_.min_clearance_time = t;
  }
  if (c.obstacles < summary_.min_obstacle_clearance) {
    summary_.min_obstacle_clearance = c.obstacles;
    summary_.min_obstacle_clearance_with = c.obstacles_with ? world_.describe(*c.obstacles_with) : "";
    summary_.min_obstacle_clearance_time = t;
  }
}

StepReport Simulator::step() {
  const double dt = knowledge_.sim.dt;
  const double v = v_cmd_;
  const double omega = omega_cmd_;
  const Pose2 start = pose_;
  StepReport report;

  // Largest distance a body centre moves this step; the disks are round, so centre motion
  // bounds the motion of every point that matters for contact.
  double travel = std::abs(v) * dt;
  if (held_ != 0)
    travel += (knowledge_.robot.radius + world_.objectRadius(held_)) * std::abs(omega) * dt;
  const int checks = std::max(1, static_cast<int>(std::ceil(travel / kCollisionCheckSpacing)));
  for (int j = 1; j <= checks; ++j) {
    const double fraction = static_cast<double>(j) / checks;
    const Pose2 pose = j == checks ? integrateUnicycle(start, v, omega, dt)
                                   : integrateUnicycle(start, v, omega, fraction * dt);
    if (const auto hit = collisionAt(pose)) {
      report.collision = true;
      report.body = hit->first;
      report.with = world_.describe(hit->second);
      break;
    }
  }

  if (report.collision) {
    ++summary_.collisions;
    if (summary_.collision_events.size() < kMaxStoredEvents)
      summary_.collision_events.push_back(
          {static_cast<double>(k_) * dt, k_, report.body, report.with, start, v, omega});
    v_applied_ = 0.0;
    omega_applied_ = 0.0;
  } else {
    pose_ = integrateUnicycle(start, v, omega, dt);
    summary_.path_length += std::abs(v) * dt;
    v_applied_ = v;
    omega_applied_ = omega;
    if (held_ != 0) world_.setObjectPosition(held_, bodiesAt(pose_).held->center);
  }
  ++k_;
  summary_.steps = k_;
  summary_.sim_time = static_cast<double>(k_) * dt;
  recordClearance();
  updateRecognition();
  return report;
}

RobotState Simulator::robotState() const {
  RobotState state;
  state.time = static_cast<double>(k_) * knowledge_.sim.dt;
  state.step = k_;
  state.pose = pose_;
  state.v = v_applied_;
  state.omega = omega_applied_;
  state.gripper = held_ != 0 ? GripperState::Holding : GripperState::Open;
  state.held_object = held_;
  return state;
}

bool Simulator::inFieldOfView(double bearing) const {
  const double fov = knowledge_.sensor.fov;
  return fov >= kTwoPi - 1e-9 || std::abs(geometry::wrapAngle(bearing)) <= 0.5 * fov + 1e-12;
}

void Simulator::scanAngles(double& angle_min, double& angle_increment) const {
  const auto& sensor = knowledge_.sensor;
  const int n = sensor.rays;
  if (sensor.fov >= kTwoPi - 1e-9) {
    // Full circle: n rays 2 pi / n apart, symmetric about the heading (one ray straight ahead
    // when n is odd), without repeating -pi at +pi.
    angle_increment = kTwoPi / n;
    angle_min = -0.5 * (n - 1) * angle_increment;
  } else if (n == 1) {
    angle_min = 0.0;
    angle_increment = 0.0;
  } else {
    angle_min = -0.5 * sensor.fov;
    angle_increment = sensor.fov / (n - 1);
  }
}

LaserScan Simulator::scan() const {
  const auto& sensor = knowledge_.sensor;
  LaserScan scan;
  scan.time = static_cast<double>(k_) * knowledge_.sim.dt;
  scan.step = k_;
  scan.pose = pose_;
  scan.range_max = sensor.range;
  const int n = sensor.rays;
  scanAngles(scan.angle_min, scan.angle_increment);
  Exclusions excluded;
  if (held_ != 0) excluded.objects = {held_};
  auto rng = streamGenerator(seed_, k_, kScanStream);
  std::normal_distribution<double> noise(0.0, 1.0);
  scan.angles.resize(static_cast<std::size_t>(n));
  scan.ranges.resize(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const double angle = scan.angle_min + j * scan.angle_increment;
    const RayHit hit =
        world_.castRay(pose_.position, heading(pose_.psi + angle), sensor.range, excluded);
    const double e = noise(rng);  // drawn for every ray so rays keep their noise stream
    double range = hit.range;
    if (hit.what && sensor.scan_noise_std > 0.0)
      range = std::clamp(range + sensor.scan_noise_std * e, 0.0, sensor.range);
    scan.angles[static_cast<std::size_t>(j)] = angle;
    scan.ranges[static_cast<std::size_t>(j)] = range;
  }
  return scan;
}

std::vector<ObjectMeasurement> Simulator::cameraMeasurements() const {
  const auto& sensor = knowledge_.sensor;
  auto rng = streamGenerator(seed_, k_, kCameraStream);
  std::normal_distribution<double> noise(0.0, 1.0);
  const Eigen::Matrix2d rot_t =
      Eigen::Rotation2Dd(pose_.psi).toRotationMatrix().transpose();  // Rot(psi)^T
  std::vector<ObjectMeasurement> out;
  for (int id : world_.objectIds()) {
    // Two draws per object whether or not it is seen, so one object's visibility does not shift
    // the noise of the others.
    const Vec2 n(noise(rng), noise(rng));
    if (id == held_) continue;
    const Vec2 p = world_.objectPosition(id);
    const Vec2 q = rot_t * (p - pose_.position);  // true position in the robot frame
    const double d = q.norm();
    if (d > sensor.range) continue;
    if (!inFieldOfView(std::atan2(q.y(), q.x()))) continue;
    Exclusions excluded;
    excluded.objects = {id};
    if (held_ != 0) excluded.objects.push_back(held_);
    if (!world_.segmentFree(pose_.position, p, excluded)) continue;
    ObjectMeasurement m;
    m.object_id = id;
    if (sensor.per_axis_noise) {
      const Vec2 sigma = (sensor.noise_fraction * q.cwiseAbs()).cwiseMax(sensor.noise_floor);
      m.covariance = sigma.cwiseProduct(sigma).asDiagonal();
      m.y = q + sigma.cwiseProduct(n);
    } else {
      // sigma_i = max(sigma_min, 0.05 |p_i - x|), R_i = sigma_i^2 I (informative.md section 1).
      const double sigma = std::max(sensor.noise_floor, sensor.noise_fraction * d);
      m.covariance = sigma * sigma * Eigen::Matrix2d::Identity();
      m.y = q + sigma * n;
    }
    out.push_back(m);
  }
  return out;
}

void Simulator::updateRecognition() {
  if (world_.recognizableCount() == 0) return;
  const auto& sensor = knowledge_.sensor;
  Exclusions excluded;
  if (held_ != 0) excluded.objects = {held_};
  std::vector<bool> seen(world_.recognizableCount(), false);
  // Any noise-free scan ray that ends on the polygon.
  double angle_min = 0.0, angle_increment = 0.0;
  scanAngles(angle_min, angle_increment);
  for (int j = 0; j < sensor.rays; ++j) {
    const double angle = angle_min + j * angle_increment;
    const RayHit hit =
        world_.castRay(pose_.position, heading(pose_.psi + angle), sensor.range, excluded);
    if (hit.what && hit.what->kind == ObstacleKind::Recognizable)
      seen[static_cast<std::size_t>(hit.what->index)] = true;
  }
  for (std::size_t i = 0; i < seen.size(); ++i) {
    if (is_recognized_[i]) continue;
    const auto& polygon = world_.recognizable(i).vertices;
    if (!seen[i]) {
      // Its nearest point, seen directly (catches a polygon that falls between rays).
      Vec2 nearest = polygon.front();
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t e = 0; e < polygon.size(); ++e) {
        const Vec2 q = geometry::closestPointOnSegment(polygon[e], polygon[(e + 1) % polygon.size()],
                                                       pose_.position);
        const double d = (q - pose_.position).norm();
        if (d < best) {
          best = d;
          nearest = q;
        }
      }
      const Vec2 rel = nearest - pose_.position;
      if (best <= sensor.range && inFieldOfView(std::atan2(rel.y(), rel.x()) - pose_.psi)) {
        Exclusions self = excluded;
        self.obstacle = ObstacleRef{ObstacleKind::Recognizable, static_cast<int>(i)};
        seen[i] = world_.segmentFree(pose_.position, nearest, self);
      }
    }
    if (!seen[i]) continue;
    is_recognized_[i] = true;
    const double t = static_cast<double>(k_) * knowledge_.sim.dt;
    recognized_.push_back({world_.recognizable(i).name, polygon, t, k_});
    summary_.recognized.push_back(world_.recognizable(i).name);
  }
}

std::vector<RecognizedPolygon> Simulator::newlyRecognized() const {
  std::vector<RecognizedPolygon> out;
  for (const auto& r : recognized_)
    if (r.step == k_) out.push_back(r);
  return out;
}

GripperResult Simulator::grip(const GripperRequest& request) {
  GripperResult result;
  result.action = request.action;
  result.object_id = request.object_id;
  result.time = static_cast<double>(k_) * knowledge_.sim.dt;
  result.step = k_;
  const int id = request.object_id;
  const auto refuse = [&](const std::string& why) {
    result.reason = why;
    if (request.action == GripperAction::Release)
      ++summary_.refused_releases;
    else
      ++summary_.refused_grasps;
    summary_.gripper_events.push_back(result);
    return result;
  };

  if (request.action == GripperAction::Grasp) {
    if (held_ != 0)
      return refuse("grasp " + std::to_string(id) + " refused: already holding object " +
                    std::to_string(held_));
    if (!world_.hasObject(id))
      return refuse("grasp " + std::to_string(id) + " refused: no object with id " +
                    std::to_string(id));
    const double r = knowledge_.robot.radius;
    const double rho = world_.objectRadius(id);
    const Vec2 to_object = world_.objectPosition(id) - pose_.position;
    const double gap = to_object.norm() - r - rho;
    const double tolerance = knowledge_.sim.grasp_tolerance;
    if (gap > tolerance)
      return refuse("grasp " + std::to_string(id) + " refused: not touching (gap " + fmt(gap) +
                    " m > grasp_tolerance " + fmt(tolerance) + " m)");
    const double bearing =
        geometry::wrapAngle(std::atan2(to_object.y(), to_object.x()) - pose_.psi);
    const double facing = knowledge_.sim.grasp_facing;
    if (std::abs(bearing) > facing)
      return refuse("grasp " + std::to_string(id) + " refused: not facing it (|bearing| " +
                    fmt(std::abs(bearing)) + " rad > grasp_facing " + fmt(facing) + " rad)");
    const Disk snapped{pose_.position + (r + rho) * heading(pose_.psi), rho};
    Exclusions self;
    self.objects = {id};
    if (const auto hit = world_.collision(snapped, self))
      return refuse("grasp " + std::to_string(id) + " refused: held at " +
                    geometry::toString(snapped.center) + " it would collide with " +
                    world_.describe(*hit));
    held_ = id;
    world_.setObjectPosition(id, snapped.center);
    ++summary_.grasps;
  } else if (request.action == GripperAction::Release) {
    if (held_ != id)
      return refuse("release " + std::to_string(id) + " refused: not holding it (" +
                    (held_ == 0 ? std::string("holding nothing")
                                : "holding object " + std::to_string(held_)) +
                    ")");
    held_ = 0;  // the object stays where it is held
    ++summary_.releases;
  } else {
    return refuse("unknown gripper action " + std::to_string(static_cast<int>(request.action)));
  }
  result.success = true;
  summary_.gripper_events.push_back(result);
  recordClearance();
  return result;
}

bool Simulator::timeLimitReached() const {
  return static_cast<double>(k_) * knowledge_.sim.dt >= knowledge_.sim.time_limit;
}

Summary Simulator::summary() const {
  Summary s = summary_;
  s.steps = k_;
  s.sim_time = static_cast<double>(k_) * knowledge_.sim.dt;
  s.fcl_fallbacks = world_.fclFallbacks() + restored_fcl_fallbacks_;
  return s;
}

nlohmann::json Simulator::summaryJson() const {
  const Summary s = summary();
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : s.collision_events)
    events.push_back({{"time", e.time},
                      {"step", e.step},
                      {"body", e.body},
                      {"with", e.with},
                      {"pose", poseJson(e.pose)},
                      {"v", e.v},
                      {"omega", e.omega}});
  nlohmann::json gripper = nlohmann::json::array();
  for (const auto& g : s.gripper_events)
    gripper.push_back({{"time", g.time},
                       {"step", g.step},
                       {"action", toString(g.action)},
                       {"object", g.object_id},
                       {"success", g.success},
                       {"reason", g.reason}});
  return {
      {"steps", s.steps},
      {"sim_time", s.sim_time},
      {"path_length", s.path_length},
      {"final_pose", poseJson(pose_)},
      {"collisions",
       {{"count", s.collisions},
        {"events", events},
        {"events_truncated", s.collisions > s.collision_events.size()}}},
      {"min_clearance",
       {{"value", finiteOrNull(s.min_clearance)},
        {"with", s.min_clearance_with},
        {"time", s.min_clearance_time}}},
      {"min_obstacle_clearance",
       {{"value", finiteOrNull(s.min_obstacle_clearance)},
        {"with", s.min_obstacle_clearance_with},
        {"time", s.min_obstacle_clearance_time}}},
      {"commands",
       {{"received", s.commands}, {"refused", s.refused_commands}, {"clamped", s.clamped_commands}}},
      {"gripper",
       {{"grasps", s.grasps},
        {"refused_grasps", s.refused_grasps},
        {"releases", s.releases},
        {"refused_releases", s.refused_releases},
        {"events", gripper}}},
      {"recognized_polygons", s.recognized},
      {"contact_tolerance", world_.contactTolerance()},
      {"fcl_fallbacks", s.fcl_fallbacks},
  };
}

geometry::Vec2 Simulator::objectTruePosition(int id) const { return world_.objectPosition(id); }

}  // namespace rimp::sim

#include "rimp/sim/to_msg.hpp"

#include "rimp/dds/convert.hpp"

namespace rimp::sim {

namespace rd = rimp::dds;

msg::SimClock clockMsg(const Simulator& sim, const BundleContext& context) {
  const auto s = sim.robotState();
  msg::SimClock clock;
  clock.step(s.step);
  clock.time(s.time);
  clock.dt(sim.knowledge().sim.dt);
  clock.mode(context.mode);
  clock.world(context.world);
  return clock;
}

msg::RobotState stateMsg(const Simulator& sim) {
  const auto s = sim.robotState();
  msg::RobotState state;
  state.step(s.step);
  state.pose(rd::toMsg(s.pose));
  state.v(s.v);
  state.omega(s.omega);
  state.gripper(s.gripper == GripperState::Holding ? msg::GRIPPER_CLOSED : msg::GRIPPER_OPEN);
  state.held_object(s.held_object);
  state.collisions(static_cast<uint32_t>(sim.collisionCount()));
  return state;
}

msg::LaserScan scanMsg(const Simulator& sim) {
  const auto scan = sim.scan();
  msg::LaserScan m;
  m.step(scan.step);
  m.pose(rd::toMsg(scan.pose));
  m.angle_min(static_cast<float>(scan.angle_min));
  m.angle_increment(static_cast<float>(scan.angle_increment));
  m.range_max(static_cast<float>(scan.range_max));
  m.ranges().assign(scan.ranges.begin(), scan.ranges.end());
  return m;
}

msg::ObjectMeasurements objectsMsg(const Simulator& sim) {
  const auto s = sim.robotState();
  msg::ObjectMeasurements objects;
  objects.step(s.step);
  objects.pose(rd::toMsg(s.pose));
  for (const auto& y : sim.cameraMeasurements()) {
    msg::ObjectMeasurement om;
    om.object_id(y.object_id);
    om.y(rd::toMsg(y.y));
    om.covariance(rd::toRowMajor(y.covariance));
    objects.measurements().push_back(om);
  }
  return objects;
}

msg::ObstacleDetections obstaclesMsg(const Simulator& sim) {
  msg::ObstacleDetections obstacles;
  obstacles.step(sim.robotState().step);
  for (const auto& p : sim.recognizedPolygons()) obstacles.polygons().push_back(rd::toMsg(p.vertices, p.name));
  return obstacles;
}

msg::SensorBundle bundleMsg(const Simulator& sim, const BundleContext& context) {
  msg::SensorBundle b;
  b.step(sim.robotState().step);
  b.clock(clockMsg(sim, context));
  b.state(stateMsg(sim));
  b.scan(scanMsg(sim));
  b.objects(objectsMsg(sim));
  b.obstacles(obstaclesMsg(sim));
  return b;
}

}  // namespace rimp::sim

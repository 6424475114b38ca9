// The topic table of ARCHITECTURE.md in one place: name, message type and QoS kind.
#pragma once

#include "Common.h"
#include "CommonPubSubTypes.h"
#include "Plan.h"
#include "PlanPubSubTypes.h"
#include "Robot.h"
#include "RobotPubSubTypes.h"
#include "Sensors.h"
#include "SensorsPubSubTypes.h"
#include "Task.h"
#include "TaskPubSubTypes.h"

#include <string>

namespace rimp::dds {

/// QoS kinds, each a pair of named profiles in deploy/dds/qos.xml.
enum class QosKind { Command, State, Belief, Status };

const char* toString(QosKind kind);

/// Message type -> generated TypeSupport, for the typed publish/subscribe templates.
template <class T>
struct MessageTraits;

#define RIMP_DDS_MESSAGE(Name)                               \
  template <>                                                \
  struct MessageTraits<::rimp::msg::Name> {                  \
    using PubSubType = ::rimp::msg::Name##PubSubType;        \
    static constexpr const char* kName = #Name;              \
  };

RIMP_DDS_MESSAGE(RobotState)
RIMP_DDS_MESSAGE(VelocityCommand)
RIMP_DDS_MESSAGE(GripperCommand)
RIMP_DDS_MESSAGE(GripperResult)
RIMP_DDS_MESSAGE(LaserScan)
RIMP_DDS_MESSAGE(ObjectMeasurements)
RIMP_DDS_MESSAGE(ObstacleDetections)
RIMP_DDS_MESSAGE(SimClock)
RIMP_DDS_MESSAGE(SensorBundle)
RIMP_DDS_MESSAGE(SymbolicAction)
RIMP_DDS_MESSAGE(ActionResult)
RIMP_DDS_MESSAGE(TaskStatus)
RIMP_DDS_MESSAGE(PlanRequest)
RIMP_DDS_MESSAGE(WaypointBundle)
RIMP_DDS_MESSAGE(ObjectBelief)
RIMP_DDS_MESSAGE(MapUpdate)
RIMP_DDS_MESSAGE(NodeStatus)
#undef RIMP_DDS_MESSAGE

/// A topic of the contract: its name and QoS kind, tied to its message type.
template <class T>
struct Topic {
  using Message = T;
  const char* name;
  QosKind kind;
};

namespace topics {
inline constexpr Topic<msg::RobotState> kRobotState{"rt/rimp/robot/state", QosKind::State};
inline constexpr Topic<msg::VelocityCommand> kCmdVel{"rt/rimp/robot/cmd_vel", QosKind::State};
inline constexpr Topic<msg::GripperCommand> kGripper{"rt/rimp/robot/gripper", QosKind::Command};
inline constexpr Topic<msg::GripperResult> kGripperResult{"rt/rimp/robot/gripper_result",
                                                          QosKind::Command};
inline constexpr Topic<msg::LaserScan> kScan{"rt/rimp/sensor/scan", QosKind::State};
inline constexpr Topic<msg::ObjectMeasurements> kObjects{"rt/rimp/sensor/objects", QosKind::State};
inline constexpr Topic<msg::ObstacleDetections> kObstacles{"rt/rimp/sensor/obstacles",
                                                           QosKind::State};
inline constexpr Topic<msg::SimClock> kClock{"rt/rimp/sim/clock", QosKind::State};
/// Step k's clock, state and sensors in one sample: what every rimp process reads.
inline constexpr Topic<msg::SensorBundle> kSensorBundle{"rt/rimp/sensor/bundle", QosKind::State};
inline constexpr Topic<msg::SymbolicAction> kAction{"rt/rimp/task/action", QosKind::Command};
inline constexpr Topic<msg::ActionResult> kResult{"rt/rimp/task/result", QosKind::Command};
inline constexpr Topic<msg::TaskStatus> kTaskStatus{"rt/rimp/task/status", QosKind::Command};
inline constexpr Topic<msg::PlanRequest> kPlanRequest{"rt/rimp/plan/request", QosKind::Command};
inline constexpr Topic<msg::WaypointBundle> kWaypoints{"rt/rimp/plan/waypoints", QosKind::Command};
inline constexpr Topic<msg::ObjectBelief> kBelief{"rt/rimp/belief", QosKind::Belief};
inline constexpr Topic<msg::MapUpdate> kMap{"rt/rimp/map", QosKind::Command};
inline constexpr Topic<msg::NodeStatus> kNodeStatus{"rt/rimp/node/status", QosKind::Status};
}  // namespace topics

/// The command topics that have exactly one writer in a run (ARCHITECTURE.md's table): a
/// reader that matches a second writer on one of them logs an error (Node does).
inline bool singleWriterTopic(const std::string& name) {
  for (const char* t : {topics::kCmdVel.name, topics::kGripper.name, topics::kAction.name, topics::kResult.name,
                        topics::kPlanRequest.name, topics::kWaypoints.name}) {
    if (name == t) return true;
  }
  return false;
}

/// The topics whose messages are also parts of every SensorBundle. rimp-sim writes them only
/// while a reader is matched, so a recorder records the bundle instead and leaves them alone.
inline bool partOfSensorBundle(const std::string& name) {
  for (const char* t : {topics::kRobotState.name, topics::kScan.name, topics::kObjects.name, topics::kObstacles.name,
                        topics::kClock.name}) {
    if (name == t) return true;
  }
  return false;
}

/// Calls f(topic) for every topic of the contract (tools that handle all of them: echo, record).
template <class F>
void forEachTopic(F&& f) {
  f(topics::kRobotState);
  f(topics::kCmdVel);
  f(topics::kGripper);
  f(topics::kGripperResult);
  f(topics::kScan);
  f(topics::kObjects);
  f(topics::kObstacles);
  f(topics::kClock);
  f(topics::kSensorBundle);
  f(topics::kAction);
  f(topics::kResult);
  f(topics::kTaskStatus);
  f(topics::kPlanRequest);
  f(topics::kWaypoints);
  f(topics::kBelief);
  f(topics::kMap);
  f(topics::kNodeStatus);
}

}  // namespace rimp::dds

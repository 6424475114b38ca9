// Every message of the contract as JSON (for `rimp echo`, recordings and logs). Field names
// are the IDL member names; enums are written as their IDL names. Strings that are not valid
// UTF-8 (a peer may send any bytes) have each offending byte replaced by U+FFFD, so the JSON
// always dumps; NaN and infinities are written as null.
#pragma once

#include "rimp/dds/topics.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace rimp::dds {

/// `s` with every byte that is not part of a valid UTF-8 sequence replaced by U+FFFD.
std::string validUtf8(const std::string& s);

nlohmann::json toJson(const msg::Header& m);
nlohmann::json toJson(const msg::Point2& m);
nlohmann::json toJson(const msg::Pose2& m);
nlohmann::json toJson(const msg::Polygon& m);
nlohmann::json toJson(const msg::Disk& m);
nlohmann::json toJson(const msg::MapSnapshot& m);
nlohmann::json toJson(const msg::RobotState& m);
nlohmann::json toJson(const msg::VelocityCommand& m);
nlohmann::json toJson(const msg::GripperCommand& m);
nlohmann::json toJson(const msg::GripperResult& m);
nlohmann::json toJson(const msg::LaserScan& m);
nlohmann::json toJson(const msg::ObjectMeasurements& m);
nlohmann::json toJson(const msg::ObstacleDetections& m);
nlohmann::json toJson(const msg::SimClock& m);
nlohmann::json toJson(const msg::SensorBundle& m);
nlohmann::json toJson(const msg::SymbolicAction& m);
nlohmann::json toJson(const msg::ActionResult& m);
nlohmann::json toJson(const msg::TaskStatus& m);
nlohmann::json toJson(const msg::PlanRequest& m);
nlohmann::json toJson(const msg::WaypointBundle& m);
nlohmann::json toJson(const msg::ObjectBelief& m);
nlohmann::json toJson(const msg::MapUpdate& m);
nlohmann::json toJson(const msg::NodeStatus& m);

const char* toString(msg::GripperState v);
const char* toString(msg::GripperAction v);
const char* toString(msg::ClockMode v);
const char* toString(msg::ActionKind v);
const char* toString(msg::ActionOutcome v);
const char* toString(msg::FailureReason v);
const char* toString(msg::TaskPhase v);
const char* toString(msg::NodeState v);
const char* toString(msg::PlanReason v);
const char* toString(msg::PlanOutcome v);

}  // namespace rimp::dds

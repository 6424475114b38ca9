// rimp-reactive's DDS edge: messages <-> the action executor's plain types, in one place.
#pragma once

#include "rimp/dds/topics.hpp"
#include "rimp/reactive/action_executor.hpp"

#include <optional>
#include <string>

namespace rimp::reactive_app {

/// Empty when the action can be executed; otherwise why not (unknown object or region, ...).
std::string checkAction(const msg::SymbolicAction& m, const scenario::Knowledge& knowledge);
reactive::Action fromMsg(const msg::SymbolicAction& m);

plan::PlanResult fromMsg(const msg::WaypointBundle& m);

reactive::StepInput stepInput(const msg::RobotState& state, const msg::LaserScan* scan,
                              const msg::ObjectMeasurements* objects, const msg::ObstacleDetections* obstacles);

msg::PlanRequest toMsg(const reactive::PlanRequestOut& r);
msg::GripperCommand toMsg(const reactive::GripperRequestOut& g);
msg::ActionResult toMsg(const reactive::ActionOutcome& o);
msg::ObjectBelief toMsg(const reactive::ObjectBeliefState& b);
msg::MapUpdate toMsg(const plan::PlanningMap& map, std::uint64_t revision);

}  // namespace rimp::reactive_app

// rimp-informative's DDS edge: PlanRequest / WaypointBundle <-> the planner's plain types.
#pragma once

#include "rimp/dds/topics.hpp"
#include "rimp/informative/plan_request.hpp"

#include <string>

namespace rimp::informative_app {

/// The request as the planner takes it; the scenario supplies what the message does not carry
/// (sensor, eps, planner parameters). Malformed content (NaN, non-SPD, degenerate polygons) is
/// left for informative::validateRequest to name.
informative::PlanRequest fromMsg(const msg::PlanRequest& m, const scenario::Knowledge& knowledge);

/// `setup_seconds`: the planner's set-up time of this request (InformativePlanner::lastSetupSeconds).
msg::WaypointBundle toMsg(std::uint64_t request_id, int object_id, const informative::PlanResult& result,
                          double setup_seconds = 0.0);

/// The map of a MapUpdate as the planner's collision map takes it.
informative::PlanningMap fromMsg(const msg::MapSnapshot& m);

}  // namespace rimp::informative_app

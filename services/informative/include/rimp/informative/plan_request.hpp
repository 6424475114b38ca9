// The plan structs live in rimp::plan (common/plan, free of DDS, OMPL and FCL, shared with
// rimp-reactive); the planner's code names them in its own namespace.
#pragma once

#include "rimp/plan/plan_request.hpp"

namespace rimp::informative {

using geometry::Pose2;

using plan::PlannedWaypoint;
using plan::PlanOutcome;
using plan::PlanRequest;
using plan::PlanResult;
using plan::PlanStats;
using plan::PlanningMap;
using plan::PriorObject;
using plan::toString;
using plan::validateRequest;

}  // namespace rimp::informative

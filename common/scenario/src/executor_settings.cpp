#include "rimp/scenario/executor_settings.hpp"

#include <sstream>

namespace rimp::scenario {
namespace {

using K = ExecutorParameter::Kind;
using S = ExecutorSettings;

ExecutorParameter real(const char* name, const char* unit, const char* doc, double S::*field, double min = 0.0,
                       bool open = true) {
  ExecutorParameter p{name, unit, doc, K::Real, min, open};
  p.real = field;
  return p;
}
ExecutorParameter integer(const char* name, const char* doc, int S::*field, int min) {
  ExecutorParameter p{name, "", doc, K::Integer, static_cast<double>(min), false};
  p.integer = field;
  return p;
}
ExecutorParameter boolean(const char* name, const char* doc, bool S::*field) {
  ExecutorParameter p{name, "", doc, K::Boolean, 0.0, false};
  p.boolean = field;
  return p;
}
ExecutorParameter choice(const char* name, const char* doc, std::string S::*field, std::vector<std::string> choices) {
  ExecutorParameter p{name, "", doc, K::Choice, 0.0, false};
  p.text = field;
  p.choices = std::move(choices);
  return p;
}

}  // namespace

const std::vector<ExecutorParameter>& executorParameters() {
  static const std::vector<ExecutorParameter> kTable{
      real("approach_margin", "m", "gap between body and object at the grasp point", &S::approach_margin, 0.0, false),
      real("approach_tolerance", "m", "grasp point reached within this distance", &S::approach_tolerance),
      real("face_tolerance", "rad", "facing the object within this bearing", &S::face_tolerance),
      real("grasp_clearance", "m", "preferred clearance of the body at a grasp point", &S::grasp_clearance, 0.0, false),
      real("grasp_min_clearance", "m", "clearance a grasp point needs when none has the preferred",
           &S::grasp_min_clearance, 0.0, false),
      integer("grasp_ring_samples", "candidate grasp points on the ring around the object", &S::grasp_ring_samples, 4),
      real("failed_approach_radius", "m", "candidates this close to a failed grasp point are not tried",
           &S::failed_approach_radius, 0.0, false),
      real("approach_reselect_shift", "m", "the mean moved more than this: choose the grasp point anew",
           &S::approach_reselect_shift),
      integer("max_grip_retries", "approaches again after a refused grasp or an unreachable grasp point",
              &S::max_grip_retries, 0),
      integer("max_replans", "plan requests per action before giving up", &S::max_replans, 0),
      integer("max_skipped_waypoints", "unreachable waypoints skipped before a new plan is asked for",
              &S::max_skipped_waypoints, 0),
      real("stall_progress", "m", "less progress than this over controller.stall_time is a stall", &S::stall_progress),
      integer("progress_reroutes",
              "new routes or legs to the same goal that restart the stall check, between two gains on the best "
              "remaining distance",
              &S::progress_reroutes, 0),
      real("law_stop_time", "s",
           "the control law stopped (empty local free space, or inside a familiar polygon) this long without a "
           "break is a stall (0: at once); a stop of a step or two (a return at the contact tolerance, a sensed "
           "point the next scan carves) is not",
           &S::law_stop_time, 0.0, false),
      real("sensed_cell", "m", "grid of sensed unknown-obstacle points", &S::sensed_cell),
      real("sensed_point_radius", "m", "half-width a sensed return is widened by on the planning map",
           &S::sensed_point_radius),
      real("carve_min_distance", "m", "stored points closer than this to the robot are never carved",
           &S::carve_min_distance, 0.0, false),
      real("carve_range_margin", "m", "nor those farther than range_max minus this", &S::carve_range_margin, 0.0,
           false),
      real("carve_lateral", "m", "a ray carves a point it passes this close laterally (at most half a ray gap)",
           &S::carve_lateral),
      real("carve_beyond", "m", "when its return lies this much beyond the point", &S::carve_beyond),
      real("known_return_margin", "m", "a return this close to the boundary or a familiar polygon is explained",
           &S::known_return_margin, 0.0, false),
      real("object_return_margin", "m", "a return within an object's radius plus this of its mean is the object",
           &S::object_return_margin, 0.0, false),
      real("held_return_margin", "m", "the same for the held object (its own disk only)", &S::held_return_margin, 0.0,
           false),
      real("cluster_object_margin", "m", "sensed points this close to an object disk form no obstacle cluster",
           &S::cluster_object_margin, 0.0, false),
      real("free_object_margin", "m", "clearance queries: sensed points this close to an object disk are the object",
           &S::free_object_margin, 0.0, false),
      real("free_held_margin", "m", "the same for the held object's disk (plus the grasp snap)", &S::free_held_margin,
           0.0, false),
      real("start_clearance", "m", "the planner's start keeps clear of every map obstacle by this",
           &S::start_clearance),
      real("min_object_disk", "m", "an object shrunk to clear the start below this radius leaves the map",
           &S::min_object_disk),
      real("held_covariance", "m^2", "covariance (times I) of the held object's belief", &S::held_covariance),
      boolean("negative_information",
              "a viewpoint that should have seen the object (range, field of view, occlusion as the planner "
              "models them) and did not removes that region from the belief (false: the paper's filter)",
              &S::negative_information),
      real("miss_detection_probability", "",
           "p_d in (0, 1]: chance that an object in view is measured (1: the planner's and simulator's camera)",
           &S::miss_detection_probability),
      real("miss_viewpoint_spacing", "m",
           "a miss counts once per viewpoint: a new one lies this far from every earlier one (or faces half a field "
           "of view away)",
           &S::miss_viewpoint_spacing),
      real("miss_widening", "",
           "a miss from a view that held all of the belief (the prior was overconfident) first widens its sigma by "
           "this factor (> 1)",
           &S::miss_widening, 1.0, true),
      integer("max_miss_widenings", "at most this many widenings per miss", &S::max_miss_widenings, 0),
      choice("guide", "global guide: grid (grid path for the law) or none (the paper's law alone)", &S::guide,
             {"grid", "none"}),
      real("corridor_cell", "m", "grid of the corridor searches (guide, Fix mode)", &S::corridor_cell),
      real("carry_path_margin", "m", "carry path: clearance beyond the law's carried radius", &S::carry_path_margin,
           0.0, false),
      real("carry_narrow_margin", "m",
           "lengthwise carry path (when no path has room to turn the pair): clearance of a cell centre beyond the "
           "law's carried radius less half a corridor cell (a gap's middle lies within half a cell of a cell centre)",
           &S::carry_narrow_margin, 0.0, false),
      real("approach_path_margin", "m", "grasp-approach path: clearance beyond r", &S::approach_path_margin, 0.0,
           false),
      real("waypoint_path_margin", "m",
           "waypoint and grasp-approach path when no wide one exists: clearance beyond r, less half a corridor cell "
           "(a gap's middle lies within half a cell of a cell centre)",
           &S::waypoint_path_margin, 0.0, false),
      real("carry_lookahead", "m", "look-ahead of the law's sub-target on the path", &S::carry_lookahead),
      real("carry_path_refresh", "s", "the path is recomputed this often (new sensed obstacles)",
           &S::carry_path_refresh),
      real("guide_detour_factor", "",
           "a route that lost its room to turn ahead (an obstacle sensed beside it) but still passes lengthwise is "
           "kept, unless the route with room to turn from there is at most this many times its remaining length",
           &S::guide_detour_factor, 1.0, false),
      real("guide_inflation_weight", "",
           "guide path cost per metre at the lethal clearance (the path's disk touching), beyond the base cost 1: "
           "the path keeps to the middle of gaps and away from walls",
           &S::guide_inflation_weight, 0.0, false),
      real("guide_inflation_decay", "1/m", "... decaying exponentially with the clearance at this rate",
           &S::guide_inflation_decay, 0.0, false),
      real("guide_inflation_radius", "m", "... to the base cost this far beyond the lethal clearance",
           &S::guide_inflation_radius, 0.0, false),
      real("back_off_distance", "m", "the reverse law's target after a release lies this far behind",
           &S::back_off_distance),
      real("recovery_distance", "m", "and after a stall pressed against something", &S::recovery_distance),
      real("retreat_time", "s", "the reverse law gets at most this long for either", &S::retreat_time),
      real("recovery_trigger_gap", "m", "pressed against: nearest return within r plus this",
           &S::recovery_trigger_gap),
      integer("recovery_backoffs", "stalled carrying: times the reverse law backs off and the carry goes on",
              &S::recovery_backoffs, 0),
      integer("recovery_reroutes", "times it backs off and takes another route of the guide around the stall",
              &S::recovery_reroutes, 0),
      real("recovery_avoid_radius", "m", "that route keeps this far from where the carried object stalled",
           &S::recovery_avoid_radius),
      integer("recovery_regrasps", "times it sets the object down and grasps it again from another side",
              &S::recovery_regrasps, 0),
      real("regrasp_turn", "rad", "the new grasp side lies at least this far around the object from the old one",
           &S::regrasp_turn),
      real("regrasp_clearance", "m", "the object is set down only where its disk clears everything by this",
           &S::regrasp_clearance, 0.0, false),
      integer("action_retries",
              "rimp-symbolic retries a blocked action at most this often (after the map changed or other "
              "progress) before the task is impossible",
              &S::action_retries, 0),
      real("blocker_release_margin", "m", "an object this close (beyond both radii) to the release target blocks it",
           &S::blocker_release_margin, 0.0, false),
      real("blocker_stall_gap", "m", "a stalled carried body blames the nearest object within this gap",
           &S::blocker_stall_gap),
      real("release_spot_step", "m",
           "another release spot in the region, when the task put an object on the target: grid step",
           &S::release_spot_step),
      real("fix_clearance", "m", "extra clearance of a Fix-mode drop point x**", &S::fix_clearance, 0.0, false),
      real("drop_ring_min", "m", "x** candidates on rings around the blocker from this radius", &S::drop_ring_min),
      real("drop_ring_max", "m", "to this radius", &S::drop_ring_max),
      real("drop_ring_step", "m", "this far apart", &S::drop_ring_step),
      integer("drop_ring_samples", "candidates per ring", &S::drop_ring_samples, 1),
      real("drop_approach_gap", "m", "x** needs a free robot pose this far beyond the two radii",
           &S::drop_approach_gap, 0.0, false),
      real("drop_approach_clearance", "m", "with this clearance", &S::drop_approach_clearance, 0.0, false),
      integer("drop_approach_sides", "directions tried for that pose", &S::drop_approach_sides, 1),
      real("drop_region_margin", "m", "x** keeps this far (beyond the object's radius) out of task regions",
           &S::drop_region_margin, 0.0, false),
      real("drop_robot_weight", "", "cost of x**: carry distance plus this times the distance to the robot",
           &S::drop_robot_weight, 0.0, false),
      real("memory_overlap", "m",
           "a remembered object or sensed point overlapping the robot disk by more than this is not cast into the "
           "unseen sector",
           &S::memory_overlap, 0.0, false),
      real("grasp_pair_clearance", "m",
           "the carried pair at a grasp pose (the carrying law's disk at x_c) clears every other obstacle by this",
           &S::grasp_pair_clearance, 0.0, false),
  };
  return kTable;
}

std::string valueText(const ExecutorSettings& s, const ExecutorParameter& p) {
  std::ostringstream o;
  switch (p.kind) {
    case K::Real: o << s.*(p.real); break;
    case K::Integer: o << s.*(p.integer); break;
    case K::Boolean: o << (s.*(p.boolean) ? "true" : "false"); break;
    case K::Choice: o << s.*(p.text); break;
  }
  return o.str();
}

std::vector<std::string> crossCheck(const ExecutorSettings& s) {
  std::vector<std::string> problems;
  if (s.drop_ring_min > s.drop_ring_max)
    problems.push_back("drop_ring_min: must not exceed drop_ring_max");
  if (s.grasp_min_clearance > s.grasp_clearance)
    problems.push_back("grasp_min_clearance: must not exceed grasp_clearance");
  if (s.miss_detection_probability > 1.0)
    problems.push_back("miss_detection_probability: must not exceed 1 (a probability)");
  return problems;
}

}  // namespace rimp::scenario

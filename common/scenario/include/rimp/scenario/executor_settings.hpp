// The action executor's tuning (services/reactive/execution): every constant it uses, with its
// unit and documented default, settable in a scenario's `executor:` section. Plain data, here
// so that the loader can check the section (file:line:col) like the rest of the file; the
// executor's ExecutorParams (rimp/reactive/executor_params.hpp) extends it with the command-line
// baselines. One table (executorParameters()) names, documents and bounds every field: the
// loader, the start-up print of rimp-reactive and deploy/scenarios/README.md follow it.
#pragma once

#include <string>
#include <vector>

namespace rimp::scenario {

struct ExecutorSettings {
  // Grasp approach.
  double approach_margin{0.03};        ///< gap between body and object at the grasp point [m]
  double approach_tolerance{0.03};     ///< grasp point reached within this distance [m]
  double face_tolerance{0.08};         ///< facing the object within this bearing [rad]
  double grasp_clearance{0.1};         ///< preferred clearance of the body at a grasp point [m]
  double grasp_min_clearance{0.01};    ///< clearance a grasp point needs when none has the preferred [m]
  int grasp_ring_samples{72};          ///< candidate grasp points on the ring around the object
  double failed_approach_radius{0.2};  ///< a candidate this close to a failed grasp point is not tried [m]
  double approach_reselect_shift{0.02};  ///< the mean moved more than this: choose the grasp point anew [m]
  int max_grip_retries{2};             ///< approach again after a refused grasp or an unreachable grasp point
  // Plans.
  int max_replans{10};                 ///< plan requests per action before giving up
  int max_skipped_waypoints{3};        ///< unreachable waypoints skipped before a new plan is asked for
  // Stall (progress checker).
  double stall_progress{0.05};         ///< less progress than this over controller.stall_time is a stall [m]
  int progress_reroutes{4};            ///< new routes or legs to the same goal that restart the stall check, between two gains on the best remaining distance
  double law_stop_time{1.0};           ///< the control law stopped (empty local free space, inside a familiar polygon) this long without a break is a stall [s]
  // Sensed map.
  double sensed_cell{0.1};             ///< grid of sensed unknown-obstacle points [m]
  double sensed_point_radius{0.04};    ///< half-width a sensed return is widened by on the planning map [m]
  double carve_min_distance{0.3};      ///< stored points closer than this to the robot are never carved [m]
  double carve_range_margin{0.2};      ///< ... nor those farther than range_max minus this [m]
  double carve_lateral{0.03};          ///< a ray carves a point it passes within this laterally (at most half a ray gap) [m]
  double carve_beyond{0.2};            ///< ... when its return lies this much beyond the point [m]
  double known_return_margin{0.05};    ///< a return this close to the boundary or a familiar polygon is explained [m]
  double object_return_margin{0.15};   ///< a return within an object's radius plus this of its mean is the object [m]
  double held_return_margin{0.02};     ///< ... for the held object (only its own disk) [m]
  double cluster_object_margin{0.2};   ///< sensed points this close to an object disk are not obstacle clusters [m]
  double free_object_margin{0.2};      ///< clearance queries: sensed points this close to an object disk are the object [m]
  double free_held_margin{0.1};        ///< ... to the held object's disk (plus the grasp snap) [m]
  double start_clearance{0.01};        ///< the planner's start keeps clear of every map obstacle by this [m]
  double min_object_disk{0.02};        ///< an object shrunk to clear the start below this radius leaves the map [m]
  // Belief.
  double held_covariance{1e-6};        ///< covariance (times I) of the held object's belief [m^2]
  // Negative information (a viewpoint that should have seen the object and did not).
  bool negative_information{true};     ///< a miss removes what the viewpoint saw from the belief (false: the paper's filter)
  double miss_detection_probability{1.0};  ///< p_d: chance an object in view is measured (the planner's and simulator's camera: 1)
  double miss_viewpoint_spacing{0.5};  ///< a miss counts once per viewpoint: a new one lies this far from every earlier one [m]
  double miss_widening{2.0};           ///< a view that held all the belief and saw nothing widens its sigma by this factor
  int max_miss_widenings{3};           ///< ... at most this many times per miss
  // Guide.
  std::string guide{"grid"};           ///< global guide: grid (a grid path for the law) or none (the law alone)
  double corridor_cell{0.1};           ///< grid of the corridor searches (guide, Fix mode) [m]
  double carry_path_margin{0.1};       ///< carry path: clearance beyond the law's carried radius [m]
  double carry_narrow_margin{0.04};    ///< lengthwise carry path (no room to turn): clearance beyond the law's carried radius (less half a corridor cell) [m]
  double approach_path_margin{0.15};   ///< grasp-approach path: clearance beyond r [m]
  double waypoint_path_margin{0.02};   ///< waypoint and approach path when no wide one exists: clearance beyond r (less half a corridor cell) [m]
  double carry_lookahead{1.0};         ///< look-ahead of the law's sub-target on the path [m]
  double carry_path_refresh{5.0};      ///< the path is recomputed this often (new sensed obstacles) [s]
  double guide_detour_factor{1.5};     ///< a route still passable lengthwise is kept unless the one with room to turn is at most this times as long
  double guide_inflation_weight{10.0}; ///< guide path cost per metre at the lethal clearance, beyond the base 1 (prefers clearance)
  double guide_inflation_decay{4.0};   ///< ... decaying exponentially at this rate [1/m]
  double guide_inflation_radius{0.6};  ///< ... to the base cost this far beyond the lethal clearance [m]
  // Drives out of contact (recovery).
  double back_off_distance{0.15};      ///< the reverse law's target after a release lies this far behind [m]
  double recovery_distance{0.3};       ///< ... and after a stall pressed against something [m]
  double retreat_time{8.0};            ///< the reverse law gets at most this long for either [s]
  double recovery_trigger_gap{0.06};   ///< "pressed against": nearest return within r + this [m]
  // Recovery ladder: a stall while carrying runs these rungs, in this order, before the action
  // is reported Blocked (behaviours/recovery.hpp).
  int recovery_backoffs{1};            ///< rung 1: back off with the reverse law, carry on along the same route
  int recovery_reroutes{1};            ///< rung 2: back off, then another route of the guide around the stall
  double recovery_avoid_radius{0.5};   ///< ... which keeps this far from where the carried object stalled [m]
  int recovery_regrasps{1};            ///< rung 3: set the object down, grasp it again from another side
  double regrasp_turn{1.5};            ///< ... at least this far around the object from the old side [rad]
  double regrasp_clearance{0.05};      ///< the object is set down only where its disk clears everything by this [m]
  // Symbolic controller (rimp-symbolic).
  int action_retries{2};               ///< a blocked action is retried at most this often before the task is impossible
  // Fix mode (DisassembleObject).
  double blocker_release_margin{0.15}; ///< an object this close (beyond the two radii) to the release target blocks it [m]
  double blocker_stall_gap{0.5};       ///< a stalled carried body blames the nearest object within this gap [m]
  double release_spot_step{0.1};       ///< another release spot in the region, when the task put an object on the target: grid step [m]
  double fix_clearance{0.2};           ///< extra clearance of a drop point x** [m]
  double drop_ring_min{1.0};           ///< x** candidates on rings around the blocker from this radius [m]
  double drop_ring_max{4.0};           ///< ... to this radius [m]
  double drop_ring_step{0.5};          ///< ... this far apart [m]
  int drop_ring_samples{24};           ///< candidates per ring
  double drop_approach_gap{0.05};      ///< x** needs a free robot pose this far beyond the two radii [m]
  double drop_approach_clearance{0.1}; ///< ... with this clearance [m]
  int drop_approach_sides{8};          ///< directions tried for that pose
  double drop_region_margin{0.1};      ///< x** keeps this far (beyond the object's radius) out of task regions [m]
  double drop_robot_weight{0.2};       ///< cost of x**: carry distance plus this times the distance to the robot
  // Safe drives (issue 10, problem 6).
  double memory_overlap{0.05};         ///< a remembered object or sensed point overlapping the robot disk by more than this is not cast into the unseen sector [m]
  double grasp_pair_clearance{0.05};   ///< the carried pair at a grasp pose (the carrying law's disk at x_c) clears every other obstacle by this [m]
};

/// One field of ExecutorSettings: name (the YAML key), unit, documentation and range.
struct ExecutorParameter {
  enum class Kind { Real, Integer, Boolean, Choice };
  const char* name;
  const char* unit;  ///< "m", "s", "rad", "m^2", "" (a count or a switch)
  const char* doc;
  Kind kind;
  double min;        ///< lower bound (Real, Integer)
  bool min_open;     ///< the bound itself is excluded
  double ExecutorSettings::*real{nullptr};
  int ExecutorSettings::*integer{nullptr};
  bool ExecutorSettings::*boolean{nullptr};
  std::string ExecutorSettings::*text{nullptr};
  std::vector<std::string> choices{};  ///< Choice
};

/// Every field, in the order of the struct.
const std::vector<ExecutorParameter>& executorParameters();

/// The value of one field as text ("0.03", "72", "true", "grid").
std::string valueText(const ExecutorSettings& settings, const ExecutorParameter& parameter);

/// Problems of the values beyond each field's own range (e.g. drop_ring_min > drop_ring_max),
/// each "key: reason"; empty when consistent.
std::vector<std::string> crossCheck(const ExecutorSettings& settings);

}  // namespace rimp::scenario

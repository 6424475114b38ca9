#include "rimp/reactive/execution_context.hpp"

#include "rimp/plan/sensor_model.hpp"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rimp::reactive {

std::vector<Vec2> ExecutionContext::corridor(const Vec2& from, const Vec2& goal, double radius, int ignore_object,
                                             bool& found, bool prefer_clearance) const {
  // The cheapest path with a cost that grows near obstacles (issue 10): a shortest path hugs
  // door jambs and corners, where the carried pair gets pinned and h distorts most; this one
  // keeps to the middle of a doorway, as far from both jambs as the door allows.
  const geometry::InflationCost inflation{prefer_clearance ? params.guide_inflation_weight : 0.0,
                                          params.guide_inflation_decay, params.guide_inflation_radius};
  std::function<bool(const Vec2&)> blocked;
  if (!avoid.empty())
    blocked = [&](const Vec2& c) {
      for (const auto& a : avoid) {
        const double d = (c - a.centre).norm();
        if (d < a.radius && d < (from - a.centre).norm() - 1e-9) return true;
      }
      return false;
    };
  const auto r = map.cheapestPath(from, goal, radius, ignore_object, beliefs(), inflation, blocked);
  found = r.reached_goal;
  if (!found) return {from, goal};  // no grid path: the straight segment is the best guess
  return r.path();
}

std::unique_ptr<GlobalGuide> ExecutionContext::makeGuide(std::optional<double> lookahead) const {
  if (params.guide == "none") return std::make_unique<NoGuide>();
  auto search = [this](const Vec2& from, const Vec2& goal, double radius, int ignore, bool& found) {
    return corridor(from, goal, radius, ignore, found);
  };
  auto usable = [this](const Vec2& p, double law_radius) {
    const auto law_map = controller.map(law_radius);
    return !law_map || !law_map->insideObstacle(p);
  };
  // Line of sight for the look-ahead point: the disk clear at points half a corridor cell apart
  // along the segment (the grid's own resolution). The object the body carries or is about to
  // grasp is not in its way.
  auto reach = [this](const Vec2& from, const Vec2& to, double radius, int ignore) {
    const SensedMap::Clearance field = map.clearance(ignore, beliefs());
    const double need = std::min(radius, field.at(from)) - 1e-9;
    const double length = (to - from).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(length / (0.5 * params.corridor_cell))));
    for (int k = 1; k <= n; ++k)
      if (field.at(from + (to - from) * (static_cast<double>(k) / n)) < need) return false;
    return true;
  };
  return std::make_unique<GridGuide>(search, usable,
                                     GridGuideParams{lookahead.value_or(params.carry_lookahead), params.carry_path_refresh,
                                                                     params.guide_detour_factor},
                                     reach);
}

GuideAnswer ExecutionContext::guide(GlobalGuide& guide, ProgressChecker& progress, const GuideRequest& request) const {
  const GuideAnswer a = guide.next(request);
  const auto& goal = progress.goal();
  const bool same_goal = goal && (*goal - request.goal).norm() <= 1e-9;
  if (a.new_leg && !same_goal) progress.reset(request.now, request.goal);
  else if (a.new_leg) progress.newLeg(a.remaining, request.now);
  else if (a.refreshed && !same_goal) progress.retarget(a.remaining, request.goal);
  else if (a.refreshed) progress.rebase(a.remaining);
  return a;
}

Command ExecutionContext::lawStep(const StepInput& in, StepOutput& out, const Vec2& target, DriveMode mode,
                                  std::optional<double> carried_radius) const {
  if (!in.scan) {
    // No scan this step (a restart before the first one, a late or lost sample in real time):
    // the law cannot see, so the robot stands still. Not "blocked": nothing is known to be in
    // the way, and a blocked status would start recovery or a replan on a sensing gap.
    out.v = 0.0;
    out.omega = 0.0;
    Command c;
    c.status = CommandStatus::kMoving;
    return c;
  }
  Observation o;
  o.pose = in.pose;
  // Every drive sees what the executor remembers where the sensor does not look (the reverse
  // drive moves into the sector behind a 180 deg field of view; the carried object swings
  // through the sides): the law and its safety filter then keep the body clear of every sensed
  // obstacle in every direction (SensedMap::completeScan).
  o.scan = map.completeScan(in.pose, *in.scan, beliefs());
  o.target = target;
  o.drive = mode;
  o.carried_radius = carried_radius;
  Command c;
  try {
    c = controller.step(o);
  } catch (const std::invalid_argument& e) {
    spdlog::error("reactive: control step refused: {}", e.what());
    c = Command{};
    c.status = CommandStatus::kBlocked;
  }
  out.v = c.v;
  out.omega = c.omega;
  return c;
}

bool ExecutionContext::drive(const StepInput& in, StepOutput& out, const Vec2& target,
                             std::optional<double> carried_radius, double remaining, ProgressChecker& progress) const {
  if (!in.scan) {  // stand still (lawStep); a sensing gap is not a stall
    lawStep(in, out, target, DriveMode::kForward, carried_radius);
    return false;
  }
  const bool no_progress = progress.check(remaining, in.time);
  const Command c = lawStep(in, out, target, DriveMode::kForward, carried_radius);
  // Every step: the arguments' strings only when the line is logged (they cost ~10k
  // instructions a step otherwise, issue 14).
  if (spdlog::should_log(spdlog::level::trace))
    spdlog::trace("reactive: t = {:.2f} x = {} psi = {:.2f} target {} -> v = {:.3f} omega = {:.3f} status {} safety {:.3f}{} model {} -> {} det Dh {:.3f} masked {}",
                  in.time, geometry::toString(in.pose.position), in.pose.psi, geometry::toString(target), c.v,
                  c.omega, static_cast<int>(c.status), c.safety_scale, c.safety_turn_only ? " (turn only)" : "",
                  geometry::toString(c.model_position), geometry::toString(c.model_target), c.det_Dh, c.masked_rays);
  const bool law_stop = c.status == CommandStatus::kBlocked || c.status == CommandStatus::kInsideObstacle;
  const bool first_step = law_stop && !progress.lawIsStopped();
  const bool stopped_long = progress.lawStopped(law_stop, in.time);
  if (first_step || stopped_long) {
    // What stopped the law, in its own terms: the nearest return of the scan its local free space
    // was built from (model space) against the body radius, and how far h distorts here.
    const auto level = stopped_long ? spdlog::level::info : spdlog::level::debug;
    spdlog::log(level,
                "reactive: control law stopped{} ({}) at {} psi {:.2f} towards {}: nearest return {:.3f} m at "
                "bearing {:.2f} (body radius {:.3f} m), det Dh {:.3f}, model position {}",
                stopped_long ? fmt::format(" for {:.2f} s (law_stop_time {:.2f} s)", progress.stoppedFor(in.time),
                                           params.law_stop_time)
                             : std::string(),
                c.status == CommandStatus::kBlocked ? "empty local free space" : "inside a familiar obstacle",
                geometry::toString(in.pose.position), in.pose.psi, geometry::toString(target), c.nearest_return,
                c.nearest_bearing, carried_radius ? controller.carriedBodyRadius(*carried_radius) : robotRadius(),
                c.det_Dh, geometry::toString(c.model_position));
  }
  return stopped_long || no_progress;
}

plan::PlanRequest ExecutionContext::buildRequest(const StepInput& in, int object) const {
  plan::PlanRequest r;
  r.object_id = object;
  r.start = in.pose;
  for (const auto& b : beliefs()) {
    plan::PriorObject o;
    o.id = b.id;
    o.radius = b.radius;
    o.mean = b.mean;
    o.covariance = b.covariance;
    r.objects.push_back(o);
  }
  r.map = map.planningMap(object, beliefs(), in.pose.position);
  r.robot_radius = knowledge.robot.radius;
  r.sensor = knowledge.sensor;
  r.eps = knowledge.thresholds.eps;
  r.params = knowledge.planner;
  return r;
}

namespace {

bool samePolygons(const std::vector<Polygon>& a, const std::vector<Polygon>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].size() != b[k].size()) return false;
    for (std::size_t v = 0; v < a[k].size(); ++v)
      if ((a[k][v] - b[k][v]).norm() > 1e-9) return false;
  }
  return true;
}

}  // namespace

std::optional<std::string> ExecutionContext::wouldRepeat(const StepInput& in, int object) const {
  if (!last_request_ || last_request_->object_id != object) return std::nullopt;
  const plan::PlanRequest r = buildRequest(in, object);
  const auto& l = *last_request_;
  const double moved = (r.start.position - l.start.position).norm();
  if (moved > 0.01) return std::nullopt;
  double dmu = 0.0, dsigma = 0.0;
  if (r.objects.size() != l.objects.size()) return std::nullopt;
  for (std::size_t k = 0; k < r.objects.size(); ++k) {
    dmu = std::max(dmu, (r.objects[k].mean - l.objects[k].mean).norm());
    dsigma = std::max(dsigma, (r.objects[k].covariance - l.objects[k].covariance).norm());
  }
  if (dmu > 1e-6 || dsigma > 1e-9) return std::nullopt;
  if (!samePolygons(r.map.polygons, l.map.polygons) || r.map.disks.size() != l.map.disks.size()) return std::nullopt;
  for (std::size_t k = 0; k < r.map.disks.size(); ++k)
    if ((r.map.disks[k].center - l.map.disks[k].center).norm() > 1e-9 ||
        std::abs(r.map.disks[k].radius - l.map.disks[k].radius) > 1e-9)
      return std::nullopt;
  const auto* b = belief(object);
  return "a new plan request would repeat request " + std::to_string(last_request_id_) + " (start moved " +
         std::to_string(moved) + " m, priors and map unchanged; det Sigma_" + std::to_string(object) + " = " +
         std::to_string(b ? b->covariance.determinant() : 0.0) + ", mean " +
         geometry::toString(b ? b->mean : Vec2(0.0, 0.0)) + ")";
}

std::uint64_t ExecutionContext::requestPlan(const StepInput& in, StepOutput& out, int object, PlanReason reason) {
  ++plans;
  if (reason != PlanReason::Initial && reason != PlanReason::FixMode) {
    ++status.replans;
    status.replan_reasons.push_back(reason);
  }
  PlanRequestOut req;
  req.request_id = next_request_id_++;
  req.reason = reason;
  req.request = buildRequest(in, object);
  req.request.params.seed = knowledge.planner.seed + req.request_id;  // distinct, reproducible per request
  last_request_ = req.request;
  last_request_id_ = req.request_id;
  out.plan_request = req;
  return req.request_id;
}

MissResult ExecutionContext::lookedAndMissed(const StepInput& in, int object) {
  MissResult r;
  if (!params.negative_information) return r;
  if (!in.camera_frame) {
    r.why = "no camera frame this step";
    return r;
  }
  for (const auto& reading : in.camera)
    if (reading.object_id == object) {
      r.why = "seen";
      return r;
    }
  const plan::SensorModel model(knowledge.sensor, map.planningMap(object, beliefs(), in.pose.position));
  FreeSpace space;
  space.boundary = knowledge.workspace.boundary;
  for (const auto& p : knowledge.workspace.known) space.obstacles.push_back(p.vertices);
  for (const auto& p : map.recognized()) space.obstacles.push_back(p.vertices);
  // Where another object is known to stand, this one is not: the view does not see behind or
  // into an object, so without this the mass a miss leaves piles up inside the objects around
  // the views, and the mean went there (issue 10, clutter-hard: the mean inside a neighbour,
  // from where no lattice cell has a line of sight to it, and every plan was infeasible).
  const ObjectBeliefState* self = belief(object);
  for (const auto& o : beliefs())
    if (self != nullptr && o.id != object && !o.held && (o.localized || o.placed))
      space.taken.push_back({o.mean, o.radius + self->radius});
  const geometry::Pose2 pose = in.pose;
  r = tracker.missed(in.pose, object, [model, pose](const Vec2& p) { return model.sees(pose, p); }, space);
  if (r.applied) {
    ++status.misses;
    spdlog::info("reactive: negative information: object {} not seen from {} (psi {:.2f}), where the view held {:.3f} "
                 "of its belief{}: mean {} -> {}, det Sigma {:.4g} -> {:.4g}",
                 object, geometry::toString(in.pose.position), in.pose.psi, r.seen_mass,
                 (r.widenings ? " after " + std::to_string(r.widenings) + " widening(s)" : std::string()) +
                     (r.at_mode ? " (its moment-matched mean was in view: centred on the most probable point left)"
                                : std::string()),
                 geometry::toString(r.mean_before), geometry::toString(r.mean_after), r.det_before, r.det_after);
  } else {
    spdlog::debug("reactive: negative information: object {} not seen from {}: belief kept ({})", object,
                  geometry::toString(in.pose.position), r.why);
  }
  return r;
}

void ExecutionContext::recordFailedApproach(int object, const Vec2& point) {
  const ObjectBeliefState* b = belief(object);
  if (b == nullptr) return;
  failed_approaches_.push_back({object, point, b->mean});
}

std::vector<Vec2> ExecutionContext::failedApproaches(int object) const {
  std::vector<Vec2> points;
  const ObjectBeliefState* b = belief(object);
  if (b == nullptr) return points;
  for (const auto& f : failed_approaches_)
    if (f.object == object && (f.object_mean - b->mean).norm() <= params.failed_approach_radius)
      points.push_back(f.point);
  return points;
}

std::uint64_t ExecutionContext::gripper(StepOutput& out, bool grasp, int object) {
  GripperRequestOut g{next_gripper_id_++, grasp, object};
  out.gripper = g;
  return g.command_id;
}

}  // namespace rimp::reactive

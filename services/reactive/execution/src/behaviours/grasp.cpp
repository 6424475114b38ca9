#include "rimp/reactive/behaviours/grasp.hpp"

#include "rimp/plan/sensor_model.hpp"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace rimp::reactive {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
Vec2 heading(double psi) { return {std::cos(psi), std::sin(psi)}; }

}  // namespace

bool graspPoseFits(const ExecutionContext& ctx, int object, const Vec2& centre, const Vec2& point, double clearance) {
  return graspPoseFits(ctx, object, centre, point, clearance, ctx.beliefs());
}

bool graspPoseFits(const ExecutionContext& ctx, int object, const Vec2& centre, const Vec2& point, double clearance,
                   const std::vector<ObjectBeliefState>& beliefs) {
  const ObjectBeliefState* b = nullptr;
  for (const auto& o : beliefs)
    if (o.id == object) b = &o;
  if (b == nullptr) return false;
  const Vec2 d = centre - point;
  if (!(d.norm() > 0.0)) return false;
  // The robot disk where it grips.
  if (!ctx.map.freeForDisk(point, ctx.robotRadius() + clearance, object, beliefs)) return false;
  // The carried pair right after the grip: the body the carrying law moves, a disk of
  // carriedBodyRadius(rho) at x_c = x + rho e_psi facing the object (wider sideways than the
  // robot disk). Where it does not fit, the law's local free space is empty from the first step
  // and the pair can only be pushed out by the filter's turns (issue 10, problem 6: a grasp
  // pose 0.05 m from a pillar, left by reversing into it).
  const Vec2 xc = point + b->radius * d.normalized();
  return ctx.map.freeForDisk(xc, ctx.controller.carriedBodyRadius(b->radius) + ctx.params.grasp_pair_clearance, object,
                             beliefs);
}

namespace {

// The grid distance from the search's start to p: the cheapest of the cell holding p and its
// eight neighbours, plus the way from that cell's centre. A grasp point lies a few centimetres
// from the object and may clear other obstacles by only grasp_min_clearance, so the centre of
// its own cell can be too close to one for the search's disk while the robot still gets there.
double reachDistance(const geometry::GridSearchResult& reach, const Vec2& p) {
  const double cell = reach.grid.cell;
  double best = kInf;
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy) {
      const Vec2 q = p + cell * Vec2(dx, dy);
      const auto [ix, iy] = reach.grid.index(q);
      const Vec2 c = reach.grid.centre(ix, iy);
      if ((c - p).norm() > 1.5 * cell) continue;
      best = std::min(best, reach.distanceAt(q) + (c - p).norm());
    }
  return best;
}

struct Candidate {
  Vec2 point;
  double way;  // grid distance from `from`; infinity where the grid finds no way
};

// Every ring point that fits with `clearance` and is not near a failed one, with its grid way.
std::vector<Candidate> candidates(const ExecutionContext& ctx, int object, const Vec2& centre, double clearance,
                                  const std::vector<Vec2>& failed, const std::vector<ObjectBeliefState>& beliefs,
                                  const geometry::GridSearchResult& reach) {
  const auto& P = ctx.params;
  double rho = 0.0;
  for (const auto& o : beliefs)
    if (o.id == object) rho = o.radius;
  const double ring = ctx.robotRadius() + rho + P.approach_margin;
  std::vector<Candidate> out;
  for (int a = 0; a < P.grasp_ring_samples; ++a) {
    const Vec2 c = centre + ring * heading(2.0 * M_PI * a / P.grasp_ring_samples);
    bool tried = false;
    for (const auto& f : failed) tried = tried || (f - c).norm() < P.failed_approach_radius;
    if (tried || !graspPoseFits(ctx, object, centre, c, clearance, beliefs)) continue;
    out.push_back({c, reachDistance(reach, c)});
  }
  return out;
}

// The robot disk's reach from `from` as the approach's guide searches it: the narrow path
// radius of a waypoint leg, the object itself ignored (the grasp point touches it).
geometry::GridSearchResult approachReach(const ExecutionContext& ctx, int object, const Vec2& from,
                                         const std::vector<ObjectBeliefState>& beliefs) {
  return ctx.map.search(from, ctx.narrowPathRadius(ctx.robotRadius() + ctx.params.waypoint_path_margin), object,
                        beliefs);
}

}  // namespace

std::optional<Vec2> graspPoint(const ExecutionContext& ctx, int object, const Vec2& centre, const Vec2& from,
                               const std::vector<Vec2>& failed) {
  if (ctx.belief(object) == nullptr) return std::nullopt;
  const auto& P = ctx.params;
  const auto reach = approachReach(ctx, object, from, ctx.beliefs());
  // (reconstruction) A grasp point with room around the body first: one that clears a wall by a
  // centimetre is where the law slows to a crawl and stalls. Points whose approach already
  // failed are not chosen again. Of those, one the robot disk can reach on the corridor grid:
  // the nearest in a straight line may lie behind a wall or past an object set down in a
  // doorway (issue 10, rooms: every approach to it stalled at once). They rank by the straight
  // line, or by the grid's way where that is a detour: a 4-connected way is at most sqrt(2)
  // times the line in the open (less a cell at either end), so there the rank is the line's, and
  // a point round the end of a wall counts the way round. Where the grid reaches none (the
  // robot pressed into a corner its cells do not clear), the nearest in a straight line, as
  // the law may still get there.
  // A reachable point of the smaller clearance goes before an unreachable one of the larger.
  const double slack = 2.0 * reach.grid.cell;
  std::optional<Vec2> unreached;
  for (double clearance : {P.grasp_clearance, P.grasp_min_clearance}) {
    std::optional<Vec2> best, best_unreached;
    double best_cost = kInf, best_line = kInf;
    for (const auto& c : candidates(ctx, object, centre, clearance, failed, ctx.beliefs(), reach)) {
      const double line = (c.point - from).norm();
      if (!std::isfinite(c.way)) {
        if (line < best_line) {
          best_line = line;
          best_unreached = c.point;
        }
        continue;
      }
      const double cost = std::max(line, (c.way - slack) / std::sqrt(2.0));
      if (cost < best_cost) {
        best_cost = cost;
        best = c.point;
      }
    }
    if (best) return best;
    if (!unreached) unreached = best_unreached;
  }
  return unreached;
}

bool graspReachable(const ExecutionContext& ctx, int object, const Vec2& from,
                    const std::vector<ObjectBeliefState>& beliefs) {
  const ObjectBeliefState* b = nullptr;
  for (const auto& o : beliefs)
    if (o.id == object) b = &o;
  if (b == nullptr) return false;
  const auto reach = approachReach(ctx, object, from, beliefs);
  for (const auto& c : candidates(ctx, object, b->mean, ctx.params.grasp_min_clearance, {}, beliefs, reach))
    if (std::isfinite(c.way)) return true;
  return false;
}

GraspBehaviour::Visit GraspBehaviour::visitAt(const ExecutionContext& ctx, const StepInput& in,
                                              const ObjectBeliefState& b, const plan::PlannedWaypoint& w) const {
  Visit v;
  const Vec2& mu = w.mu_offline;
  // What the planner evaluated: from w(k) facing mu_offline, over the map of its request.
  const geometry::Pose2 planned = plan::measurementPose(w.position, mu);
  if (!plan::SensorModel(ctx.knowledge.sensor, plan_map_).sees(planned, mu)) {
    v.kind = Visit::NotPredicted;  // a waypoint on the way: no measurement was counted here
    return v;
  }
  for (const auto& reading : in.camera)
    if (reading.object_id == object_) {
      v.kind = Visit::Taken;
      return v;
    }
  if (b.localized) {
    v.kind = Visit::Taken;  // seen before: nothing is left for this measurement to add
    return v;
  }
  // The same model over the map known now, from where the robot stands and as it faces.
  const plan::SensorModel now(ctx.knowledge.sensor, ctx.map.planningMap(object_, ctx.beliefs(), in.pose.position));
  const plan::Sighting here = now.sighting(in.pose, mu);
  if (here.visible()) {
    v.kind = in.camera_frame ? Visit::Missed : Visit::Taken;  // looked where the plan said
    return v;
  }
  const double eps_mu = ctx.knowledge.thresholds.eps_mu;
  const double deviation = (b.mean - mu).norm();
  if (deviation > eps_mu) {
    v.kind = Visit::NotTaken;  // the plan is void: (ii) replans on the online mean
    v.why = fmt::format("{}, and the online mean lies {:.3f} m > eps_mu = {:.2f} m from the plan's", here.explain(),
                        deviation, eps_mu);
    return v;
  }
  // Aim a tolerance short of w(k) towards mu: anywhere the law stops around that point is no
  // farther from mu than w(k) itself, so the range the planner counted on holds there.
  const double tol = ctx.params.approach_tolerance;
  const Vec2 towards = mu - w.position;
  v.aim = w.position + (towards.norm() > tol ? tol * towards.normalized() : towards);
  const plan::Sighting there = now.sighting(plan::measurementPose(v.aim, mu), mu);
  if (!there.visible()) {
    v.kind = Visit::NotTaken;  // e.g. occluded by an obstacle sensed since the plan
    v.why = "from w(" + std::to_string(k_) + ") itself " + there.explain();
    return v;
  }
  if ((in.pose.position - v.aim).norm() > tol) {
    v.kind = Visit::DriveOn;
    v.why = "the measurement would be " + here.explain();
    return v;
  }
  if (!here.in_field_of_view && (turn_since_ < 0.0 || in.time - turn_since_ <= ctx.knowledge.controller.stall_time)) {
    v.kind = Visit::TurnOn;
    return v;
  }
  v.kind = Visit::NotTaken;
  v.why = "at w(" + std::to_string(k_) + ") the measurement is " + here.explain();
  return v;
}

void GraspBehaviour::start(ExecutionContext& ctx, const StepInput& in) {
  guide_ = ctx.makeGuide();
  progress_ = ctx.makeProgressChecker();
}

bool GraspBehaviour::waitingForPeer() const {
  if (phase_ == Phase::WaitPlan) return !plan_failure_;
  if (phase_ == Phase::WaitGrip) return !gripper_answer_;
  return false;
}

void GraspBehaviour::onPlan(ExecutionContext& ctx, std::uint64_t request_id, const plan::PlanResult& result) {
  if (phase_ != Phase::WaitPlan || request_id_ != request_id) return;
  if (result.outcome == plan::PlanOutcome::found && result.waypoints.size() >= 1) {
    waypoints_ = result.waypoints;
    k_ = 1;
    phase_ = Phase::Follow;
    plan_time_ = ctx.now;
    if (guide_) guide_->reset();
  } else if (result.outcome == plan::PlanOutcome::interrupted) {
    // A newer request of ours is pending; its answer will come.
  } else {
    plan_failure_ = std::string(plan::toString(result.outcome)) + ": " + result.reason;
  }
}

void GraspBehaviour::onGripper(std::uint64_t command_id, bool accepted, const std::string& reason) {
  if (phase_ != Phase::WaitGrip || gripper_id_ != command_id) return;
  gripper_answer_ = std::make_pair(accepted, reason);
}

BehaviourState GraspBehaviour::requestPlan(ExecutionContext& ctx, const StepInput& in, StepOutput& out,
                                           PlanReason reason) {
  request_id_ = ctx.requestPlan(in, out, object_, reason);
  looked_at_mean_ = false;
  look_since_ = -1.0;
  plan_map_ = out.plan_request->request.map;
  phase_ = Phase::WaitPlan;
  plan_failure_.reset();
  waypoints_.clear();
  return BehaviourState::Running;
}

BehaviourState GraspBehaviour::step(ExecutionContext& ctx, const StepInput& in, StepOutput& out) {
  const ObjectBeliefState& b = *ctx.belief(object_);
  const std::string self = "object " + std::to_string(object_);
  if (in.held_object == object_) return BehaviourState::Succeeded;  // in hand
  if (in.held_object != 0)
    return fail(FailureReason::Gripper,
                "cannot grasp object " + std::to_string(object_) + " while holding " + std::to_string(in.held_object));
  switch (phase_) {
    case Phase::Start:
      if (!ctx.params.informative) {
        // Baseline without informative planning: straight to the (prior) mean, grasp there.
        prior_mean_ = b.mean;
        phase_ = Phase::Approach;
        spdlog::info("reactive: GraspObject({}) without informative planning: grasping at the mean {}", object_,
                     geometry::toString(b.mean));
        return BehaviourState::Again;
      }
      ctx.status.phase = "grasp " + std::to_string(object_) + ": waiting for a plan";
      // The planner counts a measurement at the start (w(0)): a miss from here is information.
      ctx.lookedAndMissed(in, object_);
      return requestPlan(ctx, in, out, reason_);
    case Phase::WaitPlan:
      if (plan_failure_) return fail(FailureReason::NoPlan, self + ": " + *plan_failure_);
      return BehaviourState::Running;  // hold still while the planner works
    case Phase::Follow: return follow(ctx, in, out, b);
    case Phase::Approach: return approach(ctx, in, out, b);
    case Phase::Face: {
      const Vec2 face_at = prior_mean_.value_or(b.mean);
      const Vec2 d = face_at - in.pose.position;
      const double bearing = geometry::wrapAngle(std::atan2(d.y(), d.x()) - in.pose.psi);
      ctx.status.phase = "grasp " + std::to_string(object_) + ": facing";
      if (std::abs(bearing) <= ctx.params.face_tolerance) {
        gripper_id_ = ctx.gripper(out, true, object_);
        gripper_answer_.reset();
        phase_ = Phase::WaitGrip;
        return BehaviourState::Running;
      }
      // The law turning in place towards the object (a disk sweeps no new area doing so).
      ctx.lawStep(in, out, face_at, DriveMode::kTurn);
      return BehaviourState::Running;
    }
    case Phase::WaitGrip:
      if (!gripper_answer_) return BehaviourState::Running;
      if (gripper_answer_->first) return BehaviourState::Running;  // succeeded once RobotState shows it held
      if (++grip_retries_ > ctx.params.max_grip_retries)
        return fail(FailureReason::Gripper,
                    "grasp of object " + std::to_string(object_) + " refused: " + gripper_answer_->second);
      // From another side: the same grasp point would be chosen again and refused again (issue
      // 10, rooms-hard: an object 1 cm from a wall, gripped from where the held object would
      // overlap the wall; every retry of the action drove back to that point).
      spdlog::info("reactive: grasp refused ({}); approaching again from another side than {}", gripper_answer_->second,
                   geometry::toString(approach_));
      failed_approaches_.push_back(approach_);
      ctx.recordFailedApproach(object_, approach_);
      phase_ = Phase::Approach;
      approach_for_mean_ = Vec2(kInf, kInf);
      return BehaviourState::Running;
  }
  return BehaviourState::Running;
}

BehaviourState GraspBehaviour::follow(ExecutionContext& ctx, const StepInput& in, StepOutput& out,
                                      const ObjectBeliefState& b) {
  const auto& P = ctx.params;
  const double r = ctx.robotRadius();
  const std::size_t F = waypoints_.size() - 1;  // index of x*
  if (k_ >= F) {
    // Past the last waypoint the target is x* (paper §V): approach it, measuring on the way;
    // the grasp itself waits until the object is localized.
    phase_ = Phase::Approach;
    return BehaviourState::Again;
  }
  const auto& w = waypoints_[k_];
  ctx.status.phase = "grasp " + std::to_string(object_) + ": waypoint " + std::to_string(k_) + "/" +
                     std::to_string(F - 1);
  std::optional<Visit> visit;
  if ((in.pose.position - w.position).norm() <= ctx.knowledge.controller.waypoint_tolerance) {
    // Plan and execution agree (issue 10, problem 2): within the tolerance, w(k) counts as
    // visited only where the measurement the planner predicted for it is taken, or where it
    // provably cannot be (then that is recorded with the condition that follows).
    visit = visitAt(ctx, in, b, w);
    if (visit->kind == Visit::DriveOn) {
      // The last few centimetres, straight with the law (the guide's path ends here anyway).
      if (!driving_on_) progress_->reset(in.time);
      driving_on_ = true;
      if (!ctx.drive(in, out, visit->aim, std::nullopt, (in.pose.position - visit->aim).norm(), *progress_))
        return BehaviourState::Running;
      visit->kind = Visit::NotTaken;
      visit->why = progress_->stallCause(in.time) + " on the way to it, " + visit->why;
    } else if (visit->kind == Visit::TurnOn) {
      if (turn_since_ < 0.0) turn_since_ = in.time;
      ctx.lawStep(in, out, w.mu_offline, DriveMode::kTurn);  // a disk turning sweeps no new area
      return BehaviourState::Running;
    }
  }
  if (visit) {
    turn_since_ = -1.0;
    driving_on_ = false;
    guide_->reset();  // the next leg has its own path and stall clock
    if (visit->kind == Visit::Missed) ctx.lookedAndMissed(in, object_);  // negative information
    // At w(k): the replanning conditions of paper §V-B against the plan's statistics.
    auto firing = ctx.monitor.atWaypoint(k_, b, w, waypoints_[k_ + 1].position, k_ + 1 < F, [&](const Vec2& p) {
      return ctx.map.nearSensedSince(p, r, plan_time_, ctx.beliefs());
    });
    if (visit->kind == Visit::NotTaken) {
      ++ctx.status.unmeasured_waypoints;
      spdlog::info("reactive: w({}) = {} passed without the measurement planned there: {}; {}", k_,
                   geometry::toString(w.position), visit->why,
                   firing ? std::string("condition ") + toString(firing->reason) + " follows"
                          : std::string("no replanning condition follows"));
    }
    if (firing && !P.replan) {
      spdlog::info("reactive: replanning is off (baseline): following the plan on");
      firing.reset();
    }
    if (firing) {
      if (ctx.plans > P.max_replans)
        return fail(FailureReason::CannotLocalize,
                    "object " + std::to_string(object_) + ": still replanning after " + std::to_string(ctx.plans) +
                        " plans");
      if (const auto same = ctx.wouldRepeat(in, object_)) {
        // The planner would answer with this very plan: follow it on towards x*, measuring.
        spdlog::info("reactive: {}: following the current plan on", *same);
      } else {
        return requestPlan(ctx, in, out, firing->reason);
      }
    }
    ++k_;
    return BehaviourState::Again;
  }
  // (reconstruction) The waypoints are viewpoints planned for the robot's bare disk, often with
  // centimetres to spare. The law alone can sit at a fixed point in front of such a gap (a
  // waypoint inside a wall's collar maps far away in model space), and a new plan from the same
  // start gives the same waypoint. So the robot follows the guide to w(k) (as for the grasp
  // approach), and a waypoint it still cannot reach is skipped: it is a place to measure from,
  // and the conditions at the next waypoint reached (or at x*) replan when the measurements it
  // would have given are missing.
  const auto rec = recovery_.step(ctx, in, out);
  if (rec == BackUp::State::Running) return BehaviourState::Running;
  if (rec == BackUp::State::Finished) guide_->reset();  // the next leg starts from here
  const GuideAnswer a = ctx.guide(*guide_, *progress_,
                                  {in.pose.position, w.position, r + P.approach_path_margin,
                                   ctx.narrowPathRadius(r + P.waypoint_path_margin), r, object_, in.time});
  if (ctx.drive(in, out, a.target, std::nullopt, a.remaining, *progress_)) {
    recovery_.startIfPressed(ctx, in);
    ++skipped_;
    ++ctx.status.unmeasured_waypoints;
    spdlog::info("reactive: {} towards w({}) = {}: skipping it and the measurement planned there ({} skipped)",
                 progress_->stallCause(in.time), k_, geometry::toString(w.position), skipped_);
    if (const auto firing = ctx.monitor.afterSkipping(skipped_, P.max_skipped_waypoints,
                                                      ctx.knowledge.controller.stall_time)) {
      if (ctx.plans > P.max_replans || !P.replan)
        return fail(FailureReason::Unreachable, "waypoints of object " + std::to_string(object_) + " cannot be reached");
      ctx.lookedAndMissed(in, object_);  // the next plan starts here: what is not seen from here is information
      if (const auto same = ctx.wouldRepeat(in, object_))
        return fail(FailureReason::Unreachable,
                    "waypoints of object " + std::to_string(object_) + " cannot be reached, and " + *same);
      skipped_ = 0;
      return requestPlan(ctx, in, out, firing->reason);
    }
    ++k_;
    guide_->reset();
  }
  return BehaviourState::Running;
}

BehaviourState GraspBehaviour::approach(ExecutionContext& ctx, const StepInput& in, StepOutput& out,
                                        const ObjectBeliefState& b) {
  const auto& P = ctx.params;
  const double r = ctx.robotRadius();
  const Vec2 grasp_at = prior_mean_.value_or(b.mean);
  // Chosen anew when the mean moved, and when what was sensed since makes the chosen pose unfit
  // (an unknown obstacle first seen on the approach: a 180 deg sensor sees the sides of a grasp
  // point only once there).
  if ((grasp_at - approach_for_mean_).norm() > P.approach_reselect_shift ||
      !graspPoseFits(ctx, object_, grasp_at, approach_, P.grasp_min_clearance)) {
    if (std::isfinite(approach_for_mean_.x()) && (grasp_at - approach_for_mean_).norm() <= P.approach_reselect_shift)
      spdlog::info("reactive: the grasp point {} of object {} no longer fits (sensed since it was chosen): choosing again",
                   geometry::toString(approach_), object_);
    std::vector<Vec2> failed = failed_approaches_;
    for (const auto& f : ctx.failedApproaches(object_)) failed.push_back(f);  // of earlier actions
    const auto point = graspPoint(ctx, object_, grasp_at, in.pose.position, failed);
    if (!point) return fail(FailureReason::Unreachable, "no free grasp point around object " + std::to_string(object_));
    approach_ = *point;
    approach_for_mean_ = grasp_at;
  }
  ctx.status.phase = "grasp " + std::to_string(object_) + ": approaching";
  if ((in.pose.position - approach_).norm() <= P.approach_tolerance) {
    if (P.informative) {
      // x* is a viewpoint too, the nearest of all: not seeing the object from here rules out the
      // region in view (and the replan below starts from the updated belief).
      ctx.lookedAndMissed(in, object_);
      if (const auto firing = ctx.monitor.atGraspPoint(b)) {
        // At x* and still det Sigma_i > eps: grasping is unsafe (paper §II-B); plan anew from
        // the online belief.
        const std::string evidence = "det Sigma_" + std::to_string(object_) + " = " + std::to_string(firing->value) +
                                     " > eps = " + std::to_string(firing->threshold) + " after " +
                                     std::to_string(ctx.plans) + " plans";
        if (ctx.plans > P.max_replans || !P.replan) return fail(FailureReason::CannotLocalize, evidence);
        // At x* already: a repeated request would bring the robot back here. First the camera
        // looks where the belief is (issue 10, rooms-hard: x* reached facing away from the mean,
        // a 270 deg view holding 40 % of the belief, the truth in the next room): turning to
        // face the mean is a new viewpoint, and its miss changes the belief the next request
        // carries. Only when that changes nothing is it reported with the evidence.
        if (const auto same = ctx.wouldRepeat(in, object_)) {
          if (!looked_at_mean_) {
            const Vec2 d = b.mean - in.pose.position;
            const double bearing = geometry::wrapAngle(std::atan2(d.y(), d.x()) - in.pose.psi);
            if (look_since_ < 0.0) {
              look_since_ = in.time;
              spdlog::info("reactive: at x* {} a new request would repeat the last; turning {:.2f} rad to face the "
                           "mean {} of object {} first",
                           geometry::toString(in.pose.position), bearing, geometry::toString(b.mean), object_);
            }
            if (std::abs(bearing) > P.face_tolerance &&
                in.time - look_since_ <= ctx.knowledge.controller.stall_time) {
              ctx.status.phase = "grasp " + std::to_string(object_) + ": looking towards the mean at x*";
              ctx.lawStep(in, out, b.mean, DriveMode::kTurn);  // a disk turning sweeps no new area
              return BehaviourState::Running;
            }
            looked_at_mean_ = true;  // the next step's view is taken facing the mean
            out.v = 0.0;
            out.omega = 0.0;
            return BehaviourState::Running;
          }
          return fail(FailureReason::CannotLocalize, evidence + " at x* " + geometry::toString(approach_) + "; " + *same);
        }
        return requestPlan(ctx, in, out, firing->reason);
      }
    }
    phase_ = Phase::Face;
    return BehaviourState::Again;
  }
  const auto rec = recovery_.step(ctx, in, out);
  if (rec == BackUp::State::Running) return BehaviourState::Running;
  if (rec == BackUp::State::Finished) guide_->reset();
  // Failing a path with room to spare, a narrow one as for the waypoints (a grasp point past a
  // tight doorway was sent straight at the wall).
  const GuideAnswer a = ctx.guide(*guide_, *progress_,
                                  {in.pose.position, approach_, r + P.approach_path_margin,
                                   ctx.narrowPathRadius(r + P.waypoint_path_margin), r, object_, in.time});
  if (ctx.drive(in, out, a.target, std::nullopt, a.remaining, *progress_)) {
    recovery_.startIfPressed(ctx, in);
    guide_->reset();
    failed_approaches_.push_back(approach_);
    ctx.recordFailedApproach(object_, approach_);
    spdlog::info("reactive: {} towards the grasp point {} of object {}", progress_->stallCause(in.time),
                 geometry::toString(approach_),
                 object_);
    if (++grip_retries_ > P.max_grip_retries)
      return fail(FailureReason::Unreachable, "cannot reach the grasp point " + geometry::toString(approach_) +
                                                  " of object " + std::to_string(object_) + " (" +
                                                  progress_->stallCause(in.time) + ")");
    approach_for_mean_ = Vec2(kInf, kInf);  // choose again
  }
  return BehaviourState::Running;
}

}  // namespace rimp::reactive

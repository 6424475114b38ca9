#include "rimp/reactive/action_executor.hpp"

#include "rimp/reactive/behaviours/carry_release.hpp"
#include "rimp/reactive/behaviours/disassemble.hpp"
#include "rimp/reactive/behaviours/grasp.hpp"
#include "rimp/reactive/execution_context.hpp"
#include "rimp/reactive/sensed_map.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace rimp::reactive {

const char* toString(FailureReason reason) {
  switch (reason) {
    case FailureReason::None: return "none";
    case FailureReason::Unreachable: return "unreachable";
    case FailureReason::CannotLocalize: return "cannot localize";
    case FailureReason::Blocked: return "blocked";
    case FailureReason::NoPlan: return "no plan";
    case FailureReason::Gripper: return "gripper";
    case FailureReason::Aborted: return "aborted";
  }
  return "?";
}

const char* toString(PlanReason reason) {
  switch (reason) {
    case PlanReason::Initial: return "initial";
    case PlanReason::Uncertainty: return "(i) uncertainty above the plan's";
    case PlanReason::MeanDeviation: return "(ii) mean deviates from the plan's";
    case PlanReason::WaypointInObstacle: return "(iii) next waypoint inside a sensed obstacle";
    case PlanReason::FixMode: return "Fix mode";
    case PlanReason::Stalled: return "no progress towards the waypoint";
  }
  return "?";
}

ActionExecutor::ActionExecutor(const scenario::Knowledge& knowledge, ExecutorParams params)
    : knowledge_(knowledge), params_(std::move(params)) {
  params_.validate();
  ReactiveParams rp = ReactiveParams::fromScenario(knowledge.robot, knowledge.controller);
  // The law's own stop radius is the tightest tolerance we need (the grasp approach); the
  // executor decides when a waypoint or a region counts as reached.
  rp.controller.goal_tolerance = std::min(rp.controller.goal_tolerance, params_.approach_tolerance);
  // The safety filter's guarantee needs its horizon to cover the time a command is held (one
  // simulator step; see ReactiveController::safetyScale).
  rp.safety_horizon = std::max(rp.safety_horizon, knowledge_.sim.dt);
  rp.validate();
  controller_ = std::make_unique<ReactiveController>(knowledge_.workspace.boundary, knowledge_.robot.radius, rp);
  tracker_ = std::make_unique<BeliefTracker>(knowledge_, params_.held_covariance,
                                             MissPolicy::fromSettings(params_, knowledge_.sensor));
  map_ = std::make_unique<SensedMap>(knowledge_, params_);
  ctx_ = std::make_unique<ExecutionContext>(knowledge_, params_, *controller_, *tracker_, *map_);
  updateFamiliar(StepInput{});
}

ActionExecutor::~ActionExecutor() = default;

const std::vector<ObjectBeliefState>& ActionExecutor::beliefs() const { return tracker_->beliefs(); }
const ObjectBeliefState* ActionExecutor::belief(int id) const { return tracker_->belief(id); }
void ActionExecutor::restoreBeliefs(const std::vector<ObjectBeliefState>& beliefs, double held_drift) {
  tracker_->restoreBeliefs(beliefs, held_drift);
}
void ActionExecutor::recordTaskRelease(int object, const std::string& region) {
  tracker_->setTaskRegion(object, region);
}
const ExecutorStatus& ActionExecutor::status() const { return ctx_->status; }

plan::PlanningMap ActionExecutor::planningMap(int except_object) const {
  return map_->planningMap(except_object, tracker_->beliefs(), last_pose_.position);
}

const std::vector<plan::PlannedWaypoint>& ActionExecutor::waypoints() const {
  static const std::vector<plan::PlannedWaypoint> kNone;
  if (!current_ || current_->agenda.empty()) return kNone;
  return current_->agenda.front()->waypoints();
}

std::vector<std::pair<int, Vec2>> ActionExecutor::putBacks() const {
  std::vector<std::pair<int, Vec2>> all = owed_put_backs_;
  if (current_)
    for (const auto& b : current_->agenda)
      if (const auto* release = dynamic_cast<const CarryReleaseBehaviour*>(b.get()))
        for (const auto& d : release->displaced())
          if (std::none_of(all.begin(), all.end(), [&](const auto& e) { return e.first == d.first; })) all.push_back(d);
  return all;
}

void ActionExecutor::restorePutBacks(const std::vector<std::pair<int, Vec2>>& put_backs) {
  for (const auto& [object, home] : put_backs) {
    const ObjectBeliefState* b = tracker_->belief(object);
    if (b == nullptr) continue;
    // Saved just before its put-back ended (the state is written when the gripper opens).
    if (!b->held && (b->mean - home).norm() <= knowledge_.controller.goal_tolerance) continue;
    if (std::none_of(owed_put_backs_.begin(), owed_put_backs_.end(), [&](const auto& e) { return e.first == object; }))
      owed_put_backs_.emplace_back(object, home);
  }
}

void ActionExecutor::startPutBacks(std::uint64_t id, int object) {
  Action a;
  a.id = id;
  a.kind = ActionKind::Release;  // no region: finish() records no placement
  a.object = object;
  begin(a, true);
}

void ActionExecutor::startAction(const Action& action) { begin(action, false); }

void ActionExecutor::begin(const Action& action, bool put_backs_only) {
  if (!seen_actions_.insert(action.id).second) return;  // a transient-local resend
  if (current_) {
    pending_outcome_ = ActionOutcome{current_->action.id, false, FailureReason::Aborted,
                                     "preempted by action " + std::to_string(action.id)};
  }
  current_ = std::make_unique<Current>();
  current_->action = action;
  ctx_->status = ExecutorStatus{};
  ctx_->plans = 0;
  ctx_->avoid.clear();
  // Put-backs owed from before a restart go with the first action that can do them: a task
  // release after its own release, a grasp before it (the gripper is empty then). A set-down (a
  // release without a region: something is held) leaves them owed.
  if (put_backs_only) {
    spdlog::info("reactive: action {}: the put-backs owed from before the restart ({})", action.id,
                 owed_put_backs_.size());
    current_->agenda.push_back(CarryReleaseBehaviour::putBacks(action.object, std::move(owed_put_backs_)));
    owed_put_backs_.clear();
    return;
  }
  if (action.kind == ActionKind::Grasp) {
    if (!owed_put_backs_.empty())
      current_->agenda.push_back(CarryReleaseBehaviour::putBacks(action.object, std::move(owed_put_backs_)));
    owed_put_backs_.clear();
    current_->agenda.push_back(std::make_unique<GraspBehaviour>(action.object));
  } else if (action.set_aside) {
    current_->agenda.push_back(std::make_unique<SetAsideBehaviour>(action.object, action.target));
  } else {
    if (action.take_again) current_->agenda.push_back(std::make_unique<TakeAgainBehaviour>(action.object, action.target));
    auto release = std::make_unique<CarryReleaseBehaviour>(action.object, action.target, true);
    if (!action.region.empty()) {
      release->owe(owed_put_backs_);
      owed_put_backs_.clear();
    }
    current_->agenda.push_back(std::move(release));
  }
  spdlog::info("reactive: action {} {}({}{}{})", action.id,
               action.kind == ActionKind::Grasp ? "GraspObject" : "ReleaseObject", action.object,
               action.kind == ActionKind::Grasp ? "" : ", ", action.region);
}

void ActionExecutor::onPlan(std::uint64_t request_id, const plan::PlanResult& result) {
  if (!current_ || current_->agenda.empty()) return;
  current_->agenda.front()->onPlan(*ctx_, request_id, result);
}

void ActionExecutor::onGripperResult(std::uint64_t command_id, bool accepted, const std::string& reason) {
  if (!current_ || current_->agenda.empty()) return;
  current_->agenda.front()->onGripper(command_id, accepted, reason);
}

StepOutput ActionExecutor::step(const StepInput& in) {
  StepOutput out;
  ctx_->now = in.time;
  ctx_->pose = in.pose;
  last_pose_ = in.pose;
  if (pending_outcome_) {
    out.outcome = pending_outcome_;
    pending_outcome_.reset();
  }
  updateFamiliar(in);
  // A grasp moves the object: what the map recorded of its surface where it stood (returns
  // taken while its belief was still elsewhere, which the belief explained once it converged)
  // is no obstacle any more. Once the belief rides in the gripper it explains nothing there,
  // and those returns stood in the way behind the carried pair, outside the field of view where
  // no ray carves them (issue 10, the bar's rotation-hard 171: the safety filter stopped the
  // robot for good on the spot the object was taken from).
  if (in.held_object != 0 && in.held_object != last_held_)
    if (const ObjectBeliefState* b = tracker_->belief(in.held_object); b != nullptr && !b->held)
      if (map_->forgetAround(b->mean, b->radius + params_.free_object_margin)) out.map_changed = true;
  last_held_ = in.held_object;
  if (tracker_->update(in.pose, in.held_object, in.camera)) out.beliefs_changed = true;
  if (in.scan && map_->update(in.pose, *in.scan, in.time, tracker_->beliefs())) out.map_changed = true;
  if (current_) runAgenda(in, out);
  if (!in.scan) {  // Safety: no scan, no motion.
    out.v = 0.0;
    out.omega = 0.0;
  }
  return out;
}

bool ActionExecutor::waitingForPeer() const {
  if (!current_) return !pending_outcome_;
  if (current_->agenda.empty()) return false;
  return current_->agenda.front()->waitingForPeer();
}

void ActionExecutor::updateFamiliar(const StepInput& in) {
  if (familiar_built_ && in.recognized.size() == map_->recognized().size()) return;
  familiar_built_ = true;
  map_->setRecognized(in.recognized);
  std::vector<Polygon> familiar;
  for (const auto& p : knowledge_.workspace.known) familiar.push_back(p.vertices);
  for (const auto& p : in.recognized) familiar.push_back(p.vertices);
  std::vector<double> radii;
  for (const auto& o : knowledge_.objects) radii.push_back(o.radius);
  controller_->setFamiliarPolygons(familiar, radii);
}

void ActionExecutor::runAgenda(const StepInput& in, StepOutput& out) {
  for (int guard = 0; guard < 8 && current_; ++guard) {  // a few instant transitions per step
    if (current_->agenda.empty()) {
      finish(out, true, FailureReason::None, "done");
      return;
    }
    Behaviour& b = *current_->agenda.front();
    if (tracker_->belief(b.object()) == nullptr) {
      finish(out, false, FailureReason::Unreachable, "object " + std::to_string(b.object()) + " does not exist");
      return;
    }
    switch (b.tick(*ctx_, in, out)) {
      case BehaviourState::Running: return;
      case BehaviourState::Again: continue;
      case BehaviourState::Succeeded: current_->agenda.pop_front(); continue;
      case BehaviourState::Failed: finish(out, false, b.result().reason, b.result().message); return;
    }
  }
}

void ActionExecutor::finish(StepOutput& out, bool ok, FailureReason reason, const std::string& message) {
  out.outcome = ActionOutcome{current_->action.id, ok, reason, message};
  // The placement record (what Fix mode must not undo, and must restore when it does): a task
  // release puts the object in its region, a task grasp takes it out. A release without a region
  // is a set-down step of the reactive layer's own (rimp-reactive's reconciliation), not the task's.
  const Action& a = current_->action;
  if (ok && a.kind == ActionKind::Release && !a.region.empty()) tracker_->setTaskRegion(a.object, a.region);
  if (ok && a.kind == ActionKind::Grasp) tracker_->setTaskRegion(a.object, "");
  if (ok) {
    spdlog::info("reactive: action {} succeeded", current_->action.id);
  } else {
    spdlog::warn("reactive: action {} failed ({}): {}", current_->action.id, toString(reason), message);
  }
  current_.reset();
  out.v = 0.0;
  out.omega = 0.0;
}

}  // namespace rimp::reactive

// rimp-reactive: the reactive controller process (paper §V). Executes SymbolicActions with the
// action executor, one control step per simulator step, and reports each action's outcome.
//
// Lockstep: the step for sim step k runs when step k's SensorBundle (clock, RobotState,
// LaserScan, ObjectMeasurements, ObstacleDetections) is in; its VelocityCommand is stamped k.
// Real time: a step per bundle, and zero velocity whenever the bundles stop coming.
//
// Restart-safe (issue 11): actions are identified by (the symbolic controller's incarnation,
// action_id) and each result names the action it answers that way. With --state FILE the online
// beliefs are kept in a file (transient-local history dies with its writer), so a restarted
// controller resumes from them. Each action is reconciled with the world before it runs: a
// release whose object already stands at the target is reported done at once; a release of an
// object not in the gripper first grasps it again (after putting down whatever else is held);
// a grasp of the object already held is done. A re-sent action equal to the one running (a
// restarted rimp-symbolic sends its pending action again) is adopted, not restarted. A
// restarted rimp-sim (a new incarnation on sensor/bundle) resets the lockstep bookkeeping, so
// the controller follows the new incarnation's step counter; one that did not resume (another
// world id in the bundle's clock) is a reset world: the controller stops and says so.
#include "rimp/app/cli.hpp"
#include "convert.hpp"
#include "timing.hpp"
#include "rimp/dds/node.hpp"
#include "rimp/reactive/reconcile.hpp"
#include "rimp/scenario/scenario.hpp"

#include <spdlog/cfg/env.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <iostream>
#include <sstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

namespace {

namespace rd = rimp::dds;
namespace msg = rimp::msg;
using Clock = std::chrono::steady_clock;

constexpr auto kStaleState = std::chrono::milliseconds(500);  // real time: no state => stop
constexpr std::uint64_t kBeliefEvery = 10;                    // steps between belief samples
constexpr auto kPeerWait = std::chrono::seconds(5);  // lockstep: longest hold for a peer's answer
// An unanswered gripper command is sent again after this (the same identity: rimp-sim applies a
// command once and answers a repeat). A command can be lost for good otherwise: rimp-sim ignores
// a restarted rimp-reactive's first commands while its SIGKILLed predecessor still counts as
// the controller (until the lease ends or it has been silent for the lockstep timeout), and the
// executor would wait for that answer forever (chaos.sh, lockstep rotation, rimp-reactive
// killed just after grasping a blocker: sim time stood still).
constexpr auto kGripperResend = std::chrono::seconds(1);
constexpr std::uint64_t kMapEvery = 20;                       // steps between map samples
constexpr auto kTimingEvery = std::chrono::seconds(2);  // wall time between writes of --timing

class ReactiveProcess {
 public:
  ReactiveProcess(const rimp::scenario::Knowledge& knowledge, rd::Node& node,
                  const rimp::reactive::ExecutorParams& params, std::string state_file)
      : knowledge_(knowledge), node_(node), executor_(knowledge, params), state_file_(std::move(state_file)) {
    loadStateFile();
    gripper_ = node_.createWriter(rd::topics::kGripper);
    plan_ = node_.createWriter(rd::topics::kPlanRequest);
    belief_ = node_.createWriter(rd::topics::kBelief);
    map_ = node_.createWriter(rd::topics::kMap);
    result_ = node_.createWriter(rd::topics::kResult);
    // Every input is validated at the DDS edge (rimp/dds/validate.hpp) against this scenario's
    // object ids; a rejected action is still answered, so the symbolic controller moves on.
    node_.setValidation(rd::ValidationContext{static_cast<int>(knowledge_.objects.size())});
    node_.subscribe(
        rd::topics::kAction,
        std::function<void(const msg::SymbolicAction&)>([this](const msg::SymbolicAction& a) { onAction(a); }),
        std::function<void(const msg::SymbolicAction&, const rd::Rejection&)>(
            [this](const msg::SymbolicAction& a, const rd::Rejection& why) {
              if (a.action_id() == 0) return;  // nothing to answer
              engage();
              if (!handled_actions_.insert({a.header().incarnation(), a.action_id()}).second) return;
              refuseAction(a, why.message);
            }));
    // The velocity writer appears only with the first action (onAction): until then rimp-sim
    // sees no controller and, in lockstep, holds time still, so no sim time passes while the
    // processes start, however long discovery takes (the symbolic controller's first action can
    // come seconds after its first TaskStatus on a loaded machine; engaging on that status let
    // the simulator's lockstep timeout step on without us, and the same seed gave another run).
    node_.subscribe(rd::topics::kWaypoints, std::function<void(const msg::WaypointBundle&)>(
                                                [this](const msg::WaypointBundle& b) {
      // Only answers to this incarnation's requests: a predecessor's (replayed by a live
      // planner) would carry the same small ids.
      if (b.request_incarnation() != node_.incarnation()) {
        spdlog::debug("rimp-reactive: ignoring plan {} for incarnation {:016x} (not ours)", b.request_id(),
                      b.request_incarnation());
        return;
      }
      timing_.onPlan(b);
      executor_.onPlan(b.request_id(), rimp::reactive_app::fromMsg(b));
      releaseHold();
    }));
    node_.subscribe(rd::topics::kGripperResult, std::function<void(const msg::GripperResult&)>(
                                                    [this](const msg::GripperResult& r) {
      if (r.command_incarnation() != node_.incarnation()) {
        spdlog::debug("rimp-reactive: ignoring gripper result {} for incarnation {:016x} (not ours)",
                      r.command_id(), r.command_incarnation());
        return;
      }
      if (gripper_pending_ && gripper_pending_->command_id() == r.command_id()) gripper_pending_.reset();
      executor_.onGripperResult(r.command_id(), r.accepted(), r.reason());
      releaseHold();
    }));
    // Step k's clock, state and sensors come in one SensorBundle (issue 14): one sample, one
    // wake-up per step.
    bundle_reader_ = node_.subscribe(rd::topics::kSensorBundle, std::function<void(const msg::SensorBundle&)>(
                                                                    [this](const msg::SensorBundle& b) { onBundle(b); }));
    node_.addTimer(std::chrono::milliseconds(200), [this] { resendGripper(); });
    if (!node_.settings().lockstep) {
      node_.addTimer(std::chrono::milliseconds(100), [this] {
        if (cmd_ && Clock::now() - last_state_at_ > kStaleState) publishCommand(last_step_, 0.0, 0.0);
      });
    } else {
      // A peer that never answers must not stop sim time for good.
      node_.addTimer(std::chrono::milliseconds(200), [this] {
        if (holding_ && Clock::now() - hold_since_ > kPeerWait) {
          spdlog::warn("rimp-reactive: no answer from {} within {} s; sim time runs on",
                       executor_.busy() ? "the planner or the simulator's gripper" : "the symbolic controller",
                       std::chrono::duration_cast<std::chrono::seconds>(kPeerWait).count());
          holding_ = false;
          publishCommand(last_step_, held_v_, held_omega_);
        }
      });
    }
    // Publish the prior beliefs once, so observers see every object from the start.
    for (const auto& b : executor_.beliefs()) {
      auto m = rimp::reactive_app::toMsg(b);
      belief_->publish(m);
    }
  }

  /// From now on each step runs on the thread that receives its bundle (Node::deliverOnReceive):
  /// the lockstep round trip wakes no other thread here. Called once set-up is done.
  void stepOnReceive() { node_.deliverOnReceive(bundle_reader_); }

 private:
  void engage() {
    if (!cmd_) cmd_ = node_.createWriter(rd::topics::kCmdVel);
  }

  // --- actions: identity, reconciliation with the world, sub-steps ---------------------------

  static bool sameContent(const msg::SymbolicAction& a, const msg::SymbolicAction& b) {
    return a.kind() == b.kind() && a.object_id() == b.object_id() && a.region() == b.region();
  }

  void publishResult(const msg::SymbolicAction& a, bool ok, msg::FailureReason reason, const std::string& message) {
    msg::ActionResult r;
    r.action_id(a.action_id());
    r.action_incarnation(a.header().incarnation());
    r.outcome(ok ? msg::OUTCOME_SUCCEEDED : msg::OUTCOME_FAILED);
    r.reason(reason);
    r.message(message);
    result_->publish(r);
  }

  void onAction(const msg::SymbolicAction& a) {
    engage();
    const std::uint64_t incarnation = a.header().incarnation();
    if (!handled_actions_.insert({incarnation, a.action_id()}).second) {
      spdlog::info("rimp-reactive: dropping action {} of incarnation {:016x}: already handled (a transient-local "
                   "replay)",
                   a.action_id(), incarnation);
      return;
    }
    if (world_reset_) {
      spdlog::error("rimp-reactive: dropping action {}: the world was reset", a.action_id());
      return;
    }
    const std::string problem = rimp::reactive_app::checkAction(a, knowledge_);
    if (!problem.empty()) {
      refuseAction(a, problem);
      return;
    }
    if (served_ && sameContent(served_->action, a)) {
      // A restarted rimp-symbolic sends its pending action again: carry on with the running one,
      // answering under the new identity.
      spdlog::info("rimp-reactive: action {} of incarnation {:016x} is the one running (action {} of {:016x}); "
                   "carrying on and answering the new one",
                   a.action_id(), incarnation, served_->action.action_id(), served_->action.header().incarnation());
      served_->action = a;
      return;
    }
    if (served_) {
      spdlog::info("rimp-reactive: action {} preempts action {}", a.action_id(), served_->action.action_id());
      publishResult(served_->action, false, msg::FAILURE_ABORTED,
                    "preempted by action " + std::to_string(a.action_id()));
      served_.reset();
    }
    if (queued_) {
      // Before the first RobotState (a restart): the replayed history of actions; only the
      // newest counts.
      spdlog::info("rimp-reactive: action {} superseded by action {} before it started", queued_->action_id(),
                   a.action_id());
    }
    queued_ = a;
    if (latest_state_) reconcile();
    releaseHold();
    // Lockstep: the step that came before the first action (kept unanswered: there was no
    // cmd_vel writer yet) runs now, not when rimp-sim next repeats it (up to 200 ms later:
    // issue 14). Its control-step clock starts now, with the action that completes its input.
    if (node_.settings().lockstep && !bundles_.empty()) {
      for (const auto& [step, bundle] : bundles_) timing_.arrived(step);
      tryStep();
    }
  }

  // Starts the queued action from the world as it is (the latest RobotState and the beliefs);
  // the decision is rimp::reactive::reconcileAction (execution/reconcile.hpp).
  void reconcile() {
    if (!queued_ || !latest_state_) return;
    const msg::SymbolicAction a = *queued_;
    queued_.reset();
    const auto main = rimp::reactive_app::fromMsg(a);
    const auto& p = latest_state_->pose();
    const auto r = rimp::reactive::reconcileAction(main, latest_state_->held_object(),
                                                   rimp::geometry::Pose2{{p.x(), p.y()}, p.psi()},
                                                   executor_.belief(main.object), knowledge_);
    if (r.verdict == rimp::reactive::Reconciliation::Verdict::Done) {
      spdlog::info("rimp-reactive: action {} reconciled with the world: {}; reporting it done", a.action_id(), r.why);
      // A release found done still records the task's placement (Fix mode then leaves it alone).
      if (a.kind() == msg::ACTION_RELEASE_OBJECT) executor_.recordTaskRelease(main.object, a.region());
      if (a.kind() == msg::ACTION_RELEASE_OBJECT && !executor_.putBacks().empty()) {
        // Killed while putting back what Fix mode moved for this release: those put-backs
        // first, then the release is reported done.
        Served s;
        s.action = a;
        rimp::reactive::Action put_backs = main;
        put_backs.id = next_exec_id_++;
        s.steps.push_back(put_backs);
        s.running = put_backs.id;
        served_ = std::move(s);
        executor_.startPutBacks(put_backs.id, main.object);
        return;
      }
      publishResult(a, true, msg::FAILURE_NONE, r.why + " (reconciled with the world)");
      return;
    }
    if (!r.why.empty()) spdlog::info("rimp-reactive: action {} reconciled with the world: {}", a.action_id(), r.why);
    Served s;
    s.action = a;
    for (auto x : r.steps) {
      x.id = next_exec_id_++;
      s.steps.push_back(x);
    }
    served_ = std::move(s);
    startNext();
  }

  void startNext() {
    served_->running = served_->steps.front().id;
    executor_.startAction(served_->steps.front());
  }

  // An outcome of the executor: a sub-step's moves on to the next, the action's goes out.
  void onOutcome(const rimp::reactive::ActionOutcome& o) {
    if (!served_ || o.action_id != served_->running) {
      spdlog::debug("rimp-reactive: outcome of superseded step {}: {}", o.action_id, o.message);
      return;
    }
    const bool last = served_->steps.size() == 1;
    if (o.succeeded && !last) {
      served_->steps.pop_front();
      startNext();
      return;
    }
    auto m = rimp::reactive_app::toMsg(o);
    m.action_id(served_->action.action_id());
    m.action_incarnation(served_->action.header().incarnation());
    if (!last) m.message("while re-planning after a restart: " + m.message());
    result_->publish(m);
    served_.reset();
  }

  // --- following the simulator -------------------------------------------------------------

  void onBundle(const msg::SensorBundle& b) {
    const auto& c = b.clock();
    if (world_ == 0) world_ = c.world();
    if (c.world() != world_ && !world_reset_) {
      world_reset_ = true;
      spdlog::error("rimp-reactive: the simulator restarted without resuming (world {:016x}, was {:016x}): "
                    "a reset world; this controller stops (zero velocity) and takes no more actions",
                    c.world(), world_);
      node_.setState(msg::NODE_ERROR, "world reset: the simulator restarted without --resume");
    }
    followSimulator(b.header().incarnation(), b.step());
    latest_state_ = b.state();
    last_state_at_ = Clock::now();
    timing_.arrived(b.step());  // the control step's clock starts with its (one) sensor message
    if (cmd_ && bundles_.empty()) {
      stepWith(b);  // the usual case, nothing else waiting: no copy of the bundle is kept (issue 14)
      return;
    }
    if (!node_.settings().lockstep) bundles_.clear();  // real time: only the latest counts
    bundles_[b.step()] = b;
    tryStep();
  }

  // A new rimp-sim incarnation on sensor/bundle: it resumed from a checkpoint (or the world was
  // reset, see the bundle's clock), so its steps start again below ours. Forget the old bookkeeping.
  void followSimulator(std::uint64_t incarnation, std::uint64_t step) {
    if (sim_incarnation_ == incarnation) return;
    if (sim_incarnation_ != 0) {
      spdlog::warn("rimp-reactive: rimp-sim restarted (incarnation {:016x}, was {:016x}); following its step "
                   "counter from step {} (we were at {})",
                   incarnation, sim_incarnation_, step, last_step_);
      bundles_.clear();
      last_step_ = 0;
      answered_ = false;
      holding_ = false;
    }
    sim_incarnation_ = incarnation;
  }
  bool fromCurrentSim(std::uint64_t incarnation) const {
    return sim_incarnation_ == 0 || incarnation == sim_incarnation_;
  }

  // --- the state file ----------------------------------------------------------------------

  void loadStateFile() {
    if (state_file_.empty()) return;
    std::ifstream in(state_file_);
    if (!in) return;  // first start
    try {
      const auto j = nlohmann::json::parse(in);
      std::vector<rimp::reactive::ObjectBeliefState> saved;
      for (const auto& e : j.at("beliefs")) {
        rimp::reactive::ObjectBeliefState b;
        b.id = e.at("id").get<int>();
        b.mean = {e.at("mean").at(0).get<double>(), e.at("mean").at(1).get<double>()};
        const auto& c = e.at("covariance");
        b.covariance << c.at(0).get<double>(), c.at(1).get<double>(), c.at(2).get<double>(), c.at(3).get<double>();
        b.localized = e.at("localized").get<bool>();
        b.held = e.at("held").get<bool>();
        b.placed = e.at("placed").get<bool>();
        b.task_region = e.value("task_region", std::string());
        if (!b.mean.allFinite() || !b.covariance.allFinite()) throw std::invalid_argument("non-finite belief");
        saved.push_back(b);
      }
      // A held object's mean is saved every kBeliefEvery steps while carrying (runStep) and at
      // each grasp and release this process saw: a release applied after the last save leaves
      // the object up to this far from its kept mean.
      const double held_drift = knowledge_.robot.v_max * static_cast<double>(kBeliefEvery + 1) * knowledge_.sim.dt;
      executor_.restoreBeliefs(saved, held_drift);
      // The put-backs owed (objects the task had placed that Fix mode moved): after the beliefs,
      // which say whether each is still away from its place.
      std::vector<std::pair<int, rimp::geometry::Vec2>> owed;
      for (const auto& e : j.value("put_backs", nlohmann::json::array())) {
        const rimp::geometry::Vec2 home{e.at("home").at(0).get<double>(), e.at("home").at(1).get<double>()};
        if (!home.allFinite()) throw std::invalid_argument("non-finite put-back place");
        owed.emplace_back(e.at("object").get<int>(), home);
      }
      executor_.restorePutBacks(owed);
      spdlog::info("rimp-reactive: resuming with the {} beliefs and {} owed put-backs kept in {}", saved.size(),
                   executor_.putBacks().size(), state_file_);
    } catch (const std::exception& e) {
      spdlog::warn("rimp-reactive: ignoring unreadable state file {}: {}", state_file_, e.what());
    }
  }

  void saveStateFile() {
    if (state_file_.empty()) return;
    nlohmann::json beliefs = nlohmann::json::array();
    for (const auto& b : executor_.beliefs()) {
      const auto& c = b.covariance;
      beliefs.push_back({{"id", b.id},
                         {"mean", {b.mean.x(), b.mean.y()}},
                         {"covariance", {c(0, 0), c(0, 1), c(1, 0), c(1, 1)}},
                         {"localized", b.localized},
                         {"held", b.held},
                         {"placed", b.placed},
                         {"task_region", b.task_region}});
    }
    nlohmann::json put_backs = nlohmann::json::array();
    for (const auto& [object, home] : executor_.putBacks())
      put_backs.push_back({{"object", object}, {"home", {home.x(), home.y()}}});
    const std::string tmp = state_file_ + ".tmp";
    {
      std::ofstream out(tmp);
      out << nlohmann::json{{"beliefs", beliefs}, {"put_backs", put_backs}}.dump() << "\n";
      if (!out) {
        spdlog::error("rimp-reactive: cannot write {}", tmp);
        return;
      }
    }
    std::rename(tmp.c_str(), state_file_.c_str());  // atomic: never a half-written state
  }

  void refuseAction(const msg::SymbolicAction& a, const std::string& problem) {
    spdlog::error("rimp-reactive: rejecting action {}: {}", a.action_id(), problem);
    publishResult(a, false, msg::FAILURE_INVALID_ACTION, problem);
  }

  // The gripper command still unanswered after kGripperResend goes out again (see there).
  void resendGripper() {
    if (!gripper_pending_ || Clock::now() - gripper_sent_at_ < kGripperResend) return;
    ++gripper_resends_;
    if (gripper_resends_ == 1 || gripper_resends_ % 10 == 0) {
      spdlog::warn("rimp-reactive: no answer to gripper command {} within {} s; sending it again ({} so far)",
                   gripper_pending_->command_id(),
                   std::chrono::duration_cast<std::chrono::seconds>(kGripperResend).count(), gripper_resends_);
    }
    gripper_->publish(*gripper_pending_);
    gripper_sent_at_ = Clock::now();
  }

  // Lockstep: the command of the held step goes out once the peer answered (see runStep).
  void releaseHold() {
    if (!holding_ || executor_.waitingForPeer()) return;
    holding_ = false;
    publishCommand(last_step_, held_v_, held_omega_);
  }

  void tryStep() {
    if (bundles_.empty() || !cmd_) return;
    if (node_.settings().lockstep) {
      // Every step not yet answered, oldest first (a bundle holds all of a step's sensors).
      for (auto it = bundles_.begin(); it != bundles_.end(); it = bundles_.erase(it)) stepWith(it->second);
    } else {
      // The latest step only; its own scan, so a stale scan cannot happen.
      stepWith(bundles_.rbegin()->second);
      bundles_.clear();
    }
  }

  // One bundle's step. Lockstep: a step already answered is only answered again (the sim asks
  // again), never run twice.
  void stepWith(const msg::SensorBundle& b) {
    if (node_.settings().lockstep) {
      const auto k = b.step();
      if (answered_ && k <= last_step_) {
        if (k == last_step_ && !holding_) publishCommand(k, last_v_, last_omega_);  // the sim asks again
        return;
      }
    }
    runStep(b.state(), &b.scan(), &b.objects(), &b.obstacles());
  }

  void runStep(const msg::RobotState& state, const msg::LaserScan* scan, const msg::ObjectMeasurements* objects,
               const msg::ObstacleDetections* obstacles) {
    node_.setSimTime(state.header().stamp());
    if (queued_) reconcile();
    const auto in = rimp::reactive_app::stepInput(state, scan, objects, obstacles);
    rimp::reactive::StepOutput out;
    try {
      out = executor_.step(in);
    } catch (const std::exception& e) {
      // Never a command the law did not produce: stop, report, keep serving.
      spdlog::error("rimp-reactive: step {} failed: {}", state.step(), e.what());
      out = rimp::reactive::StepOutput{};
    }
    if (world_reset_) {
      out.v = 0.0;
      out.omega = 0.0;
    }
    if (out.outcome) onOutcome(*out.outcome);
    // Lockstep: while the executor waits for another process (the next action, a plan, a
    // gripper answer) this step's command is held back, so sim time stands still during the
    // exchange and a run's sim time does not depend on message latency (same seed, same run).
    // The held command (zero: nothing moves while waiting) goes out when the answer arrives.
    timing_.stepDone(state.step(), node_.settings().lockstep && executor_.waitingForPeer());
    if (node_.settings().lockstep && executor_.waitingForPeer()) {
      // The hold's age counts from its first step: rimp-sim steps on without a command after
      // its lockstep timeout, and restarting the clock with each of those steps kept a hold
      // shorter than kPeerWait... for ever (a peer that never answers stopped the run).
      if (!holding_) hold_since_ = Clock::now();
      holding_ = true;
      held_v_ = out.v;
      held_omega_ = out.omega;
    } else {
      publishCommand(state.step(), out.v, out.omega);
    }
    if (out.plan_request) {
      auto m = rimp::reactive_app::toMsg(*out.plan_request);
      spdlog::info("rimp-reactive: plan request {} for object {} ({})", out.plan_request->request_id,
                   out.plan_request->request.object_id, rimp::reactive::toString(out.plan_request->reason));
      plan_->publish(m);
      timing_.requested(out.plan_request->request_id);
    }
    if (out.gripper) {
      auto m = rimp::reactive_app::toMsg(*out.gripper);
      gripper_->publish(m);
      gripper_pending_ = m;
      gripper_sent_at_ = Clock::now();
      gripper_resends_ = 0;
    }
    if (out.outcome) publishBeliefs();
    // A change of what is held is written at once: a restart right after a grasp or a release
    // must find it in the state file.
    std::string held;
    for (const auto& b : executor_.beliefs()) held += b.held ? 'h' : (b.placed ? 'p' : '-');
    if (held != held_flags_) {
      held_flags_ = held;
      saveStateFile();
    }
    beliefs_dirty_ = beliefs_dirty_ || out.beliefs_changed;
    map_dirty_ = map_dirty_ || out.map_changed;
    if (beliefs_dirty_ && state.step() >= last_belief_step_ + kBeliefEvery) publishBeliefs();
    // The held object's mean moves with the gripper every step without counting as a belief
    // change: it goes to the state file every kBeliefEvery steps all the same, so a restart knows
    // where a release it did not see left the object to within held_drift (loadStateFile).
    if (state.held_object() != 0 && state.step() >= last_belief_step_ + kBeliefEvery &&
        state.step() >= last_held_save_step_ + kBeliefEvery) {
      saveStateFile();
      last_held_save_step_ = state.step();
    }
    if (map_dirty_ && state.step() >= last_map_step_ + kMapEvery) {
      auto m = rimp::reactive_app::toMsg(executor_.planningMap(0), ++map_revision_);
      map_->publish(m);
      map_dirty_ = false;
      last_map_step_ = state.step();
    }
    const auto& phase = executor_.status().phase;
    if (phase != last_phase_) {
      spdlog::info("rimp-reactive: {}", phase.empty() ? "idle" : phase);
      last_phase_ = phase;
    }
    if (!timing_file_.empty() && Clock::now() - timing_written_ > kTimingEvery) {
      if (!timing_.write(timing_file_)) spdlog::error("rimp-reactive: cannot write {}", timing_file_);
      timing_written_ = Clock::now();
    }
    last_step_ = state.step();
    answered_ = true;
  }

  void publishBeliefs() {
    for (const auto& b : executor_.beliefs()) {
      auto m = rimp::reactive_app::toMsg(b);
      belief_->publish(m);
    }
    beliefs_dirty_ = false;
    last_belief_step_ = last_step_;
    saveStateFile();
  }

  void publishCommand(std::uint64_t step, double v, double omega) {
    msg::VelocityCommand c;
    c.step(step);
    c.v(v);
    c.omega(omega);
    cmd_->publish(c);
    last_v_ = v;
    last_omega_ = omega;
  }

  const rimp::scenario::Knowledge& knowledge_;
  rd::Node& node_;
  rimp::reactive::ActionExecutor executor_;
  rimp::reactive_app::StepTiming timing_;
  std::string timing_file_;
  Clock::time_point timing_written_{Clock::now()};

 public:
  const rimp::reactive_app::StepTiming& timing() const { return timing_; }
  /// --timing FILE: keeps what earlier incarnations wrote there and writes this one's now and
  /// then (a SIGKILL leaves no chance to write at exit), and at exit (main).
  void keepTiming(const std::string& path) {
    timing_file_ = path;
    const std::string problem = timing_.keepEarlier(path, node_.incarnation());
    if (!problem.empty()) spdlog::warn("rimp-reactive: ignoring unreadable timing file {}: {}", path, problem);
  }

 private:
  std::shared_ptr<rd::Writer<msg::VelocityCommand>> cmd_;
  std::shared_ptr<rd::Writer<msg::GripperCommand>> gripper_;
  std::optional<msg::GripperCommand> gripper_pending_;  // sent, not yet answered
  Clock::time_point gripper_sent_at_{};
  int gripper_resends_{0};
  std::shared_ptr<rd::Writer<msg::PlanRequest>> plan_;
  std::shared_ptr<rd::Writer<msg::ObjectBelief>> belief_;
  std::shared_ptr<rd::Writer<msg::MapUpdate>> map_;
  std::shared_ptr<rd::Writer<msg::ActionResult>> result_;
  rimp::dds::fdds::DataReader* bundle_reader_{nullptr};
  std::map<std::uint64_t, msg::SensorBundle> bundles_;  // by step; only unanswered ones are kept
  std::set<std::pair<std::uint64_t, std::uint64_t>> handled_actions_;  // (incarnation, action id)
  // The SymbolicAction being served and the executor actions it takes, the last one itself.
  struct Served {
    msg::SymbolicAction action;
    std::deque<rimp::reactive::Action> steps;
    std::uint64_t running{0};  // executor id of steps.front()
  };
  std::optional<Served> served_;
  std::optional<msg::SymbolicAction> queued_;  // waits for the first RobotState
  std::optional<msg::RobotState> latest_state_;
  std::uint64_t next_exec_id_{1};
  std::uint64_t sim_incarnation_{0};
  std::uint64_t world_{0};
  bool world_reset_{false};
  std::string state_file_;
  std::string held_flags_;
  Clock::time_point last_state_at_{Clock::now()};
  std::uint64_t last_step_{0};
  bool answered_{false};
  bool holding_{false};
  Clock::time_point hold_since_{};
  double held_v_{0.0}, held_omega_{0.0};
  double last_v_{0.0}, last_omega_{0.0};
  bool beliefs_dirty_{false}, map_dirty_{false};
  std::uint64_t last_belief_step_{0}, last_map_step_{0}, map_revision_{0};
  std::uint64_t last_held_save_step_{0};
  std::string last_phase_;
};

}  // namespace

int main(int argc, char** argv) {
  rd::SignalGuard signals;  // first: before any thread exists
  std::string scenario_file, state_file;
  bool no_replan = false, no_informative = false;
  std::string guide, timing_file;
  {
    CLI::App app("rimp-reactive: the reactive controller and action executor", "rimp-reactive");
    rimp::app::setup(app);
    app.add_option("SCENARIO", scenario_file, "scenario file (YAML)")->required()->option_text("SCENARIO.yaml");
    app.add_option("--state", state_file, "keep the online beliefs in FILE and resume from it after a restart")
        ->option_text("FILE");
    app.add_flag("--no-replan", no_replan, "baseline: never ask for a new plan (conditions (i)-(iii) are only logged)");
    app.add_flag("--no-informative", no_informative, "baseline: no informative plan; grasp at the object's prior mean");
    app.add_option("--guide", guide,
                   "global guide of the law: grid (a grid path) or none (the paper's law alone); "
                   "default: the scenario's executor.guide, else grid")
        ->check(CLI::IsMember({"grid", "none"}));
    app.add_option("--timing", timing_file,
                   "write the control step's wall time (last sensor message of step k to cmd_vel k: "
                   "p50/p99/max) and the planner's setup and search time per request to FILE (JSON), every 2 s "
                   "and at exit; a restarted rimp-reactive keeps the earlier incarnations' figures there")
        ->option_text("FILE");
    if (const int rc = rimp::app::parse(app, argc, argv); rc >= 0) return rc;
  }
  // SPDLOG_LEVEL=debug (or trace) in the environment shows the executor's debug lines: every
  // stop of the control law with its status, every guide path (run.sh and batch pass it on).
  spdlog::cfg::load_env_levels();
  rimp::scenario::Knowledge knowledge;
  try {
    knowledge = rimp::scenario::loadKnowledge(scenario_file);  // no truth: the controller never sees it
  } catch (const rimp::scenario::ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  // The scenario's executor section, then the command line's baselines and guide on top.
  rimp::reactive::ExecutorParams params = rimp::reactive::ExecutorParams::fromScenario(knowledge);
  params.replan = !no_replan;
  params.informative = !no_informative;
  if (!guide.empty()) params.guide = guide;
  try {
    rd::Node node("rimp-reactive", rd::DdsSettings::fromEnvironment());
    signals.onSignal([&node](int) { node.requestStop(); });
    if (!params.replan || !params.informative) {
      spdlog::info("rimp-reactive: baseline mode:{}{}", params.replan ? "" : " no replanning",
                   params.informative ? "" : " no informative planning");
    }
    spdlog::info("rimp-reactive: executor parameters (scenario section executor:, defaults elsewhere):");
    std::istringstream lines(params.describe());
    for (std::string line; std::getline(lines, line);) spdlog::info("  {}", line);
    ReactiveProcess process(knowledge, node, params, state_file);
    if (!timing_file.empty()) process.keepTiming(timing_file);
    node.enableStatus();
    node.setState(msg::NODE_READY, "controller for scenario " + knowledge.name);
    process.stepOnReceive();
    // Returns once no step runs on the receive thread any more: `process` (the executor a step
    // works on) is destroyed right after.
    node.spin();
    if (!timing_file.empty() && !process.timing().write(timing_file))
      spdlog::error("rimp-reactive: cannot write {}", timing_file);
  } catch (const rd::DdsError& e) {
    std::cerr << "rimp-reactive: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "rimp-reactive: " << scenario_file << ": " << e.what() << "\n";
    return 2;
  }
  return 0;
}

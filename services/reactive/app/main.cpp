// rimp-reactive: the reactive controller process (paper §V). Executes SymbolicActions with the
// action executor, one control step per simulator step, and reports each action's outcome.
//
// Lockstep: the step for sim step k runs once RobotState, LaserScan, ObjectMeasurements and
// ObstacleDetections of step k are all in; its VelocityCommand is stamped k. Real time: a step
// per RobotState with the latest sensors, and zero velocity whenever the state goes stale.
#include "rimp/app/cli.hpp"
#include "convert.hpp"
#include "rimp/dds/node.hpp"
#include "rimp/scenario/scenario.hpp"

#include <spdlog/spdlog.h>

#include <iostream>
#include <map>
#include <optional>

namespace {

namespace rd = rimp::dds;
namespace msg = rimp::msg;
using Clock = std::chrono::steady_clock;

constexpr auto kStaleState = std::chrono::milliseconds(500);  // real time: no state => stop
constexpr std::uint64_t kBeliefEvery = 10;                    // steps between belief samples
constexpr auto kPeerWait = std::chrono::seconds(5);  // lockstep: longest hold for a peer's answer
constexpr std::uint64_t kMapEvery = 20;                       // steps between map samples

class ReactiveProcess {
 public:
  ReactiveProcess(const rimp::scenario::Knowledge& knowledge, rd::Node& node,
                  const rimp::reactive::ExecutorParams& params)
      : knowledge_(knowledge), node_(node), executor_(knowledge, params) {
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
              if (!handled_actions_.insert(a.action_id()).second) return;
              refuseAction(a.action_id(), why.message);
            }));
    // The velocity writer appears only with the first action (onAction): until then rimp-sim
    // sees no controller and, in lockstep, holds time still, so no sim time passes while the
    // processes start, however long discovery takes (the symbolic controller's first action can
    // come seconds after its first TaskStatus on a loaded machine; engaging on that status let
    // the simulator's lockstep timeout step on without us, and the same seed gave another run).
    node_.subscribe(rd::topics::kWaypoints, std::function<void(const msg::WaypointBundle&)>(
                                                [this](const msg::WaypointBundle& b) {
      executor_.onPlan(b.request_id(), rimp::reactive_app::fromMsg(b));
      releaseHold();
    }));
    node_.subscribe(rd::topics::kGripperResult, std::function<void(const msg::GripperResult&)>(
                                                    [this](const msg::GripperResult& r) {
      executor_.onGripperResult(r.command_id(), r.accepted(), r.reason());
      releaseHold();
    }));
    node_.subscribe(rd::topics::kScan, std::function<void(const msg::LaserScan&)>([this](const msg::LaserScan& m) {
      scans_[m.step()] = m;
      tryStep();
    }));
    node_.subscribe(rd::topics::kObjects, std::function<void(const msg::ObjectMeasurements&)>(
                                              [this](const msg::ObjectMeasurements& m) {
      objects_[m.step()] = m;
      tryStep();
    }));
    node_.subscribe(rd::topics::kObstacles, std::function<void(const msg::ObstacleDetections&)>(
                                                [this](const msg::ObstacleDetections& m) {
      obstacles_[m.step()] = m;
      tryStep();
    }));
    node_.subscribe(rd::topics::kRobotState, std::function<void(const msg::RobotState&)>(
                                                 [this](const msg::RobotState& s) {
      states_[s.step()] = s;
      last_state_at_ = Clock::now();
      tryStep();
    }));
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

 private:
  void engage() {
    if (!cmd_) cmd_ = node_.createWriter(rd::topics::kCmdVel);
  }

  void onAction(const msg::SymbolicAction& a) {
    engage();
    if (!handled_actions_.insert(a.action_id()).second) return;  // transient-local replay
    const std::string problem = rimp::reactive_app::checkAction(a, knowledge_);
    if (!problem.empty()) {
      refuseAction(a.action_id(), problem);
      return;
    }
    executor_.startAction(rimp::reactive_app::fromMsg(a));
    releaseHold();
  }

  void refuseAction(std::uint64_t action_id, const std::string& problem) {
    spdlog::error("rimp-reactive: rejecting action {}: {}", action_id, problem);
    msg::ActionResult r;
    r.action_id(action_id);
    r.outcome(msg::OUTCOME_FAILED);
    r.reason(msg::FAILURE_INVALID_ACTION);
    r.message(problem);
    result_->publish(r);
  }

  // Lockstep: the command of the held step goes out once the peer answered (see runStep).
  void releaseHold() {
    if (!holding_ || executor_.waitingForPeer()) return;
    holding_ = false;
    publishCommand(last_step_, held_v_, held_omega_);
  }

  void tryStep() {
    if (states_.empty() || !cmd_) return;
    if (node_.settings().lockstep) {
      // The oldest step with every sensor in.
      for (auto it = states_.begin(); it != states_.end();) {
        const auto k = it->first;
        if (answered_ && k <= last_step_) {
          if (k == last_step_ && !holding_) publishCommand(k, last_v_, last_omega_);  // the sim asks again
          it = states_.erase(it);
          continue;
        }
        if (!scans_.count(k) || !objects_.count(k) || !obstacles_.count(k)) return;
        runStep(it->second, &scans_[k], &objects_[k], &obstacles_[k]);
        it = states_.erase(it);
      }
    } else {
      const auto& state = states_.rbegin()->second;
      const msg::LaserScan* scan = scans_.empty() ? nullptr : &scans_.rbegin()->second;
      const msg::ObjectMeasurements* objects = objects_.empty() ? nullptr : &objects_.rbegin()->second;
      const msg::ObstacleDetections* obstacles = obstacles_.empty() ? nullptr : &obstacles_.rbegin()->second;
      if (scan != nullptr && scan->step() + 2 < state.step()) scan = nullptr;  // stale scan: stop
      runStep(state, scan, objects, obstacles);
      states_.clear();
    }
    prune();
  }

  void runStep(const msg::RobotState& state, const msg::LaserScan* scan, const msg::ObjectMeasurements* objects,
               const msg::ObstacleDetections* obstacles) {
    node_.setSimTime(state.header().stamp());
    const auto in = rimp::reactive_app::stepInput(state, scan, objects, obstacles);
    rimp::reactive::StepOutput out;
    try {
      out = executor_.step(in);
    } catch (const std::exception& e) {
      // Never a command the law did not produce: stop, report, keep serving.
      spdlog::error("rimp-reactive: step {} failed: {}", state.step(), e.what());
      out = rimp::reactive::StepOutput{};
    }
    // Lockstep: while the executor waits for another process (the next action, a plan, a
    // gripper answer) this step's command is held back, so sim time stands still during the
    // exchange and a run's sim time does not depend on message latency (same seed, same run).
    // The held command (zero: nothing moves while waiting) goes out when the answer arrives.
    if (node_.settings().lockstep && executor_.waitingForPeer()) {
      holding_ = true;
      hold_since_ = Clock::now();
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
    }
    if (out.gripper) {
      auto m = rimp::reactive_app::toMsg(*out.gripper);
      gripper_->publish(m);
    }
    if (out.outcome) {
      auto m = rimp::reactive_app::toMsg(*out.outcome);
      result_->publish(m);
      publishBeliefs();
    }
    beliefs_dirty_ = beliefs_dirty_ || out.beliefs_changed;
    map_dirty_ = map_dirty_ || out.map_changed;
    if (beliefs_dirty_ && state.step() >= last_belief_step_ + kBeliefEvery) publishBeliefs();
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

  void prune() {
    // Sensor samples older than the last answered step are of no further use.
    auto drop = [this](auto& m) {
      while (!m.empty() && answered_ && m.begin()->first + 2 < last_step_) m.erase(m.begin());
    };
    drop(scans_);
    drop(objects_);
    drop(obstacles_);
  }

  const rimp::scenario::Knowledge& knowledge_;
  rd::Node& node_;
  rimp::reactive::ActionExecutor executor_;
  std::shared_ptr<rd::Writer<msg::VelocityCommand>> cmd_;
  std::shared_ptr<rd::Writer<msg::GripperCommand>> gripper_;
  std::shared_ptr<rd::Writer<msg::PlanRequest>> plan_;
  std::shared_ptr<rd::Writer<msg::ObjectBelief>> belief_;
  std::shared_ptr<rd::Writer<msg::MapUpdate>> map_;
  std::shared_ptr<rd::Writer<msg::ActionResult>> result_;
  std::map<std::uint64_t, msg::RobotState> states_;
  std::map<std::uint64_t, msg::LaserScan> scans_;
  std::map<std::uint64_t, msg::ObjectMeasurements> objects_;
  std::map<std::uint64_t, msg::ObstacleDetections> obstacles_;
  std::set<std::uint64_t> handled_actions_;
  Clock::time_point last_state_at_{Clock::now()};
  std::uint64_t last_step_{0};
  bool answered_{false};
  bool holding_{false};
  Clock::time_point hold_since_{};
  double held_v_{0.0}, held_omega_{0.0};
  double last_v_{0.0}, last_omega_{0.0};
  bool beliefs_dirty_{false}, map_dirty_{false};
  std::uint64_t last_belief_step_{0}, last_map_step_{0}, map_revision_{0};
  std::string last_phase_;
};

}  // namespace

int main(int argc, char** argv) {
  rd::SignalGuard signals;  // first: before any thread exists
  std::string scenario_file;
  rimp::reactive::ExecutorParams params;
  {
    CLI::App app("rimp-reactive: the reactive controller and action executor", "rimp-reactive");
    rimp::app::setup(app);
    app.add_option("SCENARIO", scenario_file, "scenario file (YAML)")->required()->option_text("SCENARIO.yaml");
    bool no_replan = false, no_informative = false;
    app.add_flag("--no-replan", no_replan, "baseline: never ask for a new plan (conditions (i)-(iii) are only logged)");
    app.add_flag("--no-informative", no_informative, "baseline: no informative plan; grasp at the object's prior mean");
    if (const int rc = rimp::app::parse(app, argc, argv); rc >= 0) return rc;
    if (no_replan) params.replan = false;
    if (no_informative) params.informative = false;
  }
  rimp::scenario::Knowledge knowledge;
  try {
    knowledge = rimp::scenario::loadKnowledge(scenario_file);  // no truth: the controller never sees it
  } catch (const rimp::scenario::ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  try {
    rd::Node node("rimp-reactive", rd::DdsSettings::fromEnvironment());
    signals.onSignal([&node](int) { node.requestStop(); });
    if (!params.replan || !params.informative) {
      spdlog::info("rimp-reactive: baseline mode:{}{}", params.replan ? "" : " no replanning",
                   params.informative ? "" : " no informative planning");
    }
    ReactiveProcess process(knowledge, node, params);
    node.enableStatus();
    node.setState(msg::NODE_READY, "controller for scenario " + knowledge.name);
    node.spin();
  } catch (const rd::DdsError& e) {
    std::cerr << "rimp-reactive: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "rimp-reactive: " << scenario_file << ": " << e.what() << "\n";
    return 2;
  }
  return 0;
}

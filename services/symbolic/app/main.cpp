// rimp-symbolic: the symbolic controller process (paper §III). Translates the scenario's task
// once, then commands one manipulation action at a time and follows the automaton on results.
//
// Restart-safe: every TaskStatus carries the controller's state. Transient-local history lives
// only as long as its writer, so a restarted rimp-symbolic cannot get its own last TaskStatus
// back from DDS once it died; with --state FILE it also keeps that last TaskStatus (JSON) in a
// file and resumes from it instead of starting over. A TaskStatus still held by a live writer
// on the domain is used too. Results are matched by (incarnation, action id), so duplicates and
// stale results are ignored, and logged.
//
// Reconciliation on restart (issue 11): the saved state holds the action in flight and the
// incarnation that sent it. A result for it that arrived while this process was down (rimp-
// reactive's last results stay available, transient-local) is applied as if it had come in
// time; without one, the world decides: a grasp whose object is in the gripper, or a release
// whose object is out of it and at the target, is done. Otherwise the same action is sent again
// under the new incarnation (rimp-reactive carries on with it if it is the one running) and a
// result for either identity counts. So a finished action is never sent again, nor judged
// failed.
#include "rimp/app/cli.hpp"
#include "rimp/dds/convert.hpp"
#include "rimp/dds/json.hpp"
#include "rimp/dds/node.hpp"
#include "rimp/scenario/scenario.hpp"
#include "rimp/symbolic/controller.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <map>
#include <optional>

namespace {

namespace rd = rimp::dds;
namespace msg = rimp::msg;
namespace sym = rimp::symbolic;
using Clock = std::chrono::steady_clock;

constexpr auto kResumeWindow = std::chrono::milliseconds(1500);  // wait for a previous TaskStatus
constexpr auto kInFlightWindow = std::chrono::seconds(5);       // ... and results, for an action in flight
constexpr auto kHistoryGrace = std::chrono::milliseconds(300);   // after a match: its history arrives

class SymbolicProcess {
 public:
  SymbolicProcess(const rimp::scenario::Knowledge& knowledge, sym::SymbolicController controller, rd::Node& node,
                  std::string state_file)
      : knowledge_(knowledge), controller_(std::move(controller)), node_(node), state_file_(std::move(state_file)) {
    loadStateFile();
    // Every input is validated at the DDS edge (rimp/dds/validate.hpp) against this scenario's
    // object ids: a forged or broken result, belief or state is counted, logged and not used.
    node_.setValidation(rd::ValidationContext{static_cast<int>(knowledge_.objects.size())});
    action_ = node_.createWriter(rd::topics::kAction);
    status_ = node_.createWriter(rd::topics::kTaskStatus);
    node_.subscribe(rd::topics::kTaskStatus, std::function<void(const msg::TaskStatus&)>(
                                                 [this](const msg::TaskStatus& s) { onPreviousStatus(s); }));
    result_reader_ = node_.subscribe(rd::topics::kResult, std::function<void(const msg::ActionResult&)>(
                                             [this](const msg::ActionResult& r) { onResult(r); }));
    node_.subscribe(rd::topics::kBelief, std::function<void(const msg::ObjectBelief&)>(
                                             [this](const msg::ObjectBelief& b) {
      means_[b.object_id()] = rd::fromMsg(b.mean());
      held_flags_[b.object_id()] = b.held();
    }));
    // The robot state and the clock come in the simulator's SensorBundle (one sample per step),
    // of which this process needs only the latest, and that only when it decides or reports:
    // taken then (followSimulator(); and each tick, to notice a world reset), never per step
    // (issue 14).
    bundle_ = node_.subscribeLatest(rd::topics::kSensorBundle);
    // Blocks are temporary (symbolic.md §3): a newly identified obstacle changes the world
    // model, so what failed before may work now.
    node_.subscribe(rd::topics::kMap, std::function<void(const msg::MapUpdate& m)>([this](const msg::MapUpdate& m) {
      const std::size_t polygons = m.world_map().polygons().size();
      if (polygons > known_polygons_ && !controller_.blocks().empty()) {
        spdlog::info("rimp-symbolic: the map gained an obstacle; clearing {} temporary blocks",
                     controller_.blocks().size());
        controller_.clearBlocks();
      }
      known_polygons_ = std::max(known_polygons_, polygons);
      // Any change of the map counts for retrying a blocked action (issue 10, problem 5): an
      // attempt that began before it was made on a map rimp-reactive no longer has.
      if (m.world_map().revision() != map_revision_) {
        map_revision_ = m.world_map().revision();
        controller_.onWorldChange();
      }
    }));
    started_at_ = Clock::now();
    node_.addTimer(std::chrono::milliseconds(50), [this] { tick(); });
  }

 private:
  // A TaskStatus written by an earlier incarnation of this process (ours are skipped).
  void onPreviousStatus(const msg::TaskStatus& s) {
    if (resumed_ || decided_once_ || s.header().seq() == 0) return;
    if (own_statuses_ > 0) return;
    previous_ = s;
  }

  // The newest SensorBundle, if one came since the last look: robot, held object, sim time, and
  // the world's identity. A simulator that restarted without resuming is another world
  // (SimClock.world): the automaton state no longer describes it. Say so and stop, instead of
  // waiting for results.
  void followSimulator() {
    const auto b = bundle_();
    if (!b) return;
    const auto& state = b->state();
    robot_ = rd::fromMsg(state.pose()).position;
    held_ = state.held_object();
    node_.setSimTime(state.header().stamp());
    const auto& c = b->clock();
    if (world_ == 0) world_ = c.world();
    if (c.world() == world_ || stopped_) return;
    stopped_ = true;
    spdlog::error("rimp-symbolic: the simulator restarted without resuming (world {:016x}, was {:016x}): the "
                  "task stops here",
                  c.world(), world_);
    msg::TaskStatus s;
    s.automaton_state(static_cast<uint32_t>(std::max(0, controller_.state().automaton_state)));
    s.distance(controller_.distance());
    s.phase(msg::TASK_STOPPED);
    s.current_action_id(current_action_id_);
    s.last_result_id(last_result_id_);
    s.message("world reset: the simulator restarted without --resume");
    s.controller_state(controller_.state().serialize());
    status_->publish(s);
    node_.setState(msg::NODE_ERROR, s.message());
  }

  void tick() {
    followSimulator();
    if (!decided_once_ && !stopped_) {
      // Without --state, a TaskStatus of an earlier incarnation can only come over DDS: wait for
      // one a while. With --state the file is the record (written before every status goes
      // out, see send()): no file, or a finished task in it, means no earlier incarnation of
      // this run published a status, so there is nothing to wait for (a fresh run decides at
      // once instead of 1.5 s later: issue 14).
      if (!previous_ && state_file_.empty() && Clock::now() - started_at_ < kResumeWindow) return;
      // An action in flight: before deciding about it, the results rimp-reactive kept
      // (transient-local, they come once its writer matched) and the world (RobotState).
      const bool in_flight = previous_ && previous_->controller_state().find("\npending ") != std::string::npos;
      if (in_flight && Clock::now() - started_at_ >= kInFlightWindow && !window_logged_) {
        spdlog::warn("rimp-symbolic: no rimp-reactive results or robot state within {} s of starting; deciding "
                     "about the action in flight without them",
                     std::chrono::duration_cast<std::chrono::seconds>(kInFlightWindow).count());
        window_logged_ = true;
      }
      if (in_flight && Clock::now() - started_at_ < kInFlightWindow) {
        if (rd::Node::matchedWriters(result_reader_) == 0 || !held_) {
          matched_at_.reset();
          return;
        }
        if (!matched_at_) matched_at_ = Clock::now();
        if (Clock::now() - *matched_at_ < kHistoryGrace) return;
      }
      // The cost of a candidate is the robot's distance to it (symbolic.md), so the first
      // decision needs the robot's position. A fresh task starts where the scenario puts the
      // robot; a restarted process waits (bounded) for the simulator's bundle: the robot may be
      // anywhere by now.
      if (!robot_ && previous_ && Clock::now() - started_at_ < kInFlightWindow) return;
      if (!robot_) {
        if (previous_) {
          spdlog::warn("rimp-symbolic: no robot state within {} s of starting; deciding with the robot at the "
                       "scenario's start pose",
                       std::chrono::duration_cast<std::chrono::seconds>(kInFlightWindow).count());
        }
        robot_ = knowledge_.robot.initial_pose.position;
      }
      if (previous_) resume(*previous_);
      decided_once_ = true;
      if (!reconcile()) decide();
    }
  }

  // The TaskStatus a previous run of this process published last, kept in --state FILE.
  void loadStateFile() {
    if (state_file_.empty()) return;
    std::ifstream in(state_file_);
    if (!in) return;  // first run
    try {
      const auto j = nlohmann::json::parse(in);
      msg::TaskStatus s;
      s.header().seq(j.at("header").at("seq").get<std::uint64_t>());
      s.header().incarnation(j.at("header").value("incarnation", std::uint64_t{0}));
      s.automaton_state(j.at("automaton_state").get<uint32_t>());
      s.current_action_id(j.at("current_action_id").get<std::uint64_t>());
      s.last_result_id(j.at("last_result_id").get<std::uint64_t>());
      s.controller_state(j.at("controller_state").get<std::string>());
      s.current_action(j.value("current_action", std::string()));
      const std::string phase = j.at("phase").get<std::string>();
      if (phase == "TASK_ACCOMPLISHED" || phase == "TASK_INFEASIBLE") {
        spdlog::info("rimp-symbolic: {} records a finished task ({}); starting over", state_file_, phase);
        return;
      }
      previous_ = s;
    } catch (const std::exception& e) {
      spdlog::warn("rimp-symbolic: ignoring unreadable state file {}: {}", state_file_, e.what());
    }
  }

  void saveStateFile(const msg::TaskStatus& s) const {
    if (state_file_.empty()) return;
    const std::string tmp = state_file_ + ".tmp";
    {
      std::ofstream out(tmp);
      out << rd::toJson(s).dump() << "\n";
      if (!out) {
        spdlog::error("rimp-symbolic: cannot write {}", tmp);
        return;
      }
    }
    std::rename(tmp.c_str(), state_file_.c_str());  // atomic: never a half-written state
  }

  void resume(const msg::TaskStatus& s) {
    try {
      controller_.restore(sym::ControllerState::parse(s.controller_state()));
      next_action_id_ = std::max(next_action_id_, s.current_action_id() + 1);
      last_result_id_ = s.last_result_id();
      resumed_ = true;
      spdlog::info("rimp-symbolic: resuming from automaton state {} (last action {} of incarnation {:016x}{})",
                   s.automaton_state(), s.current_action_id(), s.header().incarnation(),
                   controller_.hasPending() ? ", in flight" : "");
      if (controller_.hasPending() && s.current_action_id() != 0) {
        inherited_ = std::make_pair(s.header().incarnation(), s.current_action_id());
        current_text_ = s.current_action();
      }
    } catch (const std::invalid_argument& e) {
      spdlog::warn("rimp-symbolic: previous TaskStatus unusable ({}); starting over", e.what());
    }
  }

  // After a resume with an action in flight: its result if it came while we were down, else
  // the world, else send it again. Returns true when it decided (or re-sent) already.
  bool reconcile() {
    if (!inherited_ || !controller_.hasPending()) return false;
    const auto [incarnation, id] = *inherited_;
    for (const auto& r : early_results_) {
      if (r.action_incarnation() == incarnation && r.action_id() == id) {
        spdlog::info("rimp-symbolic: action {} of incarnation {:016x} ({}) ended while this process was down: {}",
                     id, incarnation, current_text_, r.outcome() == msg::OUTCOME_SUCCEEDED ? "succeeded" : "failed");
        apply(r);
        return true;
      }
    }
    const auto pending = controller_.pendingDecision();
    const auto& a = *pending->action.action;
    std::string done;
    if (held_) {
      if (a.kind == sym::ActionPredicate::Kind::Grasp && *held_ == a.object) {
        done = "object " + std::to_string(a.object) + " is in the gripper";
      } else if (a.kind == sym::ActionPredicate::Kind::Release && *held_ != a.object) {
        const auto* region = knowledge_.region(a.region);
        auto it = means_.find(a.object);
        const bool held = held_flags_.count(a.object) && held_flags_.at(a.object);
        if (region != nullptr && it != means_.end() && !held &&
            (it->second - region->centroid()).norm() <= 1.5 * knowledge_.controller.goal_tolerance) {
          done = "object " + std::to_string(a.object) + " is out of the gripper, at " + a.region;
        }
      }
    }
    if (!done.empty()) {
      spdlog::info("rimp-symbolic: action {} of incarnation {:016x} ({}) was done while this process was down ({}); "
                   "following it",
                   id, incarnation, current_text_, done);
      msg::ActionResult r;
      r.action_id(id);
      r.action_incarnation(incarnation);
      r.outcome(msg::OUTCOME_SUCCEEDED);
      apply(r);
      return true;
    }
    spdlog::info("rimp-symbolic: action {} of incarnation {:016x} ({}) has no result yet; sending it again under "
                 "this incarnation (a result for either counts)",
                 id, incarnation, current_text_);
    send(*pending);
    return true;
  }

  double cost(const sym::CandidateAction& a) const {
    if (!a.action || !robot_) return 0.0;
    if (a.action->kind == sym::ActionPredicate::Kind::Grasp) {
      auto it = means_.find(a.action->object);
      const auto* prior = knowledge_.object(a.action->object);
      const Vec2 mean = it != means_.end() ? it->second : (prior != nullptr ? prior->mean : *robot_);
      return (mean - *robot_).norm();
    }
    const auto* region = knowledge_.region(a.action->region);
    return region != nullptr ? (region->centroid() - *robot_).norm() : 0.0;
  }

  void decide() { send(controller_.next([this](const sym::CandidateAction& a) { return cost(a); })); }

  void send(const sym::Decision& d) {
    followSimulator();  // the status's stamp
    msg::TaskStatus s;
    s.automaton_state(static_cast<uint32_t>(std::max(0, controller_.state().automaton_state)));
    s.distance(d.distance);
    s.last_result_id(last_result_id_);
    std::optional<msg::SymbolicAction> command;
    if (d.kind == sym::DecisionKind::Command && d.action.action) {
      const auto& a = *d.action.action;
      msg::SymbolicAction m;
      m.action_id(next_action_id_++);
      m.kind(a.kind == sym::ActionPredicate::Kind::Grasp ? msg::ACTION_GRASP_OBJECT : msg::ACTION_RELEASE_OBJECT);
      m.object_id(a.object);
      m.region(a.region);
      if (const auto* region = knowledge_.region(a.region)) m.target(rd::toMsg(region->centroid()));
      m.automaton_state(static_cast<uint32_t>(std::max(0, d.automaton_from)));
      m.next_state(static_cast<uint32_t>(std::max(0, d.automaton_to)));
      current_action_id_ = m.action_id();
      current_text_ = a.toString();
      command = m;
      spdlog::info("rimp-symbolic: action {} {} (d_F {} -> {}{})", m.action_id(), current_text_, d.distance,
                   d.next_distance, d.fallback_level > 0 ? ", fallback level " + std::to_string(d.fallback_level) : "");
      s.phase(msg::TASK_RUNNING);
      s.message(!d.retried.empty() ? "retrying " + d.retried
                : d.fallback_level > 0 ? "fallback level " + std::to_string(d.fallback_level) : "");
      if (!d.retried.empty()) spdlog::info("rimp-symbolic: retrying {}", d.retried);
    } else if (d.kind == sym::DecisionKind::Accomplished) {
      current_text_.clear();
      s.phase(msg::TASK_ACCOMPLISHED);
      s.message("task accomplished");
      spdlog::info("rimp-symbolic: task accomplished");
    } else {
      current_text_.clear();
      s.phase(msg::TASK_INFEASIBLE);
      s.message("task cannot be accomplished: " + d.message);
      spdlog::error("rimp-symbolic: task cannot be accomplished: {}", d.message);
    }
    s.current_action_id(current_action_id_);
    s.current_action(current_text_);
    std::string blocked;
    for (const auto& b : controller_.blocks()) blocked += (blocked.empty() ? "" : ", ") + b.predicate;
    s.blocked_actions(blocked);
    s.controller_state(controller_.state().serialize());
    ++own_statuses_;
    // Write-ahead: the state file names the action before it goes out, so a restart right
    // after sending still knows which (incarnation, id) a result it finds answers.
    s.header().incarnation(node_.incarnation());
    saveStateFile(s);
    if (command) action_->publish(*command);
    status_->publish(s);
    node_.setState(msg::NODE_ACTIVE, s.message());
  }

  void onResult(const msg::ActionResult& r) {
    followSimulator();
    if (stopped_) return;
    if (!decided_once_) {
      early_results_.push_back(r);  // reconcile() looks for the result of the inherited action
      return;
    }
    const bool ours = r.action_incarnation() == node_.incarnation() && r.action_id() == current_action_id_;
    const bool inherited = inherited_ && r.action_incarnation() == inherited_->first && r.action_id() == inherited_->second;
    if (current_action_id_ == 0 || !controller_.hasPending() || !(ours || inherited)) {
      spdlog::info("rimp-symbolic: ignoring the result of action {} of incarnation {:016x}: {}", r.action_id(),
                   r.action_incarnation(),
                   !controller_.hasPending() ? "no action in flight"
                                             : "not the action in flight (" + std::to_string(current_action_id_) + ")");
      return;  // duplicate or stale
    }
    apply(r);
  }

  void apply(const msg::ActionResult& r) {
    inherited_.reset();
    last_result_id_ = r.action_id();
    if (r.outcome() == msg::OUTCOME_SUCCEEDED) {
      spdlog::info("rimp-symbolic: action {} {} succeeded", r.action_id(), current_text_);
      controller_.onSuccess();
    } else {
      spdlog::warn("rimp-symbolic: action {} {} failed: {}", r.action_id(), current_text_, r.message());
      controller_.onFailure();
    }
    decide();
  }

  using Vec2 = rimp::geometry::Vec2;
  const rimp::scenario::Knowledge& knowledge_;
  sym::SymbolicController controller_;
  rd::Node& node_;
  std::shared_ptr<rd::Writer<msg::SymbolicAction>> action_;
  std::shared_ptr<rd::Writer<msg::TaskStatus>> status_;
  std::optional<Vec2> robot_;
  std::map<int, Vec2> means_;
  std::optional<msg::TaskStatus> previous_;
  std::optional<int> held_;                // from RobotState
  eprosima::fastdds::dds::DataReader* result_reader_{nullptr};
  std::function<std::optional<msg::SensorBundle>()> bundle_;  // the latest SensorBundle, when wanted
  std::optional<Clock::time_point> matched_at_;
  bool window_logged_{false};
  std::uint64_t world_{0};
  bool stopped_{false};
  std::map<int, bool> held_flags_;         // from the beliefs
  std::vector<msg::ActionResult> early_results_;  // heard before the first decision
  // The action in flight when an earlier incarnation stopped: (its incarnation, id).
  std::optional<std::pair<std::uint64_t, std::uint64_t>> inherited_;
  bool resumed_{false};
  bool decided_once_{false};
  int own_statuses_{0};
  Clock::time_point started_at_;
  std::uint64_t next_action_id_{1};
  std::uint64_t current_action_id_{0};
  std::uint64_t last_result_id_{0};
  std::string current_text_;
  std::string state_file_;
  std::size_t known_polygons_{0};
  std::uint64_t map_revision_{0};
};

}  // namespace

int main(int argc, char** argv) {
  rd::SignalGuard signals;  // first: before any thread exists
  std::string scenario_path, state_file;
  int max_states = sym::kDefaultMaxStates;
  {
    CLI::App app("rimp-symbolic: the symbolic controller (the task's automaton, actions, task status)", "rimp-symbolic");
    rimp::app::setup(app);
    app.add_option("SCENARIO", scenario_path, "scenario file (YAML)")->required()->option_text("SCENARIO.yaml");
    app.add_option("--state", state_file, "keep the task state here and resume from it after a restart")
        ->option_text("FILE");
    app.add_option("--max-states", max_states, "state limit of the task's translation (exit 2 with a message)")
        ->transform(rimp::app::integer<int>(1, 10'000'000))
        ->option_text("N")
        ->capture_default_str();
    if (const int rc = rimp::app::parse(app, argc, argv); rc >= 0) return rc;
  }
  rimp::scenario::Knowledge knowledge;
  try {
    knowledge = rimp::scenario::loadKnowledge(scenario_path);
  } catch (const rimp::scenario::ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  std::optional<sym::SymbolicController> controller;
  try {
    sym::PredicateSet predicates;
    for (const auto& o : knowledge.objects) predicates.objects.push_back(o.id);
    for (const auto& r : knowledge.regions) predicates.regions.push_back(r.name);
    sym::ControllerOptions options;
    options.max_states = max_states;
    options.max_retries = knowledge.executor.action_retries;
    controller.emplace(sym::SymbolicController::fromTask(knowledge.task, predicates, options));
  } catch (const std::exception& e) {
    std::cerr << scenario_path << ": task: " << e.what() << "\n";
    return 2;
  }
  try {
    rd::Node node("rimp-symbolic", rd::DdsSettings::fromEnvironment());
    signals.onSignal([&node](int) { node.requestStop(); });
    const auto explanation = controller->explain();
    SymbolicProcess process(knowledge, std::move(*controller), node, state_file);
    node.enableStatus();
    node.setState(msg::NODE_READY, "task " + knowledge.task + " (" + std::to_string(explanation.automaton_states) +
                                       " automaton states, d_F " + std::to_string(explanation.initial_distance) + ")");
    node.spin();
  } catch (const rd::DdsError& e) {
    std::cerr << "rimp-symbolic: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

// rimp wait NODE... : blocks until every named process reports NODE_READY or NODE_ACTIVE.
// rimp monitor      : one live progress line until the task ends; the exit code says how.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <set>
#include <unistd.h>

#include "commands.hpp"
#include "progress.hpp"
#include "rimp/scenario/scenario.hpp"
#include "rimp/dds/json.hpp"
#include "rimp/dds/node.hpp"

namespace rimp::cli {

namespace {

int wait(std::set<std::string> waiting, double timeout) {
  auto settings = dds::DdsSettings::fromEnvironment();
  dds::Node node("rimp-wait", settings);
  const auto stop_hook = onStopSignal([&node] { node.requestStop(); });
  node.subscribe(dds::topics::kNodeStatus, std::function<void(const msg::NodeStatus&)>([&](const msg::NodeStatus& s) {
    if (s.state() == msg::NODE_READY || s.state() == msg::NODE_ACTIVE) waiting.erase(s.node());
    if (s.state() == msg::NODE_ERROR && waiting.count(s.node())) {
      std::cerr << "rimp wait: " << s.node() << " reports an error: " << s.message() << "\n";
      node.requestStop();
    }
    if (waiting.empty()) node.requestStop();
  }));
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  while (node.spinOnce(std::chrono::milliseconds(50)) && std::chrono::steady_clock::now() < end) {
  }
  if (!waiting.empty()) {
    std::cerr << "rimp wait: not ready within " << timeout << " s:";
    for (const auto& n : waiting) std::cerr << " " << n;
    std::cerr << "\n";
    return 1;
  }
  return 0;
}

int monitor(double time_limit, bool quiet, const std::string& scenario_file) {
  if (time_limit <= 0 && !scenario_file.empty()) {
    try {
      time_limit = scenario::loadKnowledge(scenario_file).sim.time_limit;
    } catch (const scenario::ScenarioError& e) {
      std::cerr << e.what() << "\n";
      return 2;
    }
  }
  auto settings = dds::DdsSettings::fromEnvironment();
  settings.monitor = true;
  dds::Node node("rimp-monitor", settings);
  const auto stop_hook = onStopSignal([&node] { node.requestStop(); });
  ProgressState progress;
  double& sim_time = progress.sim_time;
  int exit_code = -1;
  std::set<std::pair<std::uint64_t, std::uint64_t>> replans;  // (incarnation, request id)
  std::uint64_t world = 0;
  std::string last_message;
  std::uint32_t collisions = 0;  // the simulator's count, from RobotState
  // The clock and the collision count come in the simulator's SensorBundle (its parts' own
  // topics are written every step only while someone reads them there). Only the latest one
  // counts: taken every 50 ms and before a task's end is judged, not woken per step (issue 14).
  auto latest_bundle = node.subscribeLatest(dds::topics::kSensorBundle);
  const auto follow = [&] {
    const auto bundle = latest_bundle();
    if (!bundle) return;
    const msg::SensorBundle& b = *bundle;
    collisions = b.state().collisions();
    const auto& c = b.clock();
    sim_time = c.time();
    // Another world id: a simulator that restarted without --resume. Its world is reset (the
    // robot back at the start, objects where the scenario puts them): the run cannot go on.
    if (world == 0) world = c.world();
    if (c.world() != world && exit_code < 0) {
      exit_code = 8;
      char ids[64];
      std::snprintf(ids, sizeof ids, "world %016llx, was %016llx", static_cast<unsigned long long>(c.world()),
                    static_cast<unsigned long long>(world));
      last_message = std::string("world reset: rimp-sim restarted without --resume (") + ids + ")";
      node.requestStop();
    }
    // >=: a simulator whose own limit is the same holds at exactly that time.
    if (time_limit > 0 && sim_time >= time_limit - 1e-9) {
      exit_code = 3;
      last_message = "time limit of " + std::to_string(time_limit) + " s sim time reached";
      node.requestStop();
    }
  };
  node.addTimer(std::chrono::milliseconds(50), follow);
  // The simulator holds at its own limit and says so in its status, which is reliable and
  // transient-local: a monitor that joined after the last clock sample (best-effort, volatile; in
  // lockstep the simulator can run its whole limit before the monitor has matched) learns it too.
  node.subscribe(dds::topics::kNodeStatus, std::function<void(const msg::NodeStatus&)>([&](const msg::NodeStatus& s) {
    if (exit_code >= 0 || s.node() != "rimp-sim" || s.message() != "time limit reached") return;
    sim_time = std::max(sim_time, s.header().stamp());
    exit_code = 3;
    last_message = "the simulator's time limit reached";
    node.requestStop();
  }));
  node.subscribe(dds::topics::kTaskStatus, std::function<void(const msg::TaskStatus&)>([&](const msg::TaskStatus& s) {
    follow();  // the collision count as of now
    progress.action = s.current_action().empty() ? "-" : s.current_action();
    progress.distance = s.distance();
    if (s.phase() == msg::TASK_ACCOMPLISHED) {
      // A run with any collision is never accomplished, whatever the symbolic layer says.
      exit_code = collisions > 0 ? 7 : 0;  // run.sh's "violation"
      last_message = collisions > 0 ? "task reported accomplished, but the robot collided (" + std::to_string(collisions) +
                                          " collision steps): not accomplished"
                                    : "task accomplished";
      node.requestStop();
    } else if (s.phase() == msg::TASK_INFEASIBLE) {
      exit_code = 1;
      last_message = s.message();
      node.requestStop();
    }
  }));
  node.subscribe(dds::topics::kAction, std::function<void(const msg::SymbolicAction&)>(
                                           [&](const msg::SymbolicAction& a) { progress.target = a.object_id(); }));
  node.subscribe(dds::topics::kBelief, std::function<void(const msg::ObjectBelief&)>(
                                           [&](const msg::ObjectBelief& b) {
    progress.beliefs[b.object_id()] = ProgressState::Belief{b.det_covariance(), b.held()};
  }));
  node.subscribe(dds::topics::kPlanRequest, std::function<void(const msg::PlanRequest&)>([&](const msg::PlanRequest& r) {
    // Replans are the paper's conditions (i)-(iii) and stalls; initial and Fix-mode plans are not.
    if (r.reason() != msg::PLAN_INITIAL && r.reason() != msg::PLAN_FIX_MODE) replans.insert({r.header().incarnation(), r.request_id()});
    progress.replans = replans.size();
  }));
  // Its own NodeStatus, so what it rejected (malformed statuses, clocks, beliefs) is counted
  // where every process's rejections are.
  node.enableStatus();
  node.setState(msg::NODE_READY, "monitoring");
  auto last_print = std::chrono::steady_clock::now();
  ChangedLines lines;
  const bool tty = isatty(fileno(stdout));
  while (node.spinOnce(std::chrono::milliseconds(50))) {
    if (quiet || std::chrono::steady_clock::now() - last_print < std::chrono::milliseconds(250)) continue;
    last_print = std::chrono::steady_clock::now();
    const std::string line = progressLine(progress);
    if (!lines.changed(line)) continue;
    if (tty) {
      std::printf("\r%s", line.c_str());
    } else {
      std::printf("%s\n", line.c_str());
    }
    std::fflush(stdout);
  }
  if (tty && !quiet) std::printf("\n");
  if (exit_code < 0) {
    std::cout << "monitor stopped before the task ended\n";
    return 4;
  }
  std::cout << "t = " << sim_time << " s: " << last_message << "\n";
  return exit_code;
}

// Ends the process once its node is gone (wait() and monitor() return after its destructor):
// Fast DDS's participant factory, destroyed at exit, sleeps 100 ms in RTPSDomain::stopAll even
// with no participant left, which run.sh waited out after each of its five readiness checks
// and at the end of every run (issue 14). Output is flushed first; nothing else is left.
[[noreturn]] void exitNow(int code) {
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  std::_Exit(code);
}

}  // namespace

void addWait(CLI::App& rimp, int& /*exit_code: exitNow() ends the process*/) {
  auto* sub = rimp.add_subcommand("wait", "until each named process reports ready (exit 1 on time-out or error)");
  struct WaitArgs {
    std::vector<std::string> nodes;
    double timeout{30.0};
  };
  auto a = std::make_shared<WaitArgs>();
  sub->add_option("NODE", a->nodes, "process names, e.g. rimp-sim")->required()->option_text("NODE");
  sub->add_option("--timeout", a->timeout, "seconds")->transform(app::seconds())->option_text("S")->capture_default_str();
  sub->callback([a] { exitNow(wait(std::set<std::string>(a->nodes.begin(), a->nodes.end()), a->timeout)); });
}

void addMonitor(CLI::App& rimp, int& /*exit_code: exitNow() ends the process*/) {
  auto* sub = rimp.add_subcommand(
      "monitor", "live progress line until the task ends; exit 0 accomplished, 1 infeasible, 3 time limit, 4 stopped, "
      "8 world reset (rimp-sim restarted without --resume)");
  struct MonitorArgs {
    double time_limit{-1.0};
    bool quiet{false};
    std::string scenario;
  };
  auto a = std::make_shared<MonitorArgs>();
  sub->add_option("--time-limit", a->time_limit, "sim seconds before exit 3 (default: --scenario's, else none)")
      ->transform(app::seconds())
      ->option_text("S");
  sub->add_option("--scenario", a->scenario, "take the time limit from this scenario's sim.time_limit")
      ->option_text("FILE");
  sub->add_flag("--quiet", a->quiet, "no progress line, only the outcome");
  sub->callback([a] { exitNow(monitor(a->time_limit, a->quiet, a->scenario)); });
}

}  // namespace rimp::cli

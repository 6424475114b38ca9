// rimp wait NODE... : blocks until every named process reports NODE_READY or NODE_ACTIVE.
// rimp monitor      : one live progress line until the task ends; the exit code says how.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <set>
#include <unistd.h>

#include "commands.hpp"
#include "rimp/dds/json.hpp"
#include "rimp/dds/node.hpp"

namespace rimp::cli {

int wait(const Args& args) {
  std::set<std::string> waiting;
  double timeout = 30.0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--timeout" && i + 1 < args.size()) {
      if (!parseDouble("wait", "--timeout", args[++i], timeout) || timeout <= 0) return 2;
    } else if (args[i].rfind("--", 0) == 0) {
      std::cerr << "rimp wait: unknown option '" << args[i] << "' (usage: rimp wait NODE... [--timeout S])\n";
      return 2;
    } else {
      waiting.insert(args[i]);
    }
  }
  if (waiting.empty()) {
    std::cerr << "usage: rimp wait NODE... [--timeout S]\n";
    return 2;
  }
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

int monitor(const Args& args) {
  double time_limit = -1.0;  // sim seconds
  bool quiet = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--time-limit" && i + 1 < args.size()) {
      if (!parseDouble("monitor", "--time-limit", args[++i], time_limit) || time_limit <= 0) return 2;
    } else if (args[i] == "--quiet") {
      quiet = true;
    } else {
      std::cerr << "rimp monitor: unknown argument '" << args[i] << "' (usage: rimp monitor [--time-limit S] [--quiet])\n";
      return 2;
    }
  }
  auto settings = dds::DdsSettings::fromEnvironment();
  settings.monitor = true;
  dds::Node node("rimp-monitor", settings);
  const auto stop_hook = onStopSignal([&node] { node.requestStop(); });
  double sim_time = 0.0;
  std::string action = "-";
  long distance = -1;
  int exit_code = -1;
  std::set<std::pair<std::uint64_t, std::uint64_t>> replans;  // (incarnation, request id)
  std::uint64_t world = 0;
  std::map<int, double> det;
  int target = 0;
  std::string last_message;
  node.subscribe(dds::topics::kClock, std::function<void(const msg::SimClock&)>([&](const msg::SimClock& c) {
    sim_time = c.time();
    // Another world id: a simulator that restarted without --resume. Its world is reset (the
    // robot back at the start, objects where the scenario puts them): the run cannot go on.
    if (world == 0) world = c.world();
    if (c.world() != world && exit_code < 0) {
      exit_code = 6;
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
  }));
  node.subscribe(dds::topics::kTaskStatus, std::function<void(const msg::TaskStatus&)>([&](const msg::TaskStatus& s) {
    action = s.current_action().empty() ? "-" : s.current_action();
    distance = s.distance();
    if (s.phase() == msg::TASK_ACCOMPLISHED) {
      exit_code = 0;
      last_message = "task accomplished";
      node.requestStop();
    } else if (s.phase() == msg::TASK_INFEASIBLE) {
      exit_code = 1;
      last_message = s.message();
      node.requestStop();
    }
  }));
  node.subscribe(dds::topics::kAction, std::function<void(const msg::SymbolicAction&)>(
                                           [&](const msg::SymbolicAction& a) { target = a.object_id(); }));
  node.subscribe(dds::topics::kBelief, std::function<void(const msg::ObjectBelief&)>(
                                           [&](const msg::ObjectBelief& b) { det[b.object_id()] = b.det_covariance(); }));
  node.subscribe(dds::topics::kPlanRequest, std::function<void(const msg::PlanRequest&)>([&](const msg::PlanRequest& r) {
    // Replans are the paper's conditions (i)-(iii) and stalls; initial and Fix-mode plans are not.
    if (r.reason() != msg::PLAN_INITIAL && r.reason() != msg::PLAN_FIX_MODE) replans.insert({r.header().incarnation(), r.request_id()});
  }));
  auto last_print = std::chrono::steady_clock::now();
  const bool tty = isatty(fileno(stdout));
  while (node.spinOnce(std::chrono::milliseconds(50))) {
    if (quiet || std::chrono::steady_clock::now() - last_print < std::chrono::milliseconds(250)) continue;
    last_print = std::chrono::steady_clock::now();
    char line[256];
    std::snprintf(line, sizeof line, "t = %7.2f s | %-28s | d_F %3ld | det Sigma_%d %-9.3g | replans %zu", sim_time,
                  action.c_str(), distance, target, det.count(target) ? det[target] : 0.0, replans.size());
    if (tty) {
      std::printf("\r%s", line);
    } else {
      std::printf("%s\n", line);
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

}  // namespace rimp::cli

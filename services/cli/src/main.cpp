// rimp: the command for people. Thin dispatch to one function per subcommand.
#include <spdlog/spdlog.h>

#include <iostream>
#include <map>

#include "commands.hpp"
#include "rimp/dds/node.hpp"

namespace rimp::cli {
namespace {
rimp::dds::SignalGuard* g_signals = nullptr;
}
StopHook::~StopHook() {
  if (g_signals != nullptr) g_signals->onSignal(nullptr);
}
std::unique_ptr<StopHook> onStopSignal(std::function<void()> stop) {
  if (g_signals != nullptr) g_signals->onSignal([stop = std::move(stop)](int) { stop(); });
  return std::make_unique<StopHook>();
}
}  // namespace rimp::cli

namespace {

void usage(std::ostream& out) {
  out << "usage: rimp <command> [options]\n\n"
         "commands:\n"
         "  topics [--timeout S]                   what is on the domain: topic, type, writers, readers, QoS\n"
         "  echo TOPIC [--count N] [--timeout S]   messages as JSON lines (TOPIC: rt/rimp/robot/state or robot/state)\n"
         "  pub cmd_vel V OMEGA [--duration S]     drive the robot: answer every RobotState with (V, OMEGA)\n"
         "  pub gripper grasp|release ID           one gripper command; prints the simulator's answer\n"
         "  scenario check FILE...                 validate scenario files (exit 2 on the first invalid one)\n"
         "  wait NODE... [--timeout S]             until each named process reports ready (exit 1 on time-out)\n"
         "  monitor [--time-limit S] [--quiet]     live progress line; exit 0 accomplished, 1 infeasible, 3 time limit,\n"
         "                                         6 world reset (rimp-sim restarted without --resume)\n"
         "  record --out FILE.mcap [--duration S]  every topic into an MCAP file (JSON messages) until SIGINT/SIGTERM\n"
         "  render RUN [--at T1,T2,... [--panels [--per-row N]]] [--out DIR] [--scenario FILE]\n"
         "                                         pictures of a run: map.png/.svg, det_sigma.png, mu_deviation.png;\n"
         "                                         map_t<T>.png per --at time, or with --panels one map_panels.png/.svg\n"
         "  run SCENARIO [--seed N] [--realtime] [--time-limit S] [--out DIR] [--lan | --discovery-server ADDR]\n"
         "                                         the four processes on one scenario (same as deploy/run.sh)\n"
         "  batch SCENARIO [--runs N] [--seed S]   N runs with randomized truth: success rate, times, replans\n"
         "  task explain SCENARIO                  automaton sizes, initial distance, nominal action sequence\n"
         "  ltl2ba [--hoa|--spin|--dot] [--task] FORMULA\n"
         "                                         translate an LTL formula to a Buchi automaton\n\n"
         "environment: RIMP_DOMAIN_ID (0..232, default 0), RIMP_DDS_PROFILE (loopback|lan|discovery_server),\n"
         "             RIMP_DISCOVERY_SERVER (IP:PORT), RIMP_CLOCK_MODE (lockstep|realtime)\n";
}

}  // namespace

int main(int argc, char** argv) {
  rimp::dds::SignalGuard signals;  // before any thread: Fast DDS's threads inherit the mask
  rimp::cli::g_signals = &signals;
  spdlog::set_level(spdlog::level::warn);
  if (argc < 2) {
    usage(std::cerr);
    return 2;
  }
  const std::string command = argv[1];
  if (command == "-h" || command == "--help" || command == "help") {
    usage(std::cout);
    return 0;
  }
  const rimp::cli::Args args(argv + 2, argv + argc);
  const std::map<std::string, int (*)(const rimp::cli::Args&)> commands{
      {"topics", rimp::cli::topics}, {"echo", rimp::cli::echo}, {"pub", rimp::cli::pub},
      {"scenario", rimp::cli::scenario}, {"ltl2ba", rimp::cli::ltl2ba}, {"task", rimp::cli::task},
      {"wait", rimp::cli::wait}, {"monitor", rimp::cli::monitor}, {"batch", rimp::cli::batch}, {"run", rimp::cli::run}, {"record", rimp::cli::record}, {"render", rimp::cli::render}};
  auto it = commands.find(command);
  if (it == commands.end()) {
    std::cerr << "rimp: unknown command '" << command << "'\n\n";
    usage(std::cerr);
    return 2;
  }
  try {
    return it->second(args);
  } catch (const rimp::dds::DdsError& e) {
    // A malformed environment or profile is the user's input: exit 2 like any bad argument.
    std::cerr << "rimp " << command << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "rimp " << command << ": " << e.what() << "\n";
    return 1;
  }
}

// rimp pub: drive the simulated robot by hand.
//   pub cmd_vel V OMEGA [--duration S]: answers every RobotState with (V, OMEGA), stamped with
//     its step, so it works in lockstep as well as in real time; stops after S sim seconds.
//   pub gripper grasp|release ID: one GripperCommand; waits for the GripperResult.
#include <chrono>
#include <iostream>

#include "commands.hpp"
#include "rimp/dds/json.hpp"
#include "rimp/dds/node.hpp"

namespace rimp::cli {
namespace {

constexpr const char* kUsage =
    "usage: rimp pub cmd_vel V OMEGA [--duration S] | rimp pub gripper grasp|release ID [--timeout S]";

int pubCmdVel(const Args& args) {
  if (args.size() < 3) {
    std::cerr << "rimp pub: cmd_vel needs V and OMEGA\n" << kUsage << "\n";
    return 2;
  }
  double v = 0, omega = 0, duration = 1.0;
  if (!parseDouble("pub", "V", args[1], v) || !parseDouble("pub", "OMEGA", args[2], omega)) return 2;
  for (std::size_t i = 3; i < args.size(); ++i) {
    if (args[i] == "--duration" && i + 1 < args.size()) {
      if (!parseDouble("pub", "--duration", args[++i], duration) || duration <= 0) return 2;
    } else {
      std::cerr << "rimp pub: unknown argument '" << args[i] << "'\n" << kUsage << "\n";
      return 2;
    }
  }
  dds::Node node("rimp-pub", dds::DdsSettings::fromEnvironment());
  const auto stop_hook = onStopSignal([&node] { node.requestStop(); });
  auto writer = node.createWriter(dds::topics::kCmdVel);
  double start = -1.0;
  long answered = 0;
  node.subscribe(dds::topics::kRobotState, std::function<void(const msg::RobotState&)>(
                                               [&](const msg::RobotState& state) {
    const double t = state.header().stamp();
    if (start < 0) start = t;
    if (t - start >= duration) {
      node.requestStop();
      return;
    }
    node.setSimTime(t);
    msg::VelocityCommand cmd;
    cmd.step(state.step());
    cmd.v(v);
    cmd.omega(omega);
    writer->publish(cmd);
    ++answered;
  }));
  const auto wall_start = std::chrono::steady_clock::now();
  while (node.spinOnce(std::chrono::milliseconds(50))) {
    if (answered == 0 && std::chrono::steady_clock::now() - wall_start > std::chrono::seconds(10)) {
      std::cerr << "rimp pub: no RobotState within 10 s on domain " << node.settings().domain_id
                << " (is rimp-sim running?)\n";
      return 1;
    }
  }
  std::cout << "sent " << answered << " velocity commands\n";
  return 0;
}

int pubGripper(const Args& args) {
  if (args.size() < 3 || (args[1] != "grasp" && args[1] != "release")) {
    std::cerr << "rimp pub: gripper needs grasp|release and an object id\n" << kUsage << "\n";
    return 2;
  }
  long id = 0;
  if (!parseInt("pub", "ID", args[2], id) || id <= 0) {
    std::cerr << "rimp pub: object ids start at 1\n";
    return 2;
  }
  double timeout = 5.0;
  for (std::size_t i = 3; i < args.size(); ++i) {
    if (args[i] == "--timeout" && i + 1 < args.size()) {
      if (!parseDouble("pub", "--timeout", args[++i], timeout) || timeout <= 0) return 2;
    } else {
      std::cerr << "rimp pub: unknown argument '" << args[i] << "'\n" << kUsage << "\n";
      return 2;
    }
  }
  dds::Node node("rimp-pub", dds::DdsSettings::fromEnvironment());
  const auto stop_hook = onStopSignal([&node] { node.requestStop(); });
  auto writer = node.createWriter(dds::topics::kGripper);
  // Ids from the wall clock never repeat an earlier command of this or another writer.
  const auto command_id = static_cast<unsigned long long>(
      std::chrono::duration_cast<std::chrono::microseconds>(
          std::chrono::system_clock::now().time_since_epoch()).count());
  int exit_code = 1;
  bool answered = false;
  node.subscribe(dds::topics::kGripperResult, std::function<void(const msg::GripperResult&)>(
                                                  [&](const msg::GripperResult& r) {
    if (r.command_id() != command_id) return;
    std::cout << dds::toJson(r).dump() << "\n";
    answered = true;
    exit_code = r.accepted() ? 0 : 1;
    node.requestStop();
  }));
  msg::GripperCommand cmd;
  cmd.command_id(command_id);
  cmd.action(args[1] == "grasp" ? msg::GRIPPER_GRASP : msg::GRIPPER_RELEASE);
  cmd.object_id(static_cast<int32_t>(id));
  writer->publish(cmd);
  const auto start = std::chrono::steady_clock::now();
  while (node.spinOnce(std::chrono::milliseconds(50))) {
    if (std::chrono::steady_clock::now() - start > std::chrono::duration<double>(timeout)) break;
  }
  if (!answered) std::cerr << "rimp pub: no GripperResult within " << timeout << " s\n";
  return exit_code;
}

}  // namespace

int pub(const Args& args) {
  if (args.empty()) {
    std::cerr << kUsage << "\n";
    return 2;
  }
  if (args[0] == "cmd_vel") return pubCmdVel(args);
  if (args[0] == "gripper") return pubGripper(args);
  std::cerr << "rimp pub: can publish cmd_vel or gripper, not '" << args[0] << "'\n" << kUsage << "\n";
  return 2;
}

}  // namespace rimp::cli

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

int pubCmdVel(double v, double omega, double duration) {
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

int pubGripper(bool grasp, std::int32_t id, double timeout) {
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
  cmd.action(grasp ? msg::GRIPPER_GRASP : msg::GRIPPER_RELEASE);
  cmd.object_id(id);
  writer->publish(cmd);
  const auto start = std::chrono::steady_clock::now();
  while (node.spinOnce(std::chrono::milliseconds(50))) {
    if (std::chrono::steady_clock::now() - start > std::chrono::duration<double>(timeout)) break;
  }
  if (!answered) std::cerr << "rimp pub: no GripperResult within " << timeout << " s\n";
  return exit_code;
}

}  // namespace

void addPub(CLI::App& rimp, int& exit_code) {
  auto* pub = rimp.add_subcommand("pub", "drive the simulated robot by hand");
  pub->require_subcommand(1);
  struct PubArgs {
    double v{0}, omega{0}, duration{1.0}, timeout{5.0};
    std::string action;
    std::int32_t id{0};
  };
  auto a = std::make_shared<PubArgs>();
  // Velocities beyond any robot's are refused here; the simulator clamps to the scenario's limits.
  auto* vel = pub->add_subcommand("cmd_vel", "answer every RobotState with (V, OMEGA) for S sim seconds");
  vel->add_option("V", a->v, "forward speed [m/s]")->required()->transform(app::number(-100, 100))->option_text("V");
  vel->add_option("OMEGA", a->omega, "turn rate [rad/s]")->required()->transform(app::number(-100, 100))->option_text("OMEGA");
  vel->add_option("--duration", a->duration, "sim seconds")->transform(app::seconds())->option_text("S")->capture_default_str();
  vel->callback([a, &exit_code] { exit_code = pubCmdVel(a->v, a->omega, a->duration); });
  auto* grip = pub->add_subcommand("gripper", "one gripper command; prints the simulator's answer (exit 1 if refused)");
  grip->add_option("ACTION", a->action, "grasp or release")
      ->required()
      ->check(CLI::IsMember({"grasp", "release"}))
      ->option_text("grasp|release");
  grip->add_option("ID", a->id, "object id (from 1)")
      ->required()
      ->transform(app::integer<std::int32_t>(1))
      ->option_text("ID");
  grip->add_option("--timeout", a->timeout, "seconds to wait for the GripperResult")
      ->transform(app::seconds())
      ->option_text("S")
      ->capture_default_str();
  grip->callback([a, &exit_code] { exit_code = pubGripper(a->action == "grasp", a->id, a->timeout); });
}

}  // namespace rimp::cli

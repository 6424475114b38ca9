// rimp-sim: the simulator process. Owns the ground truth; publishes the robot state and the
// sensors, applies velocity and gripper commands, and writes a JSON summary at the end.
//
// Lockstep (default, RIMP_CLOCK_MODE=lockstep): publish the sensors of step k, wait (bounded by
// sim.lockstep_timeout) for the VelocityCommand stamped k, then step. While no controller is
// matched on cmd_vel, time does not advance: the run starts when the controller is there.
// Real time (--realtime): step every dt of wall time with the latest command; a command older
// than kStaleCommand is replaced by zero velocity.
#include "rimp/app/cli.hpp"
#include "rimp/dds/convert.hpp"
#include "rimp/dds/node.hpp"
#include "rimp/scenario/scenario.hpp"
#include "rimp/sim/randomize.hpp"
#include "rimp/sim/simulator.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>
#include <string>
#include <thread>

namespace {

namespace rd = rimp::dds;
namespace msg = rimp::msg;
using Clock = std::chrono::steady_clock;

constexpr double kStaleCommand = 0.5;  // [s] real-time mode: older commands count as zero
constexpr auto kRepublishPeriod = std::chrono::milliseconds(200);  // lockstep: repeat step k

struct Options {
  std::string scenario;
  std::optional<std::uint64_t> seed;
  bool realtime{false};
  std::string summary_path;
  std::optional<double> time_limit;
  std::optional<std::uint64_t> randomize;
};

// Returns -1 to go on, or the exit code (0 after --help/--version, 2 with one line on bad input).
int parse(int argc, char** argv, Options& o) {
  CLI::App app("rimp-sim: the simulator process (ground truth, robot, sensors, gripper)", "rimp-sim");
  rimp::app::setup(app);
  app.add_option("SCENARIO", o.scenario, "scenario file (YAML)")->required()->option_text("SCENARIO.yaml");
  app.add_option("--seed", o.seed, "seed of the sensor noise (default: the scenario's sim.seed)")
      ->transform(rimp::app::integer<std::uint64_t>())
      ->option_text("N");
  app.add_flag("--realtime", o.realtime, "step every dt of wall time instead of lockstep");
  app.add_option("--time-limit", o.time_limit, "sim seconds before the run ends (default: the scenario's sim.time_limit)")
      ->transform(rimp::app::seconds())
      ->option_text("S");
  app.add_option("--summary", o.summary_path, "write the run's JSON summary here at the end")->option_text("FILE");
  app.add_option("--randomize-truth", o.randomize, "objects drawn from their priors, unknown obstacles jittered")
      ->transform(rimp::app::integer<std::uint64_t>())
      ->option_text("SEED");
  return rimp::app::parse(app, argc, argv);
}

// The DDS edge of the simulator: converts library results to messages.
class SimProcess {
 public:
  SimProcess(rimp::sim::Simulator& sim, rd::Node& node) : sim_(sim), node_(node) {
    state_ = node_.createWriter(rd::topics::kRobotState);
    clock_ = node_.createWriter(rd::topics::kClock);
    scan_ = node_.createWriter(rd::topics::kScan);
    objects_ = node_.createWriter(rd::topics::kObjects);
    obstacles_ = node_.createWriter(rd::topics::kObstacles);
    gripper_result_ = node_.createWriter(rd::topics::kGripperResult);
    cmd_reader_ = node_.subscribe(rd::topics::kCmdVel, std::function<void(const msg::VelocityCommand&)>(
                                             [this](const msg::VelocityCommand& c) { onCommand(c); }));
    node_.subscribe(rd::topics::kGripper, std::function<void(const msg::GripperCommand&)>(
                                              [this](const msg::GripperCommand& c) { onGripper(c); }));
  }

  void publishSensors() {
    const auto s = sim_.robotState();
    node_.setSimTime(s.time);

    msg::SimClock clock;
    clock.step(s.step);
    clock.time(s.time);
    clock.dt(sim_.knowledge().sim.dt);
    clock.mode(node_.settings().lockstep ? msg::CLOCK_MODE_LOCKSTEP : msg::CLOCK_MODE_REALTIME);
    clock_->publish(clock);

    msg::RobotState state;
    state.step(s.step);
    state.pose(rd::toMsg(s.pose));
    state.v(s.v);
    state.omega(s.omega);
    state.gripper(s.gripper == rimp::sim::GripperState::Holding ? msg::GRIPPER_CLOSED : msg::GRIPPER_OPEN);
    state.held_object(s.held_object);
    state.collisions(static_cast<uint32_t>(sim_.collisionCount()));
    state_->publish(state);

    const auto scan = sim_.scan();
    msg::LaserScan m;
    m.step(scan.step);
    m.pose(rd::toMsg(scan.pose));
    m.angle_min(static_cast<float>(scan.angle_min));
    m.angle_increment(static_cast<float>(scan.angle_increment));
    m.range_max(static_cast<float>(scan.range_max));
    m.ranges().assign(scan.ranges.begin(), scan.ranges.end());
    scan_->publish(m);

    msg::ObjectMeasurements objects;
    objects.step(s.step);
    objects.pose(rd::toMsg(s.pose));
    for (const auto& y : sim_.cameraMeasurements()) {
      msg::ObjectMeasurement om;
      om.object_id(y.object_id);
      om.y(rd::toMsg(y.y));
      om.covariance(rd::toRowMajor(y.covariance));
      objects.measurements().push_back(om);
    }
    objects_->publish(objects);

    msg::ObstacleDetections obstacles;
    obstacles.step(s.step);
    for (const auto& p : sim_.recognizedPolygons()) obstacles.polygons().push_back(rd::toMsg(p.vertices, p.name));
    obstacles_->publish(obstacles);
  }

  /// A controller is up when someone writes cmd_vel (matched writer on our reader).
  bool controllerPresent() const { return rd::Node::matchedWriters(cmd_reader_) > 0; }

  std::optional<msg::VelocityCommand> takeCommandFor(std::uint64_t step) {
    if (pending_ && pending_->step() == step) {
      auto c = pending_;
      pending_.reset();
      return c;
    }
    return std::nullopt;
  }

  const std::optional<msg::VelocityCommand>& latest() const { return latest_; }
  Clock::time_point latestAt() const { return latest_at_; }
  std::uint64_t missed{0};

 private:
  void onCommand(const msg::VelocityCommand& c) {
    latest_ = c;
    latest_at_ = Clock::now();
    if (c.step() == sim_.robotState().step) pending_ = c;
    // Commands for other steps are late or early answers: lockstep ignores them.
  }

  void onGripper(const msg::GripperCommand& c) {
    if (c.command_id() == 0) {
      reply(c.command_id(), false, "command_id 0 is invalid");
      return;
    }
    if (!handled_.insert(c.command_id()).second) return;  // a transient-local resend
    rimp::sim::GripperRequest request;
    request.action = c.action() == msg::GRIPPER_GRASP ? rimp::sim::GripperAction::Grasp
                                                      : rimp::sim::GripperAction::Release;
    request.object_id = c.object_id();
    const auto result = sim_.grip(request);
    if (!result.success) spdlog::warn("rimp-sim: gripper refused: {}", result.reason);
    reply(c.command_id(), result.success, result.reason);
  }

  void reply(std::uint64_t id, bool accepted, const std::string& reason) {
    msg::GripperResult r;
    r.command_id(id);
    r.accepted(accepted);
    r.reason(reason);
    gripper_result_->publish(r);
  }

  rimp::sim::Simulator& sim_;
  rd::Node& node_;
  std::shared_ptr<rd::Writer<msg::RobotState>> state_;
  std::shared_ptr<rd::Writer<msg::SimClock>> clock_;
  std::shared_ptr<rd::Writer<msg::LaserScan>> scan_;
  std::shared_ptr<rd::Writer<msg::ObjectMeasurements>> objects_;
  std::shared_ptr<rd::Writer<msg::ObstacleDetections>> obstacles_;
  std::shared_ptr<rd::Writer<msg::GripperResult>> gripper_result_;
  eprosima::fastdds::dds::DataReader* cmd_reader_{nullptr};
  std::optional<msg::VelocityCommand> pending_;
  std::optional<msg::VelocityCommand> latest_;
  Clock::time_point latest_at_{};
  std::set<std::uint64_t> handled_;
};

}  // namespace

int main(int argc, char** argv) {
  rd::SignalGuard signals;  // first: before any thread exists
  Options options;
  if (const int rc = parse(argc, argv, options); rc >= 0) return rc;

  rimp::scenario::ScenarioWithTruth scenario;
  try {
    scenario = rimp::scenario::loadScenarioWithTruth(options.scenario);
  } catch (const rimp::scenario::ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  if (options.time_limit) scenario.knowledge.sim.time_limit = *options.time_limit;
  if (options.randomize) {
    try {
      scenario = rimp::sim::randomizeTruth(scenario, *options.randomize);
    } catch (const std::runtime_error& e) {
      std::cerr << "rimp-sim: " << options.scenario << ": " << e.what() << "\n";
      return 2;
    }
    for (const auto& [id, p] : scenario.truth.object_positions) {
      spdlog::info("rimp-sim: randomized truth: object {} at ({:.3f}, {:.3f})", id, p.x(), p.y());
    }
  }

  try {
    rimp::sim::Simulator sim(scenario, options.seed.value_or(scenario.knowledge.sim.seed));
    auto settings = rd::DdsSettings::fromEnvironment();
    if (options.realtime) settings.lockstep = false;
    rd::Node node("rimp-sim", settings);
    signals.onSignal([&node](int) { node.requestStop(); });
    SimProcess process(sim, node);
    node.enableStatus();
    node.setState(msg::NODE_READY, "scenario " + scenario.knowledge.name + ", " +
                                       (settings.lockstep ? "lockstep" : "real time"));

    const double dt = scenario.knowledge.sim.dt;
    const auto timeout = std::chrono::duration<double>(scenario.knowledge.sim.lockstep_timeout);
    bool active = false;
    bool limit_logged = false;
    auto next_tick = Clock::now();
    while (!node.stopRequested()) {
      if (sim.timeLimitReached()) {
        if (!limit_logged) {
          // The final state too, so observers (rimp monitor) see the limit's time itself.
          process.publishSensors();
          spdlog::info("rimp-sim: time limit {} s reached; holding", scenario.knowledge.sim.time_limit);
          node.setState(msg::NODE_READY, "time limit reached");
          limit_logged = true;
        }
        node.spinOnce(std::chrono::milliseconds(100));
        continue;
      }
      process.publishSensors();
      if (settings.lockstep) {
        // Wait for the command of this step; without a controller, hold time still.
        const auto k = sim.robotState().step;
        auto start = Clock::now();
        auto last_publish = start;
        std::optional<msg::VelocityCommand> command;
        while (!node.stopRequested()) {
          node.spinOnce(std::chrono::milliseconds(2));
          if ((command = process.takeCommandFor(k))) break;
          // Repeat step k's sensors now and then: a controller whose reader matched after the
          // first publication (volatile QoS) would otherwise never answer this step.
          if (Clock::now() - last_publish > kRepublishPeriod) {
            process.publishSensors();
            last_publish = Clock::now();
          }
          // The bounded wait counts from when a controller is there: the time before its
          // writer matched is start-up, not a controller failing to answer.
          if (!process.controllerPresent()) {
            start = Clock::now();
            continue;
          }
          if (Clock::now() - start > timeout) {
            ++process.missed;
            spdlog::warn("rimp-sim: no command for step {} within {} s; applying zero velocity", k,
                         timeout.count());
            break;
          }
        }
        if (node.stopRequested()) break;
        if (!active) {
          node.setState(msg::NODE_ACTIVE, "stepping");
          active = true;
        }
        sim.setCommand(command ? command->v() : 0.0, command ? command->omega() : 0.0);
      } else {
        const auto& latest = process.latest();
        const bool fresh = latest && Clock::now() - process.latestAt() < std::chrono::duration<double>(kStaleCommand);
        sim.setCommand(fresh ? latest->v() : 0.0, fresh ? latest->omega() : 0.0);
        next_tick += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(dt));
        while (!node.stopRequested() && Clock::now() < next_tick) {
          node.spinOnce(std::chrono::duration_cast<std::chrono::nanoseconds>(next_tick - Clock::now()));
        }
        if (!active) {
          node.setState(msg::NODE_ACTIVE, "stepping");
          active = true;
        }
      }
      const auto report = sim.step();
      if (report.collision) spdlog::error("rimp-sim: collision of {} with {}", report.body, report.with);
    }

    auto summary = sim.summaryJson();
    summary["scenario"] = scenario.knowledge.name;
    summary["missed_commands"] = process.missed;
    summary["mode"] = settings.lockstep ? "lockstep" : "realtime";
    if (options.randomize) summary["randomized_truth_seed"] = *options.randomize;
    if (!options.summary_path.empty()) {
      std::ofstream out(options.summary_path);
      out << summary.dump(2) << "\n";
      if (!out) spdlog::error("rimp-sim: cannot write summary to {}", options.summary_path);
    }
    std::cout << summary.dump() << std::endl;
  } catch (const rd::DdsError& e) {
    std::cerr << "rimp-sim: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "rimp-sim: " << options.scenario << ": " << e.what() << "\n";
    return 2;
  }
  return 0;
}

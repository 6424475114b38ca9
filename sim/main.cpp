// rimp-sim: the simulator process. Owns the ground truth; publishes the robot state and the
// sensors, applies velocity and gripper commands, and writes a JSON summary at the end.
//
// Lockstep (default, RIMP_CLOCK_MODE=lockstep): publish the sensors of step k, wait (bounded by
// sim.lockstep_timeout) for the VelocityCommand stamped k, then step. While no controller is
// matched on cmd_vel, time does not advance: the run starts when the controller is there.
// Real time (--realtime): step every dt of wall time with the latest command; a command older
// than kStaleCommand is replaced by zero velocity.
//
// Restart (issue 11): with --checkpoint FILE the simulator writes its whole state (the library's
// checkpoint plus the gripper commands handled and their answers, and the world's identity)
// every sim second and at each gripper event, atomically (write, then rename). --resume FILE
// continues from such a file under a new incarnation but the same world id (sim/clock), so the
// other processes follow its step counter. A simulator started without --resume is a new world:
// the others see another world id and treat it as a reset.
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
#include <map>
#include <nlohmann/json.hpp>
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
  std::string checkpoint_path;  // --checkpoint FILE (written)
  std::string resume_path;      // --resume FILE (read, then written on unless --checkpoint says otherwise)
};

void usage(std::ostream& out) {
  out << "usage: rimp-sim SCENARIO.yaml [--seed N] [--realtime] [--time-limit S] [--summary FILE]\n"
         "                [--randomize-truth SEED]   objects drawn from their priors, unknown obstacles jittered\n"
         "                [--checkpoint FILE]        write the state every sim second and at each gripper event\n"
         "                [--resume FILE]            continue from such a checkpoint (a restart, same world)\n";
}

// Returns 0 to go on, or the exit code.
int parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) {
        std::cerr << "rimp-sim: " << name << " needs a value\n";
        return nullptr;
      }
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      usage(std::cout);
      return -1;
    } else if (a == "--seed") {
      const char* v = value("--seed");
      char* end = nullptr;
      if (v == nullptr) return 2;
      const unsigned long long s = std::strtoull(v, &end, 10);
      if (*v == '\0' || *end != '\0' || *v == '-') {
        std::cerr << "rimp-sim: --seed expects a non-negative integer, got '" << v << "'\n";
        return 2;
      }
      o.seed = s;
    } else if (a == "--randomize-truth") {
      const char* v = value("--randomize-truth");
      char* end = nullptr;
      if (v == nullptr) return 2;
      const unsigned long long s = std::strtoull(v, &end, 10);
      if (*v == '\0' || *end != '\0' || *v == '-') {
        std::cerr << "rimp-sim: --randomize-truth expects a non-negative integer, got '" << v << "'\n";
        return 2;
      }
      o.randomize = s;
    } else if (a == "--checkpoint" || a == "--resume") {
      const char* v = value(a.c_str());
      if (v == nullptr) return 2;
      (a == "--checkpoint" ? o.checkpoint_path : o.resume_path) = v;
    } else if (a == "--realtime") {
      o.realtime = true;
    } else if (a == "--summary") {
      const char* v = value("--summary");
      if (v == nullptr) return 2;
      o.summary_path = v;
    } else if (a == "--time-limit") {
      const char* v = value("--time-limit");
      char* end = nullptr;
      if (v == nullptr) return 2;
      const double t = std::strtod(v, &end);
      if (*end != '\0' || !(t > 0.0) || !std::isfinite(t)) {
        std::cerr << "rimp-sim: --time-limit expects a positive number of seconds, got '" << v << "'\n";
        return 2;
      }
      o.time_limit = t;
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "rimp-sim: unknown option '" << a << "'\n";
      usage(std::cerr);
      return 2;
    } else if (o.scenario.empty()) {
      o.scenario = a;
    } else {
      std::cerr << "rimp-sim: one scenario only (got '" << o.scenario << "' and '" << a << "')\n";
      return 2;
    }
  }
  if (o.scenario.empty()) {
    usage(std::cerr);
    return 2;
  }
  return 0;
}

// The DDS edge of the simulator: converts library results to messages.
class SimProcess {
 public:
  SimProcess(rimp::sim::Simulator& sim, rd::Node& node, std::string checkpoint_path)
      : sim_(sim), node_(node), checkpoint_path_(std::move(checkpoint_path)), world_(node.incarnation()) {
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
    clock.world(world_);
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

  /// The simulator's state plus ours (handled gripper commands, missed steps, world id), written
  /// atomically: a reader never sees half a file.
  void writeCheckpoint() {
    if (checkpoint_path_.empty()) return;
    auto j = sim_.checkpoint();
    nlohmann::json handled = nlohmann::json::array();
    for (const auto& [key, answer] : handled_)
      handled.push_back({{"incarnation", key.first}, {"id", key.second}, {"accepted", answer.first},
                         {"reason", answer.second}});
    j["process"] = {{"world", world_}, {"missed_commands", missed}, {"handled_gripper_commands", handled}};
    const std::string tmp = checkpoint_path_ + ".tmp";
    {
      std::ofstream out(tmp);
      out << j.dump() << "\n";
      if (!out) {
        spdlog::error("rimp-sim: cannot write checkpoint {}", tmp);
        return;
      }
    }
    if (std::rename(tmp.c_str(), checkpoint_path_.c_str()) != 0)
      spdlog::error("rimp-sim: cannot rename {} to {}", tmp, checkpoint_path_);
  }

  /// Takes over a checkpoint written by writeCheckpoint() (the library part is restored first).
  void resume(const nlohmann::json& j) {
    const auto& p = j.at("process");
    world_ = p.at("world").get<std::uint64_t>();
    missed = p.at("missed_commands").get<std::uint64_t>();
    for (const auto& h : p.at("handled_gripper_commands"))
      handled_[{h.at("incarnation").get<std::uint64_t>(), h.at("id").get<std::uint64_t>()}] = {
          h.at("accepted").get<bool>(), h.at("reason").get<std::string>()};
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
    const std::uint64_t incarnation = c.header().incarnation();
    if (c.command_id() == 0) {
      reply(c, false, "command_id 0 is invalid");
      return;
    }
    // (incarnation, id): a restarted controller numbers its commands from 1 again.
    if (const auto it = handled_.find({incarnation, c.command_id()}); it != handled_.end()) {
      // A transient-local replay: to a resumed simulator, the live controller's last commands.
      // Not applied again; answered again, since the first answer may have died with the
      // simulator that wrote the checkpoint.
      spdlog::info("rimp-sim: gripper command {} of incarnation {:016x} already handled (a transient-local "
                   "replay): not applied again, answered again ({})",
                   c.command_id(), incarnation, it->second.first ? "accepted" : "refused");
      reply(c, it->second.first, it->second.second);
      return;
    }
    rimp::sim::GripperRequest request;
    request.action = c.action() == msg::GRIPPER_GRASP ? rimp::sim::GripperAction::Grasp
                                                      : rimp::sim::GripperAction::Release;
    request.object_id = c.object_id();
    const auto result = sim_.grip(request);
    handled_[{incarnation, c.command_id()}] = {result.success, result.reason};
    // Real time: this tick's step was set up with the command latest at its start, which may
    // be the approach or carry velocity the controller sent before it stopped to grip; the base
    // holds still while the gripper acts (else it drives into an object it just released).
    if (result.success && !node_.settings().lockstep) sim_.setCommand(0.0, 0.0);
    writeCheckpoint();  // before the answer: an answered command is always in the checkpoint
    if (!result.success) spdlog::warn("rimp-sim: gripper refused: {}", result.reason);
    spdlog::info("rimp-sim: gripper command {} of incarnation {:016x}: {} object {} {}", c.command_id(),
                 incarnation, request.action == rimp::sim::GripperAction::Grasp ? "grasp" : "release",
                 request.object_id, result.success ? "applied" : "refused");
    reply(c, result.success, result.reason);
  }

  void reply(const msg::GripperCommand& c, bool accepted, const std::string& reason) {
    msg::GripperResult r;
    r.command_id(c.command_id());
    r.command_incarnation(c.header().incarnation());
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
  // (incarnation, command id) -> the answer given (accepted, reason).
  std::map<std::pair<std::uint64_t, std::uint64_t>, std::pair<bool, std::string>> handled_;
  std::string checkpoint_path_;
  std::uint64_t world_;
};

}  // namespace

int main(int argc, char** argv) {
  rd::SignalGuard signals;  // first: before any thread exists
  Options options;
  if (const int rc = parse(argc, argv, options); rc != 0) return rc < 0 ? 0 : rc;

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
    std::optional<nlohmann::json> resume_from;
    if (!options.resume_path.empty()) {
      std::ifstream in(options.resume_path);
      if (!in) {
        std::cerr << "rimp-sim: --resume " << options.resume_path << ": cannot read the checkpoint\n";
        return 2;
      }
      try {
        resume_from = nlohmann::json::parse(in);
        sim.restore(*resume_from);
      } catch (const std::exception& e) {
        std::cerr << "rimp-sim: --resume " << options.resume_path << ": " << e.what() << "\n";
        return 2;
      }
      if (options.checkpoint_path.empty()) options.checkpoint_path = options.resume_path;
    }
    auto settings = rd::DdsSettings::fromEnvironment();
    if (options.realtime) settings.lockstep = false;
    rd::Node node("rimp-sim", settings);
    signals.onSignal([&node](int) { node.requestStop(); });
    SimProcess process(sim, node, options.checkpoint_path);
    if (resume_from) {
      try {
        process.resume(*resume_from);
      } catch (const std::exception& e) {
        std::cerr << "rimp-sim: --resume " << options.resume_path << ": malformed checkpoint: " << e.what() << "\n";
        return 2;
      }
      spdlog::info("rimp-sim: resumed from {} at step {} (t = {:.2f} s), holding object {}", options.resume_path,
                   sim.robotState().step, sim.robotState().time, sim.robotState().held_object);
    }
    process.writeCheckpoint();
    const auto steps_per_checkpoint =
        std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(1.0 / scenario.knowledge.sim.dt)));
    node.enableStatus();
    node.setState(msg::NODE_READY, "scenario " + scenario.knowledge.name + ", " +
                                       (settings.lockstep ? "lockstep" : "real time"));

    const double dt = scenario.knowledge.sim.dt;
    const auto timeout = std::chrono::duration<double>(scenario.knowledge.sim.lockstep_timeout);
    bool active = false;
    bool limit_logged = false;
    bool was_fresh = false;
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
        if (!fresh && was_fresh) {
          // deploy/chaos.sh reads this line's wall-clock stamp: how long the robot moved on after
          // its controller died.
          spdlog::warn("rimp-sim: no velocity command for {} s at t = {:.2f} s: the robot stops", kStaleCommand,
                       sim.robotState().time);
        }
        was_fresh = fresh;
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
      if (sim.robotState().step % steps_per_checkpoint == 0) process.writeCheckpoint();  // each sim second
    }

    process.writeCheckpoint();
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

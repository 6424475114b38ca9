// rimp-sim: the simulator process. Owns the ground truth; publishes the robot state and the
// sensors, applies velocity and gripper commands, and writes a JSON summary at the end.
//
// Lockstep (default, RIMP_CLOCK_MODE=lockstep): publish the sensors of step k (one SensorBundle),
// wait (bounded by sim.lockstep_timeout) for the VelocityCommand stamped k, then step; the step
// and the next sensors run on the thread that received the command. While no controller is
// matched on cmd_vel, time does not advance: the run starts when the controller is there.
// Real time (--realtime): step every dt of wall time with the latest command; a command older
// than kStaleCommand, or computed for a step more than kMaxCommandAge steps back, is replaced by
// zero velocity (the base's watchdog: the law chose it for one step, from that step's scan).
//
// Restart (issue 11): with --checkpoint FILE the simulator writes its whole state (the library's
// checkpoint plus the gripper commands handled and their answers, and the world's identity)
// every sim second and at each gripper event, atomically (write, then rename). --resume FILE
// continues from such a file under a new incarnation but the same world id (sim/clock), so the
// other processes follow its step counter. A simulator started without --resume is a new world:
// the others see another world id and treat it as a reset.
#include "rimp/app/cli.hpp"
#include "rimp/dds/convert.hpp"
#include "rimp/dds/node.hpp"
#include "rimp/scenario/scenario.hpp"
#include "rimp/sim/placement.hpp"
#include "rimp/sim/randomize.hpp"
#include "rimp/sim/simulator.hpp"
#include "rimp/sim/to_msg.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>

namespace {

namespace rd = rimp::dds;
namespace msg = rimp::msg;
namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

constexpr double kStaleCommand = 0.5;  // [s] real-time mode: older commands count as zero
// Real time: a command computed for step c is applied at most up to step c + kMaxCommandAge.
// A starved controller (a loaded CPU) answers late or skips steps; driving on with its last
// command moves the robot blind, past what the scan it was computed from showed (a chaos run at
// load 50 on 2 cores hit a pillar at 0.4 m/s after 0.3 s without a new command). The robot
// stops instead and goes on with the next fresh command.
constexpr std::uint64_t kMaxCommandAge = 3;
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
  app.add_option("--checkpoint", o.checkpoint_path, "write the state every sim second and at each gripper event")
      ->option_text("FILE");
  app.add_option("--resume", o.resume_path, "continue from such a checkpoint (a restart, same world)")->option_text("FILE");
  return rimp::app::parse(app, argc, argv);
}

// Where the lockstep loop's wall time goes, for deploy/bench_system.sh (summary.json "timing"):
// computing (sensors and the step itself), handing samples to DDS, and waiting for the
// controller's command (the controller's work plus both DDS hops).
struct StepTiming {
  std::uint64_t steps{0};
  double compute{0.0};
  double publish{0.0};
  double wait{0.0};
  // Wall-clock (Unix) seconds of the first and the last step: the run's time in the loop, for
  // bench_system's in-loop factor, and what lies before and after it (start-up, shutdown).
  double first_step_unix{0.0};
  double last_step_unix{0.0};
};

double unixNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double secondsBetween(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

void logCommand(rd::Node& node, std::uint64_t step, const rimp::sim::CommandResult& result);

// The DDS edge of the simulator: converts library results to messages.
class SimProcess {
 public:
  SimProcess(rimp::sim::Simulator& sim, rd::Node& node, std::string checkpoint_path)
      : sim_(sim), node_(node), checkpoint_path_(std::move(checkpoint_path)), world_(node.incarnation()) {
    bundle_ = node_.createWriter(rd::topics::kSensorBundle);
    state_.writer = node_.createWriter(rd::topics::kRobotState);
    clock_.writer = node_.createWriter(rd::topics::kClock);
    scan_.writer = node_.createWriter(rd::topics::kScan);
    objects_.writer = node_.createWriter(rd::topics::kObjects);
    obstacles_.writer = node_.createWriter(rd::topics::kObstacles);
    gripper_result_ = node_.createWriter(rd::topics::kGripperResult);
    // Object ids in commands must name objects of this scenario (ids 1..N).
    node_.setValidation(rd::ValidationContext{static_cast<int>(sim_.knowledge().objects.size())});
    cmd_reader_ = node_.subscribeWithInfo(
        rd::topics::kCmdVel,
        std::function<void(const msg::VelocityCommand&, const fdds::SampleInfo&)>(
            [this](const msg::VelocityCommand& c, const fdds::SampleInfo& info) {
              if (fromController(info, rd::topics::kCmdVel.name)) onCommand(c);
            }),
        std::function<void(const msg::VelocityCommand&, const rd::Rejection&)>(
            [this](const msg::VelocityCommand& c, const rd::Rejection&) { onBadCommand(c); }));
    node_.subscribeWithInfo(
        rd::topics::kGripper,
        std::function<void(const msg::GripperCommand&, const fdds::SampleInfo&)>(
            [this](const msg::GripperCommand& c, const fdds::SampleInfo& info) {
              if (fromController(info, rd::topics::kGripper.name)) onGripper(c);
            }),
        std::function<void(const msg::GripperCommand&, const rd::Rejection&)>(
            [this](const msg::GripperCommand& c, const rd::Rejection& why) {
              // Answer a command we can correlate, so the controller does not wait for a grasp
              // that will never happen; the command itself is not executed.
              if (c.command_id() == 0 ||
                  !handled_.emplace(std::make_pair(c.header().incarnation(), c.command_id()),
                                    std::make_pair(false, "rejected: " + why.message))
                       .second)
                return;
              reply(c, false, "rejected: " + why.message);
            }));
    // The task's releases, for the summary's placement check (placement.hpp).
    node_.subscribe(rd::topics::kAction, std::function<void(const msg::SymbolicAction&)>([this](const msg::SymbolicAction& a) {
      placement_.onAction(a.action_id(), a.kind() == msg::ACTION_RELEASE_OBJECT, a.object_id(), a.region());
    }));
    node_.subscribe(rd::topics::kResult, std::function<void(const msg::ActionResult&)>([this](const msg::ActionResult& r) {
      // Stamped with the result's own sim time (that of the controller's step that reported it):
      // this process's clock when the sample is taken depends on whether the next step's
      // command came in first, and the same seed gave release times a step apart.
      placement_.onResult(r.action_id(), r.outcome() == msg::OUTCOME_SUCCEEDED, r.header().stamp());
    }));
  }

  const rimp::sim::PlacementLog& placement() const { return placement_; }

  StepTiming timing;

  // Step k as one SensorBundle: the one sample every rimp process reads (issue 14: one write
  // per step instead of five). The parts' own topics go out too, every step while a reader
  // other than a recorder (which takes the bundle) is matched on them, and otherwise once per
  // wall second, within their deadline QoS: a tool that subscribes finds them alive.
  void publishSensors() {
    const auto t0 = Clock::now();
    double in_dds = 0.0;
    const auto publish = [&](auto& writer, auto& message) {
      const auto p0 = Clock::now();
      writer->publish(message);
      in_dds += secondsBetween(p0, Clock::now());
    };
    node_.setSimTime(sim_.robotState().time);
    msg::SensorBundle bundle = rimp::sim::bundleMsg(
        sim_, {node_.settings().lockstep ? msg::CLOCK_MODE_LOCKSTEP : msg::CLOCK_MODE_REALTIME, world_});
    publish(bundle_, bundle);
    const auto now = Clock::now();
    const auto part = [&](auto& p, const auto& message) {
      if (!p.due(node_, now)) return;
      auto copy = message;
      publish(p.writer, copy);
    };
    part(clock_, bundle.clock());
    part(state_, bundle.state());
    part(scan_, bundle.scan());
    part(objects_, bundle.objects());
    part(obstacles_, bundle.obstacles());
    timing.publish += in_dds;
    timing.compute += secondsBetween(t0, Clock::now()) - in_dds;
  }

  /// One sim step with the command already set: physics, timing, collision log, the
  /// checkpoint of each sim second (unless `checkpoint` is false: returns whether one is due,
  /// for the caller to write).
  bool stepOnce(std::uint64_t steps_per_checkpoint, bool checkpoint = true) {
    const auto step_start = Clock::now();
    const auto report = sim_.step();
    timing.compute += secondsBetween(step_start, Clock::now());
    timing.last_step_unix = unixNow();
    if (timing.steps++ == 0) timing.first_step_unix = timing.last_step_unix;
    if (report.collision) spdlog::error("rimp-sim: collision of {} with {}", report.body, report.with);
    const bool due = sim_.robotState().step % steps_per_checkpoint == 0;  // each sim second
    if (due && checkpoint) writeCheckpoint();
    return due;
  }

  /// Lockstep until stopped: publish step k's sensors, wait (bounded) for the VelocityCommand
  /// stamped k, step, and so on. The command's arrival runs the step and the next sensors on
  /// the thread that received it (Node::deliverOnReceive): no thread hand-off in the round
  /// trip (issue 14). This thread keeps the rest: repeating step k's sensors, the bounded
  /// wait, the time limit, and every other callback.
  void runLockstep(std::chrono::duration<double> timeout, std::uint64_t steps_per_checkpoint) {
    {
      auto lock = node_.lock();
      lockstep_ = Lockstep{timeout, steps_per_checkpoint};
    }
    // Before the first sensors go out: a command already in the reader would only be taken
    // with the next one.
    node_.deliverOnReceive(cmd_reader_);
    {
      auto lock = node_.lock();
      beginStep();
    }
    while (node_.spinOnce(std::chrono::milliseconds(limit_logged_ ? 100 : 20))) {
      auto lock = node_.lock();
      if (limit_logged_) continue;
      const auto now = Clock::now();
      // Repeat step k's sensors now and then: a controller whose reader matched after the
      // first publication (volatile QoS) would otherwise never answer this step.
      if (now - lockstep_->last_publish > kRepublishPeriod) {
        publishSensors();
        lockstep_->last_publish = Clock::now();
      }
      // The bounded wait counts from when a controller is there: the time before its writer
      // matched is start-up, not a controller failing to answer.
      if (!controllerPresent()) {
        lockstep_->start = now;
        continue;
      }
      if (now - lockstep_->start > lockstep_->timeout) {
        ++missed;
        spdlog::warn("rimp-sim: no command for step {} within {} s; applying zero velocity", sim_.robotState().step,
                     lockstep_->timeout.count());
        advance(std::nullopt);
      }
    }
    auto lock = node_.lock();
    lockstep_.reset();  // no more steps from commands that still come in
  }

  /// A controller is up when the run's controller (or, before it is chosen, a candidate)
  /// has a cmd_vel writer on the domain.
  bool controllerPresent() {
    updateController();
    for (const auto& w : node_.remoteWriters(rd::topics::kCmdVel.name)) {
      if (controller_ ? w.guid.guidPrefix == *controller_ : w.participant == kController) return true;
    }
    return false;
  }

  /// Samples refused because they came from another writer than the run's controller.
  std::uint64_t foreign_commands{0};

  /// The simulator's state plus ours (handled gripper commands, missed steps, world id), written
  /// atomically: a reader never sees half a file.
  void writeCheckpoint() {
    if (checkpoint_path_.empty()) return;
    auto j = sim_.checkpoint();
    nlohmann::json handled = nlohmann::json::array();
    for (const auto& [key, answer] : handled_)
      handled.push_back({{"incarnation", key.first}, {"id", key.second}, {"accepted", answer.first},
                         {"reason", answer.second}});
    j["process"] = {{"world", world_}, {"missed_commands", missed}, {"handled_gripper_commands", handled},
                    {"placement", placement_.toJson()}};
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
    // The task's releases before the restart, for the summary's placement check.
    if (p.contains("placement")) placement_ = rimp::sim::PlacementLog::fromJson(p.at("placement"));
  }

  const std::optional<msg::VelocityCommand>& latest() const { return latest_; }
  Clock::time_point latestAt() const { return latest_at_; }
  std::uint64_t missed{0};
  std::uint64_t rejected_commands{0};  ///< cmd_vel samples rejected by validate()

 private:
  // The run's controller: the participant named rimp-reactive whose cmd_vel or gripper writer
  // was discovered first. Without a rimp-reactive on the domain (a person driving with `rimp
  // pub`, a test's own controller), the first participant whose command arrives (after 0.5 s); a
  // rimp-reactive that turns up later takes over, and so does a second rimp-reactive once the
  // controller has been silent for the lockstep timeout (a restart). Samples of every other writer are dropped
  // and logged: without DDS Security anyone on the domain can write these topics.
  void updateController() {
    std::vector<rd::RemoteWriter> writers = node_.remoteWriters(rd::topics::kCmdVel.name);
    const auto gripper = node_.remoteWriters(rd::topics::kGripper.name);
    writers.insert(writers.end(), gripper.begin(), gripper.end());
    std::sort(writers.begin(), writers.end(),
              [](const rd::RemoteWriter& a, const rd::RemoteWriter& b) { return a.order < b.order; });
    if (controller_) {
      const bool alive = std::any_of(writers.begin(), writers.end(), [&](const rd::RemoteWriter& w) {
        return w.guid.guidPrefix == *controller_;
      });
      if (!alive) {
        spdlog::info("rimp-sim: the controller ({}) left; the next one to write commands takes over",
                     controller_name_);
        controller_.reset();
      }
    }
    if (controller_ && controller_name_ == kController) return;
    for (const auto& w : writers) {
      if (w.participant != kController) continue;
      if (controller_) {
        spdlog::warn("rimp-sim: {} takes over the commands from '{}'", kController, controller_name_);
      }
      choose(w.guid.guidPrefix, w.participant);
      return;
    }
  }

  void choose(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix, const std::string& name) {
    controller_ = prefix;
    last_controller_sample_ = Clock::now();
    controller_name_ = name;
    std::ostringstream id;
    id << prefix;
    spdlog::info("rimp-sim: commands are taken from participant {} ('{}') only", id.str(), name);
  }

  bool fromController(const fdds::SampleInfo& info, const char* topic) {
    const auto guid = eprosima::fastrtps::rtps::iHandle2GUID(info.publication_handle);
    updateController();
    const auto now = Clock::now();
    if (!controller_) {
      // A writer not named rimp-reactive is adopted only once none has turned up for a while:
      // discovery announces writers one by one, and a step runs as soon as its command is in,
      // so adopting the first command's writer at once let another participant drive the first
      // steps before rimp-reactive's writer was known.
      // (cmd_vel only: a gripper command is adopted at once. One from a participant that is not
      // the controller is ignored below like its cmd_vel; rimp-reactive sends an unanswered
      // gripper command again, so a restarted controller's is applied once it takes over.)
      const std::string name = node_.participantName(guid.guidPrefix);
      if (name != kController && std::string(topic) == rd::topics::kCmdVel.name) {
        if (!first_foreign_command_) first_foreign_command_ = now;
        if (now - *first_foreign_command_ < kAdoptAfter) return false;
      }
      choose(guid.guidPrefix, name);
    }
    // A restarted rimp-reactive writes while its crashed predecessor still counts as alive
    // (until its lease ends): once the controller has been silent for the lockstep timeout, the
    // new rimp-reactive takes over rather than wait out the lease.
    if (guid.guidPrefix != *controller_ && node_.participantName(guid.guidPrefix) == kController &&
        now - last_controller_sample_ > std::chrono::duration<double>(sim_.knowledge().sim.lockstep_timeout)) {
      spdlog::warn("rimp-sim: the controller ('{}') has been silent for {} s; another {} takes over",
                   controller_name_, sim_.knowledge().sim.lockstep_timeout, kController);
      choose(guid.guidPrefix, kController);
    }
    if (guid.guidPrefix == *controller_) {
      last_controller_sample_ = now;
      return true;
    }
    ++foreign_commands;
    // Rate-limited: the first sample of each foreign writer, then at most one line a second.
    if (foreign_writers_.insert(guid).second || now - last_foreign_log_ > std::chrono::seconds(1)) {
      last_foreign_log_ = now;
      std::ostringstream id;
      id << guid;
      spdlog::error("rimp-sim: ignored a {} sample from writer {} ('{}'): not this run's controller ('{}'); "
                    "{} ignored so far",
                    topic, id.str(), node_.participantName(guid.guidPrefix), controller_name_, foreign_commands);
    }
    return false;
  }

  void onCommand(const msg::VelocityCommand& c) {
    latest_ = c;
    latest_at_ = Clock::now();
    // Commands for other steps are late or early answers: lockstep ignores them.
    if (lockstep_ && !limit_logged_ && c.step() == sim_.robotState().step) advance(c);
  }

  // Lockstep: step k with this command (none: zero velocity), then step k+1's sensors.
  void advance(const std::optional<msg::VelocityCommand>& command) {
    const auto k = sim_.robotState().step;
    if (!active_) {
      node_.setState(msg::NODE_ACTIVE, "stepping");
      active_ = true;
    } else {
      timing.wait += secondsBetween(lockstep_->wait_start, Clock::now());  // not the start-up wait
    }
    logCommand(node_, k, sim_.setCommand(command ? command->v() : 0.0, command ? command->omega() : 0.0));
    const bool checkpoint = stepOnce(lockstep_->steps_per_checkpoint, false);
    beginStep();
    // The sim second's checkpoint once the next sensors are out: the same state (publishing
    // changes none), written while the controller computes instead of before it can start
    // (half a million instructions and a file write and rename: issue 14).
    if (checkpoint) writeCheckpoint();
  }

  // Lockstep: publishes the sensors of the step now due and starts waiting for its command; at
  // the time limit, the final state once, then holding.
  void beginStep() {
    if (sim_.timeLimitReached()) {
      if (limit_logged_) return;
      // The final state too, so observers (rimp monitor) see the limit's time itself.
      publishSensors();
      spdlog::info("rimp-sim: time limit {} s reached; holding", sim_.knowledge().sim.time_limit);
      node_.setState(msg::NODE_READY, "time limit reached");
      limit_logged_ = true;
      return;
    }
    publishSensors();
    const auto now = Clock::now();
    lockstep_->start = lockstep_->wait_start = lockstep_->last_publish = now;
  }

  // A command with NaN or infinity (rejected by validate()) answers its step with zero
  // velocity, as Simulator::setCommand refuses non-finite commands: the robot stops at once
  // instead of the lockstep waiting its timeout for a command that will not come.
  void onBadCommand(const msg::VelocityCommand& c) {
    ++rejected_commands;
    if (!lockstep_ || limit_logged_ || c.step() != sim_.robotState().step) return;
    msg::VelocityCommand zero;
    zero.header(c.header());
    zero.step(c.step());
    advance(zero);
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
  // A topic whose message is also a part of every SensorBundle.
  template <class T>
  struct PartWriter {
    std::shared_ptr<rd::Writer<T>> writer;
    int matched{-1};    // matched readers when `wanted` was last decided
    bool wanted{false};  // a reader other than a recorder is matched
    Clock::time_point last{};
    // Whether to write this step. The matched count is cheap to read; who the readers are is
    // looked up only when it changes, and again on later steps while the names do not account
    // for every matched reader (discovery may name a reader after it matched): one not yet
    // named counts as a tool (written every step) meanwhile.
    bool due(const rd::Node& node, Clock::time_point now) {
      const int count = rd::Node::matchedReaders(writer->raw());
      if (count != matched) {
        const auto names = node.matchedReaderParticipants(writer->raw());
        wanted = !names || std::any_of(names->begin(), names->end(),
                                       [](const std::string& n) { return n != kRecorder; });
        const bool named = names && static_cast<int>(names->size()) == count &&
                           std::none_of(names->begin(), names->end(), [](const std::string& n) { return n.empty(); });
        matched = named ? count : -1;
      }
      if (!wanted && now - last < kPartPeriod) return false;
      last = now;
      return true;
    }
  };
  static constexpr const char* kRecorder = "rimp-record";
  static constexpr auto kPartPeriod = std::chrono::seconds(1);  // below the state QoS deadlines
  std::shared_ptr<rd::Writer<msg::SensorBundle>> bundle_;
  PartWriter<msg::RobotState> state_;
  PartWriter<msg::SimClock> clock_;
  PartWriter<msg::LaserScan> scan_;
  PartWriter<msg::ObjectMeasurements> objects_;
  PartWriter<msg::ObstacleDetections> obstacles_;
  std::shared_ptr<rd::Writer<msg::GripperResult>> gripper_result_;
  static constexpr const char* kController = "rimp-reactive";
  static constexpr auto kAdoptAfter = std::chrono::milliseconds(500);  // see fromController()
  std::optional<Clock::time_point> first_foreign_command_;
  std::optional<eprosima::fastrtps::rtps::GuidPrefix_t> controller_;
  std::string controller_name_;
  std::set<eprosima::fastrtps::rtps::GUID_t> foreign_writers_;
  Clock::time_point last_foreign_log_{};
  Clock::time_point last_controller_sample_{};
  // Lockstep's wait for the command of the step due.
  struct Lockstep {
    std::chrono::duration<double> timeout;
    std::uint64_t steps_per_checkpoint{1};
    Clock::time_point start{};         // of the bounded wait (reset while no controller is there)
    Clock::time_point wait_start{};    // when the step's sensors went out
    Clock::time_point last_publish{};  // of the step's sensors
  };
  std::optional<Lockstep> lockstep_;  // set by runLockstep()
  bool active_{false};                // a first step was made
  std::atomic<bool> limit_logged_{false};  // lockstep: at the time limit, holding
  rimp::dds::fdds::DataReader* cmd_reader_{nullptr};
  std::optional<msg::VelocityCommand> latest_;
  Clock::time_point latest_at_{};
  // (incarnation, command id) -> the answer given (accepted, reason).
  std::map<std::pair<std::uint64_t, std::uint64_t>, std::pair<bool, std::string>> handled_;
  std::string checkpoint_path_;
  std::uint64_t world_;
  rimp::sim::PlacementLog placement_;
};

// Clamped (and, from in-process callers, refused) commands are counted in the summary; the log
// says so too, rate-limited, since a controller that oversteers does it every step.
void logCommand(rd::Node& node, std::uint64_t step, const rimp::sim::CommandResult& result) {
  if (result.refused) node.warnLimited("cmd_vel refused", "step " + std::to_string(step) + ": " + result.reason);
  if (result.clamped) node.warnLimited("cmd_vel clamped", "step " + std::to_string(step) + ": " + result.reason);
}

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
    if (settings.lockstep) process.runLockstep(timeout, steps_per_checkpoint);
    bool active = false;
    bool limit_logged = false;
    bool was_fresh = false;
    auto next_tick = Clock::now();
    while (!settings.lockstep && !node.stopRequested()) {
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
      const auto& latest = process.latest();
      const bool fresh = latest && Clock::now() - process.latestAt() < std::chrono::duration<double>(kStaleCommand) &&
                         latest->step() + kMaxCommandAge >= sim.robotState().step;
      if (!fresh && was_fresh) {
        // deploy/chaos.sh reads this line's wall-clock stamp: how long the robot moved on after
        // its controller died.
        spdlog::warn("rimp-sim: no velocity command newer than {} s and {} steps at t = {:.2f} s: the robot stops",
                     kStaleCommand, kMaxCommandAge, sim.robotState().time);
      }
      was_fresh = fresh;
      logCommand(node, sim.robotState().step, sim.setCommand(fresh ? latest->v() : 0.0, fresh ? latest->omega() : 0.0));
      next_tick += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(dt));
      while (!node.stopRequested() && Clock::now() < next_tick) {
        node.spinOnce(std::chrono::duration_cast<std::chrono::nanoseconds>(next_tick - Clock::now()));
      }
      if (!active) {
        node.setState(msg::NODE_ACTIVE, "stepping");
        active = true;
      }
      process.stepOnce(steps_per_checkpoint);
    }

    auto lock = node.lock();  // lockstep: no callback of a late command runs meanwhile
    process.writeCheckpoint();
    auto summary = sim.summaryJson();
    summary["scenario"] = scenario.knowledge.name;
    summary["missed_commands"] = process.missed;
    summary["foreign_commands"] = process.foreign_commands;
    summary["rejected_commands"] = process.rejected_commands;
    summary["mode"] = settings.lockstep ? "lockstep" : "realtime";
    // Wall time, not part of the deterministic record (it differs run to run).
    summary["timing"] = {{"steps", process.timing.steps},
                         {"compute_seconds", process.timing.compute},
                         {"publish_seconds", process.timing.publish},
                         {"wait_seconds", process.timing.wait},
                         {"first_step_unix", process.timing.first_step_unix},
                         {"last_step_unix", process.timing.last_step_unix}};
    if (options.randomize) summary["randomized_truth_seed"] = *options.randomize;
    // Each object's final true position against the task's last release of it; a run with a
    // mismatch (or a collision) is not accomplished (deploy/judge.py).
    summary["placement"] = process.placement().check(sim.knowledge(), [&sim](int id) { return sim.objectTruePosition(id); });
    nlohmann::json releases = nlohmann::json::array();
    for (const auto& r : process.placement().releases())
      releases.push_back({{"time", r.time}, {"object", r.object}, {"region", r.region}});
    summary["task_releases"] = releases;
    // Scenario and obstacle names are the user's bytes: a name that is not UTF-8 is written
    // with U+FFFD in place of the bad bytes, never an exception (nlohmann type_error.316).
    if (!options.summary_path.empty()) {
      std::ofstream out(options.summary_path);
      out << summary.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
      if (!out) spdlog::error("rimp-sim: cannot write summary to {}", options.summary_path);
    }
    std::cout << summary.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << std::endl;
  } catch (const rd::DdsError& e) {
    std::cerr << "rimp-sim: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "rimp-sim: " << options.scenario << ": " << e.what() << "\n";
    return 2;
  }
  return 0;
}

// Writes the seed corpora of the fuzz_msg_* targets (deploy/fuzz.sh runs it): real serialized
// messages, built the way the processes build them, from deploy/scenarios/rotation.yaml (three
// objects, like the fuzz targets' validation context) and a few hundred simulator steps.
//   fuzz_seeds OUTPUT_DIR     -> OUTPUT_DIR/fuzz_msg_<Type>/seed_<n>
#include "rimp/dds/convert.hpp"
#include "rimp/dds/validate.hpp"
#include "rimp/scenario/scenario.hpp"
#include "rimp/sim/simulator.hpp"
#include "rimp/sim/to_msg.hpp"
#include "rimp/dds/node.hpp"

#include <Eigen/LU>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

namespace rd = rimp::dds;
namespace msg = rimp::msg;
namespace fs = std::filesystem;

namespace {

fs::path out_dir;
int written = 0;

template <class T>
void seed(T& m, std::uint64_t seq) {
  m.header().seq(seq);
  m.header().stamp(0.05 * static_cast<double>(seq));
  if (auto bad = rd::validate(m, rd::ValidationContext{3})) {
    std::cerr << "fuzz_seeds: a seed of " << rd::MessageTraits<T>::kName << " is invalid: " << bad->message << "\n";
    std::exit(1);
  }
  typename rd::MessageTraits<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)() + 4);
  if (!type.serialize(&m, &payload)) std::exit(1);
  const fs::path dir = out_dir / (std::string("fuzz_msg_") + rd::MessageTraits<T>::kName);
  fs::create_directories(dir);
  std::ofstream out(dir / ("seed_" + std::to_string(seq)), std::ios::binary);
  out.write(reinterpret_cast<const char*>(payload.data), payload.length);
  ++written;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_seeds OUTPUT_DIR\n";
    return 2;
  }
  out_dir = argv[1];
  const auto scenario = rimp::scenario::loadScenarioWithTruth(RIMP_SOURCE_DIR "/deploy/scenarios/rotation.yaml");
  const auto& k = scenario.knowledge;
  rimp::sim::Simulator sim(scenario, 1);
  std::uint64_t seq = 0;
  for (int step = 0; step < 300; ++step) {
    sim.setCommand(0.3, step < 150 ? 0.2 : -0.3);
    sim.step();
    if (step % 60 != 0) continue;
    ++seq;
    // rimp-sim's own message assembly (rimp/sim/to_msg.hpp).
    msg::SensorBundle bundle = rimp::sim::bundleMsg(sim, {msg::CLOCK_MODE_LOCKSTEP, 0x5eed});
    // A bundle's parts carry its header (Writer::publish copies it in).
    bundle.header().seq(seq);
    bundle.header().stamp(0.05 * static_cast<double>(seq));
    rd::propagateHeader(bundle);
    seed(bundle, seq);
    msg::RobotState state = bundle.state();
    seed(state, seq);
    msg::VelocityCommand cmd;
    cmd.step(bundle.step());
    cmd.v(0.3);
    cmd.omega(-0.3);
    seed(cmd, seq);
    msg::SimClock clock = bundle.clock();
    seed(clock, seq);
    msg::LaserScan m = bundle.scan();
    seed(m, seq);
    msg::ObjectMeasurements objects = bundle.objects();
    seed(objects, seq);
    // Beyond what the simulator recognized: the known polygons too, for longer sequences.
    msg::ObstacleDetections obstacles = bundle.obstacles();
    for (const auto& p : k.workspace.known) obstacles.polygons().push_back(rd::toMsg(p.vertices, p.name));
    seed(obstacles, seq);
  }
  msg::MapSnapshot map;
  map.revision(4);
  map.boundary(rd::toMsg(k.workspace.boundary, "boundary"));
  for (const auto& p : k.workspace.known) map.polygons().push_back(rd::toMsg(p.vertices, p.name));
  map.disks().push_back(rd::toMsg(rimp::geometry::Disk{{5.0, 5.0}, 0.3}, ""));
  msg::MapUpdate update;
  update.world_map(map);
  seed(update, 1);
  for (const auto& o : k.objects) {
    const auto s = static_cast<std::uint64_t>(o.id);
    msg::ObjectBelief b;
    b.object_id(o.id);
    b.mean(rd::toMsg(o.mean));
    b.covariance(rd::toRowMajor(o.covariance));
    b.det_covariance(o.covariance.determinant());
    seed(b, s);
    msg::PlanRequest r;
    r.request_id(s);
    r.object_id(o.id);
    r.start(rd::toMsg(k.robot.initial_pose.position));
    r.robot_radius(k.robot.radius);
    for (const auto& p : k.objects) {
      msg::ObjectPrior prior;
      prior.object_id(p.id);
      prior.radius(p.radius);
      prior.mean(rd::toMsg(p.mean));
      prior.covariance(rd::toRowMajor(p.covariance));
      r.priors().push_back(prior);
    }
    r.world_map(map);
    r.reason(static_cast<msg::PlanReason>(o.id % 6));
    seed(r, s);
    msg::WaypointBundle w;
    w.request_id(s);
    w.object_id(o.id);
    w.reason(o.id == 2 ? "" : "sensing region unreachable");
    w.outcome(o.id == 2 ? msg::PLAN_FOUND : msg::PLAN_INFEASIBLE);
    for (int i = 0; i < 4; ++i) {
      msg::Waypoint p;
      p.position(rd::toMsg(k.robot.initial_pose.position + rimp::geometry::Vec2(0.5 * i, 0.0)));
      p.mu_offline(rd::toMsg(o.mean));
      p.sigma_offline(rd::toRowMajor(o.covariance / (1.0 + i)));
      p.det_sigma_offline((o.covariance / (1.0 + i)).determinant());
      w.waypoints().push_back(p);
    }
    w.grasp_point(rd::toMsg(o.mean));
    w.statistics().iterations(120);
    w.statistics().time_to_first_solution(0.01);
    w.statistics().planning_time(0.2);
    w.statistics().cost(0.5);
    seed(w, s);
    for (int kind = 0; kind < 2; ++kind) {
      msg::SymbolicAction a;
      a.action_id(2 * s + kind);
      a.kind(static_cast<msg::ActionKind>(kind));
      a.object_id(o.id);
      if (kind == 1) {
        a.region(k.regions[static_cast<std::size_t>(o.id - 1) % k.regions.size()].name);
        a.target(rd::toMsg(k.regions[static_cast<std::size_t>(o.id - 1) % k.regions.size()].centroid()));
      }
      a.automaton_state(static_cast<uint32_t>(kind));
      a.next_state(static_cast<uint32_t>(kind + 1));
      seed(a, 2 * s + kind);
      msg::ActionResult result;
      result.action_id(2 * s + kind);
      result.outcome(kind == 0 ? msg::OUTCOME_SUCCEEDED : msg::OUTCOME_FAILED);
      result.reason(kind == 0 ? msg::FAILURE_NONE : msg::FAILURE_BLOCKED);
      result.message(kind == 0 ? "" : "blocked by object 2 at the release target");
      seed(result, 2 * s + kind);
      msg::GripperCommand g;
      g.command_id(2 * s + kind);
      g.action(static_cast<msg::GripperAction>(kind));
      g.object_id(o.id);
      seed(g, 2 * s + kind);
      msg::GripperResult gr;
      gr.command_id(2 * s + kind);
      gr.accepted(kind == 0);
      gr.reason(kind == 0 ? "" : "release refused: not holding object " + std::to_string(o.id));
      seed(gr, 2 * s + kind);
    }
  }
  msg::TaskStatus status;
  status.automaton_state(2);
  status.distance(3);
  status.phase(msg::TASK_RUNNING);
  status.current_action_id(4);
  status.current_action("ReleaseObject(1, r2)");
  status.blocked_actions("(2, 3, release_1_r2)");
  status.message("executing");
  status.controller_state("q 2\ngripper 1\nblocks 1 2 3 release_1_r2\n");
  seed(status, 1);
  msg::NodeStatus node;
  node.node("rimp-sim");
  node.state(msg::NODE_ACTIVE);
  node.heartbeat(12);
  node.pid(4242);
  node.message("stepping");
  msg::RejectionCount c;
  c.topic("rt/rimp/robot/cmd_vel");
  c.reason(rd::kReasonNonFinite);
  c.count(2);
  node.rejections().push_back(c);
  seed(node, 1);
  std::cout << "fuzz_seeds: " << written << " seeds in " << out_dir.string() << "\n";
  return 0;
}

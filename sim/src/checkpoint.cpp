// Simulator checkpoints (issue 11): everything a step depends on, so `rimp-sim --resume` goes on
// from the same world. The sensors are pure functions of (seed, step, state) (simulator.hpp),
// so (seed, step) is the whole random-number state.
#include "rimp/sim/simulator.hpp"

#include <algorithm>
#include <stdexcept>

namespace rimp::sim {

namespace {

using nlohmann::json;

json pose(const Pose2& p) { return {p.position.x(), p.position.y(), p.psi}; }
Pose2 pose(const json& j) {
  Pose2 p;
  p.position = {j.at(0).get<double>(), j.at(1).get<double>()};
  p.psi = j.at(2).get<double>();
  return p;
}
json infinite(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
double infinite(const json& j) { return j.is_null() ? std::numeric_limits<double>::infinity() : j.get<double>(); }

}  // namespace

json Simulator::checkpoint() const {
  json objects = json::array();
  for (int id : world_.objectIds()) {
    const auto& p = world_.objectPosition(id);
    objects.push_back({{"id", id}, {"position", {p.x(), p.y()}}});
  }
  json recognized = json::array();
  for (const auto& r : recognized_) recognized.push_back({{"name", r.name}, {"time", r.time}, {"step", r.step}});
  json collisions = json::array();
  for (const auto& e : summary_.collision_events)
    collisions.push_back({{"time", e.time}, {"step", e.step}, {"body", e.body}, {"with", e.with},
                          {"pose", pose(e.pose)}, {"v", e.v}, {"omega", e.omega}});
  json gripper = json::array();
  for (const auto& g : summary_.gripper_events)
    gripper.push_back({{"success", g.success}, {"grasp", g.action == GripperAction::Grasp}, {"object", g.object_id},
                       {"reason", g.reason}, {"time", g.time}, {"step", g.step}});
  const Summary& s = summary_;
  return {{"format", "rimp-sim-checkpoint 1"},
          {"scenario", knowledge_.name},
          {"seed", seed_},
          {"step", k_},
          {"pose", pose(pose_)},
          {"command", {v_cmd_, omega_cmd_}},
          {"applied", {v_applied_, omega_applied_}},
          {"held", held_},
          {"objects", objects},
          {"recognized", recognized},
          {"summary",
           {{"path_length", s.path_length},
            {"collisions", s.collisions},
            {"collision_events", collisions},
            {"min_clearance", infinite(s.min_clearance)},
            {"min_clearance_with", s.min_clearance_with},
            {"min_clearance_time", s.min_clearance_time},
            {"min_obstacle_clearance", infinite(s.min_obstacle_clearance)},
            {"min_obstacle_clearance_with", s.min_obstacle_clearance_with},
            {"min_obstacle_clearance_time", s.min_obstacle_clearance_time},
            {"commands", {s.commands, s.refused_commands, s.clamped_commands}},
            {"gripper", {s.grasps, s.refused_grasps, s.releases, s.refused_releases}},
            {"gripper_events", gripper},
            {"fcl_fallbacks", world_.fclFallbacks() + restored_fcl_fallbacks_}}}};
}

void Simulator::restore(const json& j) {
  try {
    if (j.at("format").get<std::string>() != "rimp-sim-checkpoint 1")
      throw std::invalid_argument("not a rimp-sim checkpoint (format '" + j.at("format").get<std::string>() + "')");
    if (j.at("scenario").get<std::string>() != knowledge_.name)
      throw std::invalid_argument("the checkpoint is of scenario '" + j.at("scenario").get<std::string>() +
                                  "', not '" + knowledge_.name + "'");
    if (j.at("seed").get<std::uint64_t>() != seed_)
      throw std::invalid_argument("the checkpoint was written with seed " + std::to_string(j.at("seed").get<std::uint64_t>()) +
                                  ", this simulator has seed " + std::to_string(seed_));
    Summary s;
    const json& js = j.at("summary");
    s.path_length = js.at("path_length").get<double>();
    s.collisions = js.at("collisions").get<std::uint64_t>();
    for (const auto& e : js.at("collision_events"))
      s.collision_events.push_back({e.at("time").get<double>(), e.at("step").get<std::uint64_t>(),
                                    e.at("body").get<std::string>(), e.at("with").get<std::string>(), pose(e.at("pose")),
                                    e.at("v").get<double>(), e.at("omega").get<double>()});
    s.min_clearance = infinite(js.at("min_clearance"));
    s.min_clearance_with = js.at("min_clearance_with").get<std::string>();
    s.min_clearance_time = js.at("min_clearance_time").get<double>();
    s.min_obstacle_clearance = infinite(js.at("min_obstacle_clearance"));
    s.min_obstacle_clearance_with = js.at("min_obstacle_clearance_with").get<std::string>();
    s.min_obstacle_clearance_time = js.at("min_obstacle_clearance_time").get<double>();
    s.commands = js.at("commands").at(0).get<std::uint64_t>();
    s.refused_commands = js.at("commands").at(1).get<std::uint64_t>();
    s.clamped_commands = js.at("commands").at(2).get<std::uint64_t>();
    s.grasps = js.at("gripper").at(0).get<std::uint64_t>();
    s.refused_grasps = js.at("gripper").at(1).get<std::uint64_t>();
    s.releases = js.at("gripper").at(2).get<std::uint64_t>();
    s.refused_releases = js.at("gripper").at(3).get<std::uint64_t>();
    for (const auto& g : js.at("gripper_events")) {
      GripperResult r;
      r.success = g.at("success").get<bool>();
      r.action = g.at("grasp").get<bool>() ? GripperAction::Grasp : GripperAction::Release;
      r.object_id = g.at("object").get<int>();
      r.reason = g.at("reason").get<std::string>();
      r.time = g.at("time").get<double>();
      r.step = g.at("step").get<std::uint64_t>();
      s.gripper_events.push_back(r);
    }
    // Written since the checkpoint carries it (an older one has none: 0).
    const std::size_t fcl_fallbacks = js.contains("fcl_fallbacks") ? js.at("fcl_fallbacks").get<std::size_t>() : 0;
    std::vector<RecognizedPolygon> recognized;
    std::vector<bool> is_recognized(world_.recognizableCount(), false);
    for (const auto& r : j.at("recognized")) {
      const std::string name = r.at("name").get<std::string>();
      std::size_t i = 0;
      while (i < world_.recognizableCount() && world_.recognizable(i).name != name) ++i;
      if (i == world_.recognizableCount()) throw std::invalid_argument("unknown recognizable polygon '" + name + "'");
      is_recognized[i] = true;
      recognized.push_back({name, world_.recognizable(i).vertices, r.at("time").get<double>(),
                            r.at("step").get<std::uint64_t>()});
      s.recognized.push_back(name);
    }
    const int held = j.at("held").get<int>();
    if (held != 0 && !world_.hasObject(held)) throw std::invalid_argument("held object " + std::to_string(held) + " is unknown");
    std::vector<std::pair<int, Vec2>> objects;
    for (const auto& o : j.at("objects")) {
      const int id = o.at("id").get<int>();
      if (!world_.hasObject(id)) throw std::invalid_argument("object " + std::to_string(id) + " is unknown");
      objects.emplace_back(id, Vec2(o.at("position").at(0).get<double>(), o.at("position").at(1).get<double>()));
    }
    // Everything read: now change the simulator.
    k_ = j.at("step").get<std::uint64_t>();
    pose_ = pose(j.at("pose"));
    v_cmd_ = j.at("command").at(0).get<double>();
    omega_cmd_ = j.at("command").at(1).get<double>();
    v_applied_ = j.at("applied").at(0).get<double>();
    omega_applied_ = j.at("applied").at(1).get<double>();
    held_ = held;
    for (const auto& [id, p] : objects) world_.setObjectPosition(id, p);
    recognized_ = std::move(recognized);
    is_recognized_ = std::move(is_recognized);
    s.steps = k_;
    s.sim_time = static_cast<double>(k_) * knowledge_.sim.dt;
    summary_ = std::move(s);
    // The world's counter starts at this process's start; the checkpoint's goes on from it.
    restored_fcl_fallbacks_ = fcl_fallbacks - std::min(fcl_fallbacks, world_.fclFallbacks());
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("malformed checkpoint: ") + e.what());
  }
}

}  // namespace rimp::sim

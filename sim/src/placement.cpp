#include "rimp/sim/placement.hpp"

#include <stdexcept>

namespace rimp::sim {

void PlacementLog::onAction(std::uint64_t action_id, bool is_release, int object, const std::string& region) {
  actions_[action_id] = {is_release, object, region};
}

void PlacementLog::onResult(std::uint64_t action_id, bool succeeded, double time) {
  // Results are transient-local commands: a late-joining reader sees old ones again.
  if (!answered_.emplace(action_id, succeeded).second || !succeeded) return;
  const auto it = actions_.find(action_id);
  if (it == actions_.end()) return;
  if (!it->second.is_release) {
    held_[it->second.object] = true;  // grasped again by the task: no placement claimed now
    return;
  }
  held_[it->second.object] = false;
  releases_.push_back({it->second.object, it->second.region, time});
}

nlohmann::json PlacementLog::check(const scenario::Knowledge& knowledge,
                                   const std::function<geometry::Vec2(int)>& truth) const {
  std::map<int, Release> last;
  for (const auto& r : releases_) last[r.object] = r;
  nlohmann::json objects = nlohmann::json::array();
  int mismatches = 0;
  std::size_t checked = 0;
  for (const auto& [id, r] : last) {
    const geometry::Vec2 p = truth(id);
    if (const auto h = held_.find(id); h != held_.end() && h->second) {
      // A recurrent task stopped mid-carry: the object is in the task's hands, not placed.
      objects.push_back({{"object", id}, {"region", r.region}, {"released_at", r.time}, {"position", {p.x(), p.y()}},
                         {"held", true}});
      continue;
    }
    ++checked;
    const auto* region = knowledge.region(r.region);
    const bool inside = region != nullptr && geometry::contains(region->polygon, p);
    const double outside = region == nullptr ? -1.0 : inside ? 0.0 : geometry::distanceToBoundary(region->polygon, p);
    if (!inside) ++mismatches;
    objects.push_back({{"object", id},
                       {"region", r.region},
                       {"released_at", r.time},
                       {"position", {p.x(), p.y()}},
                       {"inside", inside},
                       {"distance_outside", outside}});
  }
  return {{"checked", checked}, {"mismatches", mismatches}, {"objects", objects}};
}

nlohmann::json PlacementLog::toJson() const {
  nlohmann::json actions = nlohmann::json::array();
  for (const auto& [id, a] : actions_)
    actions.push_back({{"id", id}, {"release", a.is_release}, {"object", a.object}, {"region", a.region}});
  nlohmann::json answered = nlohmann::json::array();
  for (const auto& [id, ok] : answered_) answered.push_back({id, ok});
  nlohmann::json releases = nlohmann::json::array();
  for (const auto& r : releases_) releases.push_back({{"object", r.object}, {"region", r.region}, {"time", r.time}});
  nlohmann::json held = nlohmann::json::array();
  for (const auto& [id, h] : held_) held.push_back({id, h});
  return {{"actions", actions}, {"answered", answered}, {"releases", releases}, {"held", held}};
}

PlacementLog PlacementLog::fromJson(const nlohmann::json& j) {
  PlacementLog log;
  try {
    for (const auto& a : j.at("actions"))
      log.actions_[a.at("id").get<std::uint64_t>()] = {a.at("release").get<bool>(), a.at("object").get<int>(),
                                                       a.at("region").get<std::string>()};
    for (const auto& a : j.at("answered")) log.answered_[a.at(0).get<std::uint64_t>()] = a.at(1).get<bool>();
    for (const auto& r : j.at("releases"))
      log.releases_.push_back({r.at("object").get<int>(), r.at("region").get<std::string>(), r.at("time").get<double>()});
    for (const auto& h : j.at("held")) log.held_[h.at(0).get<int>()] = h.at(1).get<bool>();
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("malformed placement log: ") + e.what());
  }
  return log;
}

}  // namespace rimp::sim

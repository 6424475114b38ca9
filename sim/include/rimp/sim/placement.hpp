// The run summary's placement check: every object must end where the task last put it.
//
// The symbolic controller's actions (rt/rimp/task/action) name the region of each release, and
// the executor's results (rt/rimp/task/result) say which actions succeeded; so the last
// successful ReleaseObject(i, r) of the run is the task's last release of object i. Fix-mode
// releases are not symbolic actions and do not count: an object Fix mode moved out of its goal
// must be put back (issue 10, item 3). No DDS here: rimp-sim feeds it from its subscriptions.
#pragma once

#include "rimp/scenario/scenario.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace rimp::sim {

class PlacementLog {
 public:
  struct Release {
    int object{0};
    std::string region;
    double time{0.0};  ///< sim time of the result [s]
  };

  /// A symbolic action as published (only releases matter; the last sample per id wins).
  void onAction(std::uint64_t action_id, bool is_release, int object, const std::string& region);
  /// The executor's result for an action; a success of a known release is recorded once.
  void onResult(std::uint64_t action_id, bool succeeded, double time);

  /// Every successful task release, in the order the results came.
  const std::vector<Release>& releases() const { return releases_; }

  /// {"checked", "mismatches", "objects": [{object, region, released_at, position, inside,
  /// distance_outside}]}: for each object with a task release, whether its final true position
  /// lies in the region of its last one (an object centre on the region's edge counts as in).
  /// An object the task grasped again after its last release (a recurrent task stopped
  /// mid-carry) is listed with "held": true and not checked.
  nlohmann::json check(const scenario::Knowledge& knowledge, const std::function<geometry::Vec2(int)>& truth) const;

  /// Everything the log knows, for rimp-sim's checkpoint (issue 11): a resumed simulator must
  /// judge the releases made before its restart, and must not count a replayed result twice.
  nlohmann::json toJson() const;
  /// The inverse of toJson(); throws std::invalid_argument naming what is malformed.
  static PlacementLog fromJson(const nlohmann::json& j);

 private:
  struct Pending {
    bool is_release{false};
    int object{0};
    std::string region;
  };
  std::map<std::uint64_t, Pending> actions_;
  std::map<std::uint64_t, bool> answered_;
  std::vector<Release> releases_;
  std::map<int, bool> held_;  ///< true while the task's last success on the object is a grasp
};

}  // namespace rimp::sim

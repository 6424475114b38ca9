// rimp's world generator: random scenarios by family, each checked solvable before it is
// returned (deploy/scenarios/README.md, "Generated worlds").
//
// A world is drawn from a seed alone (std::mt19937_64 with hand-written uniform and normal
// transforms, so the same seed gives the same file with any standard library), written to YAML,
// read back by the scenario loader (every generated file loads) and checked on a grid: the robot
// disk reaches a grasp pose of every task object, and the carried pair (robot plus object, in
// position and heading) reaches the object's release target, step after step in the task's order.
// A draw that fails any of that is discarded and the next attempt drawn from the same seed.
#pragma once

#include "rimp/scenario/scenario.hpp"

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace rimp::worldgen {

enum class Family {
  Pick,      ///< one pick-and-place
  Sequence,  ///< K pick-and-place steps in a fixed order
  Rotation,  ///< K objects each start on the release target of another (K = 2: a swap); Fix mode
  Rooms,     ///< rooms separated by known walls with one doorway each (non-convex free space)
  Hidden,    ///< an unknown slab between the start and each object hides it from the start side
  Prior,     ///< prior errors drawn uniformly from 0 to 3 sigma (Mahalanobis)
  Patrol,    ///< a recurrent task: shuttle one object between two regions, judged over a time
  Clutter,   ///< 20 objects (3 of them in the task) and 30 unknown obstacles
};

/// Every family name, in the order above ("pick", "sequence", ...).
const std::vector<std::string>& familyNames();
std::string toString(Family family);
/// "swap" is accepted as rotation with two objects.
std::optional<Family> parseFamily(const std::string& name);

struct Options {
  Family family{Family::Pick};
  std::uint64_t seed{1};
  /// Task objects (sequence, rotation, rooms, hidden, prior; clutter: all objects); 0 = the
  /// family's default. Pick and patrol move one object.
  int objects{0};
  /// Unknown obstacles; -1 = the family's default.
  int obstacles{-1};
  /// Tighter worlds: gaps down to 2r + 0.08 m, doorways 0.8-1.1 m, fields of view of 180 or 270
  /// degrees, correlated and overlapping priors, the truth up to 3.5 sigma from the prior mean
  /// (in rooms possibly in another room than the mean).
  bool hard{false};
  /// sim.time_limit [s]; 0 = estimated from the world's path lengths.
  double time_limit{0.0};
  /// Draws tried before giving up.
  int max_attempts{200};
};

/// One step of the task's nominal order: carry `object` to the centroid of `region`.
struct Step {
  int object{0};
  std::string region;
};

/// How a run of the world is judged beyond "the symbolic controller reported accomplished".
/// Written into the file's header as one line "# judge: ..." that deploy/judge.py reads.
struct Judge {
  /// Patrol: complete cycles needed by the time limit (0 for the other families). A cycle is
  /// one successful release of the object in each of `cycle_regions`.
  int cycles{0};
  int cycle_object{0};
  std::vector<std::string> cycle_regions;
};

struct World {
  Options options;
  scenario::ScenarioWithTruth scenario;
  std::vector<Step> steps;           ///< the nominal order the solvability check followed
  Judge judge;
  std::vector<std::string> notes;    ///< header lines: what the world exercises, figures drawn
  int attempt{0};                    ///< 0-based draw that was accepted
  std::string yaml;                  ///< the file, exactly as loaded back
};

class GenerateError : public std::runtime_error {
 public:
  GenerateError(const std::string& message, bool bad_options) : std::runtime_error(message), bad_options_(bad_options) {}
  /// True for options out of range (the user's input), false when no draw passed the checks.
  bool badOptions() const { return bad_options_; }

 private:
  bool bad_options_;
};

/// Draws a solvable world. Throws GenerateError on bad options (objects/obstacles out of
/// range) or when no draw within max_attempts passes the checks (the message says which check
/// failed last).
World generate(const Options& options);

/// Result of the grid check.
struct Solvability {
  bool ok{false};
  std::string why;                   ///< the first failing step when !ok
  std::vector<double> carry_lengths; ///< grid path length of each step's carry [m]
  std::vector<double> approach_lengths;  ///< robot path to each step's grasp pose [m]
};

/// Grid check of a scenario against a nominal order of steps. `movable_obstacles`: the other
/// objects block the robot and the carried pair where they stand (updated as steps complete);
/// false ignores them (Fix mode moves them: the rotation family). `grid` is the cell size [m].
Solvability checkSolvable(const scenario::ScenarioWithTruth& scenario, const std::vector<Step>& steps,
                          bool movable_obstacles, double grid = 0.04);

/// The YAML text of a scenario, every key written out, with `header` lines as comments on top.
std::string toYaml(const scenario::ScenarioWithTruth& scenario, const std::vector<std::string>& header);

}  // namespace rimp::worldgen

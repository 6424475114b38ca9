// Randomized truth for batch runs (rimp-sim --randomize-truth SEED): the robot's knowledge is
// unchanged; the world it meets is drawn anew.
#pragma once

#include "rimp/scenario/scenario.hpp"

#include <cstdint>

namespace rimp::sim {

struct RandomizeOptions {
  double obstacle_jitter{0.2};  ///< std of the translation of each unknown obstacle [m]
  int attempts{200};            ///< draws before giving up
};

/// Object positions drawn from their Gaussian priors, unknown obstacles translated by
/// N(0, jitter^2 I); a draw is kept only when the simulator accepts it (nothing in collision,
/// everything inside the workspace). Deterministic for a seed. Throws std::runtime_error when
/// no valid draw is found within the attempts.
scenario::ScenarioWithTruth randomizeTruth(const scenario::ScenarioWithTruth& s, std::uint64_t seed,
                                           const RandomizeOptions& options = {});

}  // namespace rimp::sim

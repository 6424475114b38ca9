#include "rimp/sim/randomize.hpp"

#include "rimp/sim/simulator.hpp"

#include <Eigen/Cholesky>

#include <random>
#include <stdexcept>

namespace rimp::sim {

scenario::ScenarioWithTruth randomizeTruth(const scenario::ScenarioWithTruth& s, std::uint64_t seed,
                                           const RandomizeOptions& options) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto gaussian = [&]() { return geometry::Vec2(normal(rng), normal(rng)); };
  const auto& boundary = s.knowledge.workspace.boundary;
  for (int attempt = 0; attempt < options.attempts; ++attempt) {
    scenario::ScenarioWithTruth draw = s;
    for (auto& [id, position] : draw.truth.object_positions) {
      const auto* prior = s.knowledge.object(id);
      if (prior == nullptr) continue;
      const Eigen::Matrix2d L = prior->covariance.llt().matrixL();
      position = prior->mean + L * gaussian();
    }
    for (auto& o : draw.truth.unknown_obstacles) {
      const geometry::Vec2 shift = options.obstacle_jitter * gaussian();
      if (o.is_disk) {
        o.disk.center += shift;
      } else {
        for (auto& v : o.polygon) v += shift;
      }
    }
    bool inside = true;
    for (const auto& [id, position] : draw.truth.object_positions) {
      const auto* prior = s.knowledge.object(id);
      const double rho = prior != nullptr ? prior->radius : 0.0;
      if (!geometry::contains(boundary, position) || geometry::distanceToBoundary(boundary, position) < rho) inside = false;
      // Two objects may not overlap (the simulator treats the others as obstacles of each).
      for (const auto& [other, q] : draw.truth.object_positions) {
        const auto* po = s.knowledge.object(other);
        if (other > id && po != nullptr && (q - position).norm() < rho + po->radius + 1e-3) inside = false;
      }
    }
    if (!inside) continue;
    try {
      Simulator check(draw, seed);  // rejects anything in collision
      return draw;
    } catch (const std::invalid_argument&) {
      continue;
    }
  }
  throw std::runtime_error("no collision-free random truth in " + std::to_string(options.attempts) +
                           " draws (seed " + std::to_string(seed) + ")");
}

}  // namespace rimp::sim

// Hard planning problems for the benchmark and the RIG-tree tests (issue 14): N objects whose
// priors are correlated in clusters (a shared, uncertain placement of each cluster, so measuring
// one object informs the others), a cluttered map (random walls and disks), and a threshold that
// needs many measurements (a high noise floor against a small eps). Every random choice comes
// from the scene's seed.
#pragma once

#include "rimp/informative/collision_map.hpp"
#include "rimp/informative/plan_request.hpp"

#include "reference_problems.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace rimp::informative::testing {

struct HardSceneSpec {
  int objects{12};          ///< N (5..20)
  int cluster_size{5};      ///< objects sharing one placement uncertainty
  double correlation{0.9};  ///< shared part of each object's prior variance within a cluster
  double variance{4.0};     ///< prior variance per axis of every object [m^2]
  double spread{4.0};       ///< cluster members lie within this of the cluster's centre [m]
  int walls{10};            ///< thin rectangular walls
  int disks{20};            ///< round obstacles (walls + disks = obstacles)
  double size{14.0};        ///< square workspace side [m]
  double range{3.0};        ///< sensing range [m]
  double noise_floor{0.05}; ///< sigma_min [m]: one close measurement gives det ~ sigma_min^4
  double eps{5e-8};         ///< needs about sigma_min^2 / sqrt(eps) ~ 11 measurements near mu_i
  double step{0.5};         ///< lattice step d [m]
};

/// A hard request: target object 1 (the first of cluster 0), start in a free corner region far
/// from it. Means are drawn free of obstacles; the joint covariance is block-diagonal over
/// clusters, each block (1 - c) v I per object plus c v (1 1^T kron I_2) shared (c = correlation,
/// v = variance).
inline PlanRequest hardScene(const HardSceneSpec& spec, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  PlanRequest request;
  const double w = spec.size;
  request.map.boundary = rectangle(0, 0, w, w);
  request.robot_radius = 0.25;
  for (int k = 0; k < spec.walls; ++k) {
    const double x = 1.0 + (w - 3.0) * unit(rng);
    const double y = 1.0 + (w - 3.0) * unit(rng);
    const double length = 1.5 + 2.5 * unit(rng);
    request.map.polygons.push_back(unit(rng) < 0.5 ? rectangle(x, y, x + 0.25, std::min(w - 0.6, y + length))
                                                   : rectangle(x, y, std::min(w - 0.6, x + length), y + 0.25));
  }
  for (int k = 0; k < spec.disks; ++k)
    request.map.disks.push_back(
        geometry::Disk{Vec2(0.8 + (w - 1.6) * unit(rng), 0.8 + (w - 1.6) * unit(rng)), 0.15 + 0.3 * unit(rng)});
  const CollisionMap map(request.map);
  const auto draw = [&](Vec2 lower, Vec2 upper, double clearance) {
    for (int attempt = 0;; ++attempt) {
      const Vec2 p(lower.x() + (upper.x() - lower.x()) * unit(rng), lower.y() + (upper.y() - lower.y()) * unit(rng));
      if (map.isDiskFree(p, clearance) || attempt > 10000) return p;
    }
  };
  request.start.position = draw(Vec2(0.5, 0.5), Vec2(0.3 * w, 0.3 * w), request.robot_radius + 0.05);
  // Clusters: a centre, then members within `spread` of it; cluster 0 (the target's) far from the
  // start, so its members lie between (measuring them on the way informs the target).
  const int n = spec.objects;
  const int clusters = (n + spec.cluster_size - 1) / spec.cluster_size;
  Eigen::MatrixXd joint = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  const double total = spec.variance;
  const double shared = spec.correlation * total;
  int id = 0;
  for (int c = 0; c < clusters; ++c) {
    const Vec2 centre = c == 0 ? draw(Vec2(0.6 * w, 0.6 * w), Vec2(w - 1.0, w - 1.0), 0.6)
                               : draw(Vec2(1.5, 1.5), Vec2(w - 1.5, w - 1.5), 0.6);
    const int first = id;
    for (int k = 0; k < spec.cluster_size && id < n; ++k, ++id) {
      PriorObject object;
      object.id = id + 1;
      object.radius = 0.1;
      const Vec2 spread(spec.spread, spec.spread);
      object.mean = k == 0 ? centre : draw(centre - spread, centre + spread, 0.35);
      object.mean = object.mean.cwiseMax(Vec2(0.4, 0.4)).cwiseMin(Vec2(w - 0.4, w - 0.4));
      object.covariance = total * Eigen::Matrix2d::Identity();
      request.objects.push_back(object);
    }
    for (int a = first; a < id; ++a)
      for (int b = first; b < id; ++b)
        joint.block(2 * a, 2 * b, 2, 2) = (a == b ? total : shared) * Eigen::Matrix2d::Identity();
  }
  request.joint_covariance = joint;
  request.object_id = 1;
  request.sensor.range = spec.range;
  request.sensor.noise_fraction = 0.05;
  request.sensor.noise_floor = spec.noise_floor;
  request.eps = spec.eps;
  request.params.step = spec.step;
  request.params.check_segments = true;
  request.params.allow_stay = false;
  request.params.seed = seed;
  return request;
}

}  // namespace rimp::informative::testing

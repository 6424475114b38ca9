// OMPL samplers with a per-instance seed. OMPL's samplers seed from its global seed, which is
// ignored once any RNG exists; reseeding the sampler's own RNG makes each use reproducible.
#pragma once

#include <ompl/base/samplers/UniformValidStateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <cstdint>
#include <memory>

namespace rimp::informative {

class SeededRealVectorSampler : public ompl::base::RealVectorStateSampler {
 public:
  SeededRealVectorSampler(const ompl::base::StateSpace* space, std::uint64_t seed)
      : ompl::base::RealVectorStateSampler(space) {
    rng_.setLocalSeed(static_cast<std::uint_fast32_t>(seed ^ (seed >> 32)));
  }
};

/// Uniform valid-state sampling (e.g. random test scenes) with a seeded underlying sampler.
class SeededUniformValidStateSampler : public ompl::base::UniformValidStateSampler {
 public:
  SeededUniformValidStateSampler(const ompl::base::SpaceInformation* si, std::uint64_t seed)
      : ompl::base::UniformValidStateSampler(si) {
    sampler_ = std::make_shared<SeededRealVectorSampler>(si->getStateSpace().get(), seed);
  }
};

}  // namespace rimp::informative

#include "rimp/sim/unicycle.hpp"

#include <cmath>

namespace rimp::sim {

geometry::Pose2 integrateUnicycle(const geometry::Pose2& start, double v, double omega, double dt) {
  const double half = 0.5 * omega * dt;
  // sinc(h) = sin(h) / h; below |h| = 1e-4 the series 1 - h^2/6 is exact to double precision.
  const double sinc = std::abs(half) < 1e-4 ? 1.0 - half * half / 6.0 : std::sin(half) / half;
  const double chord = v * dt * sinc;
  const double mid = start.psi + half;
  geometry::Pose2 end;
  end.position = start.position + chord * geometry::Vec2(std::cos(mid), std::sin(mid));
  end.psi = geometry::wrapAngle(start.psi + omega * dt);
  return end;
}

}  // namespace rimp::sim

// Exact unicycle integration: x' = v (cos psi, sin psi), psi' = omega, with (v, omega) held
// constant over the step (zero-order hold, the way a velocity command is applied).
#pragma once

#include "rimp/geometry/polygon.hpp"

namespace rimp::sim {

/// Pose after holding (v, omega) for dt from `start`. Exact: the robot moves along a circular arc
/// of radius v / omega (a straight segment when omega = 0). Written as the chord
/// v dt sinc(omega dt / 2) along the mid-step heading psi + omega dt / 2, which equals the
/// closed form x + (v / omega)(sin(psi + omega dt) - sin psi, cos psi - cos(psi + omega dt)) but
/// does not lose precision as omega -> 0. The heading is wrapped to (-pi, pi].
geometry::Pose2 integrateUnicycle(const geometry::Pose2& start, double v, double omega, double dt);

}  // namespace rimp::sim

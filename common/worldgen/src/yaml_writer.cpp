// The YAML text of a scenario (deploy/scenarios/README.md's schema). Coordinates with 3 decimals
// and covariances with 5: the generator checks the file as read back, not the doubles it drew.
#include "rimp/worldgen/generate.hpp"

#include <cstdio>
#include <sstream>

namespace rimp::worldgen {
namespace {

std::string num(double x, int decimals = 3) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  std::string s = buf;
  if (s == "-0.000" || s == "-0.00000") s.erase(0, 1);
  return s;
}

std::string point(const geometry::Vec2& p) { return "[" + num(p.x()) + ", " + num(p.y()) + "]"; }

std::string polygon(const geometry::Polygon& poly) {
  std::string s = "[";
  for (std::size_t i = 0; i < poly.size(); ++i) s += (i ? ", " : "") + point(poly[i]);
  return s + "]";
}

// A plain YAML string in double quotes (formulas, names, descriptions).
std::string quoted(const std::string& text) {
  std::string s = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') s += '\\';
    s += c;
  }
  return s + "\"";
}

}  // namespace

std::string toYaml(const scenario::ScenarioWithTruth& sc, const std::vector<std::string>& header) {
  const auto& k = sc.knowledge;
  std::ostringstream o;
  for (const auto& line : header) o << "# " << line << "\n";
  o << "name: " << quoted(k.name) << "\n";
  o << "description: " << quoted(k.description) << "\n\n";
  o << "robot:\n  radius: " << num(k.robot.radius) << "\n  v_max: " << num(k.robot.v_max)
    << "\n  omega_max: " << num(k.robot.omega_max) << "\n  initial_pose: [" << num(k.robot.initial_pose.position.x())
    << ", " << num(k.robot.initial_pose.position.y()) << ", " << num(k.robot.initial_pose.psi, 4) << "]\n\n";
  o << "sensor:\n  range: " << num(k.sensor.range) << "\n  fov: " << num(k.sensor.fov, 6) << "\n  rays: " << k.sensor.rays
    << "\n  noise_fraction: " << num(k.sensor.noise_fraction) << "\n  noise_floor: " << num(k.sensor.noise_floor)
    << "\n\n";
  o << "workspace:\n  boundary: " << polygon(k.workspace.outline.empty() ? k.workspace.boundary : k.workspace.outline)
    << "\n";
  bool any_known = false;
  for (const auto& p : k.workspace.known) {
    if (p.notch) continue;
    if (!any_known) o << "  known:\n";
    any_known = true;
    o << "    - {name: " << p.name << ", vertices: " << polygon(p.vertices) << "}\n";
  }
  o << "\nregions:\n";
  for (const auto& r : k.regions) o << "  - {name: " << r.name << ", polygon: " << polygon(r.polygon) << "}\n";
  o << "\nobjects:\n";
  for (const auto& ob : k.objects) {
    const auto& c = ob.covariance;
    const double off = 0.5 * (c(0, 1) + c(1, 0));  // written once, so the file is symmetric
    o << "  - id: " << ob.id << "\n    radius: " << num(ob.radius) << "\n    prior:\n      mean: " << point(ob.mean)
      << "\n      covariance: [[" << num(c(0, 0), 5) << ", " << num(off, 5) << "], [" << num(off, 5) << ", "
      << num(c(1, 1), 5) << "]]\n";
  }
  o << "\ntask: " << quoted(k.task) << "\n\n";
  o << "thresholds: {eps: " << k.thresholds.eps << ", eps_sigma: " << k.thresholds.eps_sigma
    << ", eps_mu: " << num(k.thresholds.eps_mu) << "}\n\n";
  o << "sim:\n  dt: " << num(k.sim.dt) << "\n  time_limit: " << num(k.sim.time_limit, 1)
    << "\n  seed: " << k.sim.seed << "\n\n";
  o << "truth:\n  objects:\n";
  for (const auto& [id, p] : sc.truth.object_positions) o << "    - {id: " << id << ", position: " << point(p) << "}\n";
  if (!sc.truth.unknown_obstacles.empty()) {
    o << "  unknown_obstacles:\n";
    for (const auto& u : sc.truth.unknown_obstacles) {
      if (u.is_disk) {
        o << "    - {name: " << u.name << ", disk: {center: " << point(u.disk.center) << ", radius: " << num(u.disk.radius)
          << "}}\n";
      } else {
        o << "    - {name: " << u.name << ", polygon: " << polygon(u.polygon) << "}\n";
      }
    }
  }
  if (!sc.truth.recognizable.empty()) {
    o << "  recognizable:\n";
    for (const auto& p : sc.truth.recognizable) o << "    - {name: " << p.name << ", vertices: " << polygon(p.vertices) << "}\n";
  }
  return o.str();
}

}  // namespace rimp::worldgen

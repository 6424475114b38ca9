#include "rimp/plan/plan_request.hpp"

#include "rimp/estimation/camera_model.hpp"
#include "rimp/estimation/spd.hpp"

#include <cmath>
#include <set>
#include <sstream>

namespace rimp::plan {

const char* toString(PlanOutcome outcome) {
  switch (outcome) {
    case PlanOutcome::found: return "found";
    case PlanOutcome::infeasible: return "infeasible";
    case PlanOutcome::invalid_request: return "invalid_request";
    case PlanOutcome::interrupted: return "interrupted";
  }
  return "unknown";
}

namespace {

bool finite(const Vec2& v) { return v.allFinite(); }

void checkPolygon(std::vector<std::string>& problems, const Polygon& polygon, const std::string& where) {
  if (polygon.size() < 3) {
    problems.push_back(where + " has " + std::to_string(polygon.size()) + " vertices, needs at least 3");
    return;
  }
  for (std::size_t k = 0; k < polygon.size(); ++k)
    if (!finite(polygon[k])) {
      problems.push_back(where + " vertex " + std::to_string(k) + " is not finite");
      return;
    }
  if (!geometry::isSimple(polygon))
    problems.push_back(where + " is degenerate or self-intersecting (not a simple polygon)");
}

}  // namespace

std::string validateRequest(const PlanRequest& request) {
  std::vector<std::string> problems;
  if (!finite(request.start.position) || !std::isfinite(request.start.psi))
    problems.push_back("start is not finite");
  if (!(std::isfinite(request.robot_radius) && request.robot_radius > 0.0))
    problems.push_back("robot_radius must be > 0");
  if (!(std::isfinite(request.eps) && request.eps > 0.0)) problems.push_back("eps must be > 0");

  std::set<int> ids;
  bool target_known = false;
  for (std::size_t k = 0; k < request.objects.size(); ++k) {
    const PriorObject& object = request.objects[k];
    const std::string where = "objects[" + std::to_string(k) + "] (id " + std::to_string(object.id) + ")";
    if (!ids.insert(object.id).second) problems.push_back(where + ": duplicate id");
    if (object.id == request.object_id) target_known = true;
    if (!finite(object.mean)) problems.push_back(where + ": mean is not finite");
    if (!(std::isfinite(object.radius) && object.radius >= 0.0))
      problems.push_back(where + ": radius must be >= 0");
    if (!estimation::isSymmetricPositiveDefinite(object.covariance))
      problems.push_back(where + ": covariance is not symmetric positive definite");
  }
  if (!target_known)
    problems.push_back("object_id " + std::to_string(request.object_id) + " is not among the " +
                       std::to_string(request.objects.size()) + " objects of the prior");
  if (request.joint_covariance) {
    const Eigen::MatrixXd& joint = *request.joint_covariance;
    const Eigen::Index n = static_cast<Eigen::Index>(2 * request.objects.size());
    if (joint.rows() != n || joint.cols() != n) {
      problems.push_back("joint_covariance is " + std::to_string(joint.rows()) + "x" +
                         std::to_string(joint.cols()) + ", expected " + std::to_string(n) + " square");
    } else if (!estimation::isSymmetricPositiveDefinite(joint)) {
      problems.push_back("joint_covariance is not symmetric positive definite (or not finite)");
    } else {
      for (Eigen::Index k = 0; k < n / 2; ++k) {
        const Eigen::Matrix2d block = joint.block(2 * k, 2 * k, 2, 2);
        if ((block - request.objects[k].covariance).cwiseAbs().maxCoeff() >
            1e-9 * std::max(1.0, block.cwiseAbs().maxCoeff()))
          problems.push_back("joint_covariance block " + std::to_string(k) +
                             " differs from objects[" + std::to_string(k) + "].covariance");
      }
    }
  }

  if (request.map.boundary.empty())
    problems.push_back("map.boundary is empty (the workspace bounds come from it)");
  else
    checkPolygon(problems, request.map.boundary, "map.boundary");
  for (std::size_t k = 0; k < request.map.polygons.size(); ++k)
    checkPolygon(problems, request.map.polygons[k], "map.polygons[" + std::to_string(k) + "]");
  for (std::size_t k = 0; k < request.map.disks.size(); ++k) {
    const Disk& disk = request.map.disks[k];
    if (!finite(disk.center) || !(std::isfinite(disk.radius) && disk.radius > 0.0))
      problems.push_back("map.disks[" + std::to_string(k) + "] needs a finite centre and radius > 0");
  }

  try {
    estimation::CameraModel::fromSensorSpec(request.sensor).validate();
  } catch (const std::invalid_argument& e) {
    problems.push_back(std::string("sensor: ") + e.what());
  }

  const scenario::PlannerParams& p = request.params;
  if (!(std::isfinite(p.step) && p.step > 0.0)) problems.push_back("params.step must be > 0");
  if (!(std::isfinite(p.min_step) && p.min_step > 0.0)) problems.push_back("params.min_step must be > 0");
  if (!(std::isfinite(p.feasible_mean_sigmas) && p.feasible_mean_sigmas > 0.0))
    problems.push_back("params.feasible_mean_sigmas must be > 0");
  if (!(p.p_v >= 0.0 && p.p_v < 1.0)) problems.push_back("params.p_v must be in [0, 1) (completeness needs < 1)");
  if (!(p.p_u >= 0.0 && p.p_u < 1.0)) problems.push_back("params.p_u must be in [0, 1) (completeness needs < 1)");
  if (p.group_cap < 0) problems.push_back("params.group_cap must be >= 0 (0 = no cap)");
  if (!(std::isfinite(p.time_budget) && p.time_budget > 0.0)) problems.push_back("params.time_budget must be > 0");
  if (p.max_iterations <= 0) problems.push_back("params.max_iterations must be > 0");

  if (request.map.boundary.size() >= 3 && std::isfinite(p.step) && p.step > 0.0) {
    const auto [lower, upper] = geometry::boundingBox(request.map.boundary);
    // The finest lattice the planner may build: step halved while not below min_step.
    double finest = p.step;
    if (std::isfinite(p.min_step) && p.min_step > 0.0)
      while (finest / 2.0 >= p.min_step - 1e-12) finest /= 2.0;
    const double cells = ((upper.x() - lower.x()) / finest + 1.0) * ((upper.y() - lower.y()) / finest + 1.0);
    if (!(cells <= 4e6))
      problems.push_back((finest < p.step ? "params.min_step " + std::to_string(p.min_step) + " (a lattice of step " +
                                                std::to_string(finest) + ")"
                                          : "params.step " + std::to_string(p.step)) +
                         " gives " + std::to_string(cells) + " lattice cells over the workspace (limit 4e6)");
  }

  std::ostringstream out;
  for (std::size_t k = 0; k < problems.size(); ++k) out << (k ? "; " : "") << problems[k];
  return out.str();
}

}  // namespace rimp::plan

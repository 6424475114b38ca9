// Shared fixtures for the informative planner's tests and benchmark: the nine reference problems
// of data/informative_reference.json (conventions reproduced exactly) and random small scenes.
#pragma once

#include "rimp/informative/plan_request.hpp"

#include <nlohmann/json.hpp>

#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace rimp::informative::testing {

inline geometry::Polygon rectangle(double x0, double y0, double x1, double y1) {
  return {Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)};
}

struct ReferenceProblem {
  std::string id;
  double optimal_cost{0.0};
  int optimal_moves{0};
  PlanRequest request;
};

inline nlohmann::json loadReferenceJson() {
  const std::string path = std::string(RIMP_INFORMATIVE_TEST_DATA) + "/informative_reference.json";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  return nlohmann::json::parse(in);
}

/// The request the reference conventions describe (object id 1, the only object).
inline PlanRequest referenceRequest(const nlohmann::json& json, const nlohmann::json& problem) {
  const auto& c = json.at("conventions");
  PlanRequest request;
  request.object_id = 1;
  request.start.position = Vec2(c.at("start")[0].get<double>(), c.at("start")[1].get<double>());
  PriorObject object;
  object.id = 1;
  object.radius = 0.15;
  object.mean = Vec2(problem.at("mean")[0].get<double>(), problem.at("mean")[1].get<double>());
  object.covariance << c.at("prior_covariance")[0][0].get<double>(), c.at("prior_covariance")[0][1].get<double>(),
      c.at("prior_covariance")[1][0].get<double>(), c.at("prior_covariance")[1][1].get<double>();
  request.objects.push_back(object);
  const auto& ws = c.at("workspace");
  request.map.boundary = rectangle(ws[0][0], ws[0][1], ws[1][0], ws[1][1]);
  if (problem.at("walls").get<bool>())
    for (const auto& wall : json.at("walls_B_C"))
      request.map.polygons.push_back(rectangle(wall[0], wall[1], wall[2], wall[3]));
  request.robot_radius = c.at("robot_radius");
  request.sensor.range = problem.at("range");
  request.sensor.noise_fraction = 0.05;
  request.sensor.noise_floor = 0.01;
  request.eps = 1e-3;
  request.params.step = c.at("lattice_step");
  request.params.check_segments = true;
  request.params.allow_stay = false;
  return request;
}

inline std::vector<ReferenceProblem> referenceProblems() {
  const nlohmann::json json = loadReferenceJson();
  std::vector<ReferenceProblem> problems;
  for (const auto& problem : json.at("cases"))
    problems.push_back({problem.at("id"), problem.at("J_opt"), problem.at("F"), referenceRequest(json, problem)});
  return problems;
}

}  // namespace rimp::informative::testing

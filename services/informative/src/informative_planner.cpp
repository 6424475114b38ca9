#include "rimp/informative/informative_planner.hpp"

#include <ompl/base/Goal.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/util/Console.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>

namespace rimp::informative {
namespace {

class SpdlogOutputHandler : public ompl::msg::OutputHandler {
 public:
  void log(const std::string& text, ompl::msg::LogLevel level, const char* filename, int line) override {
    switch (level) {
      case ompl::msg::LOG_DEV2:
      case ompl::msg::LOG_DEV1:
      case ompl::msg::LOG_DEBUG: spdlog::debug("[ompl] {} ({}:{})", text, filename, line); break;
      case ompl::msg::LOG_INFO: spdlog::info("[ompl] {}", text); break;
      case ompl::msg::LOG_WARN: spdlog::warn("[ompl] {} ({}:{})", text, filename, line); break;
      case ompl::msg::LOG_ERROR: spdlog::error("[ompl] {} ({}:{})", text, filename, line); break;
      case ompl::msg::LOG_NONE: break;
    }
  }
};

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

void installOmplSpdlogHandler() {
  static SpdlogOutputHandler handler;
  static std::once_flag once;
  std::call_once(once, [] {
    ompl::msg::useOutputHandler(&handler);
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  });
}

InformativePlanner::InformativePlanner() { installOmplSpdlogHandler(); }

std::shared_ptr<CollisionMap> InformativePlanner::collisionMapFor(const PlanningMap& map) {
  if (!map_ || !map_->extend(map)) map_ = std::make_shared<CollisionMap>(map);
  return map_;
}

bool InformativePlanner::updateMap(const PlanningMap& map, bool precompute) {
  // A map that plan() would refuse is not kept: the next request brings (and names) it.
  const auto finite = [](const Polygon& polygon) {
    return std::all_of(polygon.begin(), polygon.end(), [](const Vec2& v) { return v.allFinite(); });
  };
  if (map.boundary.size() < 3 || !finite(map.boundary)) return false;
  for (const Polygon& polygon : map.polygons)
    if (polygon.size() < 3 || !finite(polygon)) return false;
  for (const Disk& disk : map.disks)
    if (!disk.center.allFinite() || !(disk.radius > 0.0) || !std::isfinite(disk.radius)) return false;
  const auto kept = collisionMapFor(map);
  if (precompute) kept->precompute();
  return true;
}

PlanResult InformativePlanner::plan(const PlanRequest& request, const std::atomic<bool>* external_stop) {
  const auto start = std::chrono::steady_clock::now();
  stop_.store(false);
  tree_.reset();
  PlanResult result;
  setup_seconds_ = search_seconds_ = 0.0;
  const auto finish = [&](PlanResult& r) -> PlanResult& {
    r.stats.elapsed = secondsSince(start);
    if (setup_seconds_ == 0.0) setup_seconds_ = r.stats.elapsed;
    return r;
  };

  if (std::string problems = validateRequest(request); !problems.empty()) {
    result.outcome = PlanOutcome::invalid_request;
    result.reason = problems;
    return finish(result);
  }
  std::shared_ptr<PlanningContext> context;
  try {
    context = std::make_shared<PlanningContext>(request, collisionMapFor(request.map));
  } catch (const std::invalid_argument& e) {
    result.outcome = PlanOutcome::invalid_request;
    result.reason = e.what();
    return finish(result);
  }
  result.stats.lattice_step = context->lattice().step();
  const ompl::base::SpaceInformationPtr& si = context->spaceInformation();
  auto pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
  ompl::base::ScopedState<> start_state(si);
  fromVec2(request.start.position, start_state.get());
  pdef->addStartState(start_state);
  pdef->setGoal(std::make_shared<InformationGoal>(si));

  tree_ = std::make_shared<InformationTree>(si, context);
  tree_->setProblemDefinition(pdef);
  tree_->setup();

  const auto stopped = [&] { return stop_.load() || (external_stop && external_stop->load()); };
  const ompl::base::PlannerTerminationCondition ptc = ompl::base::plannerOrTerminationCondition(
      ompl::base::timedPlannerTerminationCondition(request.params.time_budget),
      ompl::base::PlannerTerminationCondition(stopped));
  setup_seconds_ = secondsSince(start);
  const auto search_start = std::chrono::steady_clock::now();
  const ompl::base::PlannerStatus status = tree_->solve(ptc);
  search_seconds_ = secondsSince(search_start);
  const bool interrupted = stopped();

  PlanStats& stats = result.stats;
  stats.iterations = tree_->iterations();
  stats.nodes = static_cast<long>(tree_->nodes().size());
  stats.groups = static_cast<long>(tree_->groups().size());
  stats.solutions = tree_->solutionCount();
  stats.tree_exhausted = tree_->exhausted();
  const double offset = std::chrono::duration<double>(tree_->solveStartTime() - start).count();
  if (tree_->firstSolutionTime() >= 0.0) {
    stats.time_to_first_solution = offset + tree_->firstSolutionTime();
    stats.first_solution_cost = tree_->firstSolutionCost();
  }

  if (tree_->hasSolution()) {
    stats.cost = tree_->bestCost();
    for (int id : tree_->bestPath()) {
      const InformationTree::Node& node = tree_->nodes()[id];
      const int cell = tree_->groups()[node.group].cell;
      PlannedWaypoint waypoint;
      waypoint.position = node.parent < 0 ? request.start.position : context->lattice().position(cell);
      waypoint.heading = context->measurementPose(cell).psi;
      waypoint.mu_offline = context->priorMean();
      waypoint.sigma_offline = node.sigma;
      waypoint.det_sigma_offline = node.det;
      waypoint.cost = node.cost;
      result.waypoints.push_back(waypoint);
    }
    const std::optional<Vec2> grasp = context->graspPoint(result.waypoints.back().position);
    if (!grasp) {
      result.outcome = PlanOutcome::infeasible;
      result.reason = "no collision-free grasp point around mu_i";
      result.waypoints.clear();
      return finish(result);
    }
    PlannedWaypoint last = result.waypoints.back();
    last.position = *grasp;
    const Vec2 delta = context->targetMean() - *grasp;
    last.heading = std::atan2(delta.y(), delta.x());
    last.is_grasp_point = true;
    result.waypoints.push_back(last);
    result.grasp_point = *grasp;
    result.outcome = interrupted ? PlanOutcome::interrupted : PlanOutcome::found;
    if (interrupted) result.reason = "interrupted by a newer request; best path so far returned";
    return finish(result);
  }
  if (interrupted) {
    result.outcome = PlanOutcome::interrupted;
    result.reason = "interrupted by a newer request after " + std::to_string(stats.iterations) +
                    " iterations, before any solution";
  } else {
    result.outcome = PlanOutcome::infeasible;
    result.reason = tree_->failureReason();
    (void)status;
  }
  return finish(result);
}

}  // namespace rimp::informative

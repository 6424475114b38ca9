// RIG-tree (the peer baseline): solutions on the reference problems and on hard correlated
// scenes, checked independently (dense Riccati map over the full joint, FCL-only collision map).
#include "rimp/informative/information_tree.hpp"
#include "rimp/informative/rig_tree.hpp"

#include "hard_problems.hpp"
#include "reference_problems.hpp"

#include <gtest/gtest.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/geometric/PathGeometric.h>

namespace rimp::informative {
namespace {

struct RigRun {
  ompl::base::PlannerStatus status;
  std::vector<Vec2> path;
  double cost{0.0};
  std::string reason;
};

// Bounded by iterations (request.params.max_iterations), not time: the same answer on a loaded
// machine. `seconds` only guards against a hang.
RigRun runRig(const PlanRequest& request, double seconds, std::uint64_t seed = 1) {
  auto context = std::make_shared<PlanningContext>(request);
  const auto& si = context->spaceInformation();
  auto pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
  ompl::base::ScopedState<> start(si);
  fromVec2(request.start.position, start.get());
  pdef->addStartState(start);
  pdef->setGoal(std::make_shared<InformationGoal>(si));
  RigTree rig(si, context);
  rig.setProblemDefinition(pdef);
  rig.setSeed(seed);
  rig.setup();
  RigRun run;
  run.status = rig.solve(seconds);
  run.reason = rig.failureReason();
  if (rig.hasSolution()) {
    run.cost = rig.bestCost();
    const auto* path = pdef->getSolutionPath()->as<ompl::geometric::PathGeometric>();
    for (std::size_t k = 0; k < path->getStateCount(); ++k) run.path.push_back(toVec2(path->getState(k)));
  }
  return run;
}

// J and the final det Sigma_i of a path, recomputed with the dense Riccati map over the full
// joint prior (the reference implementation) and measuring facing mu_i at every waypoint.
std::pair<double, double> recompute(const PlanRequest& request, const std::vector<Vec2>& path) {
  std::vector<Vec2> means;
  int target = 0;
  for (std::size_t k = 0; k < request.objects.size(); ++k) {
    means.push_back(request.objects[k].mean);
    if (request.objects[k].id == request.object_id) target = static_cast<int>(k);
  }
  const estimation::RiccatiMap riccati(estimation::CameraModel::fromSensorSpec(request.sensor),
                                       {request.map.boundary, request.map.polygons, request.map.disks}, means);
  const int n = static_cast<int>(means.size());
  Eigen::MatrixXd sigma = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  if (request.joint_covariance) {
    sigma = *request.joint_covariance;
  } else {
    for (int k = 0; k < n; ++k) sigma.block<2, 2>(2 * k, 2 * k) = request.objects[k].covariance;
  }
  double cost = 0.0;
  double det = 0.0;
  for (const Vec2& w : path) {
    const Vec2 delta = means[target] - w;
    sigma = riccati.apply({w, std::atan2(delta.y(), delta.x())}, sigma);
    det = sigma.block<2, 2>(2 * target, 2 * target).determinant();
    cost += det;
  }
  return {cost, det};
}

void expectValidSolution(const PlanRequest& request, const RigRun& run) {
  ASSERT_EQ(run.status, ompl::base::PlannerStatus::EXACT_SOLUTION) << run.reason;
  ASSERT_GE(run.path.size(), 1u);
  EXPECT_EQ(run.path.front(), request.start.position);
  const CollisionMap exact(request.map, false);
  for (std::size_t k = 1; k < run.path.size(); ++k) {
    EXPECT_TRUE(exact.isSweptDiskFree(run.path[k - 1], run.path[k], request.robot_radius)) << "segment " << k;
    EXPECT_LE((run.path[k] - run.path[k - 1]).norm(), request.params.step + 1e-9);
  }
  const auto [cost, det] = recompute(request, run.path);
  EXPECT_NEAR(cost, run.cost, 1e-9 * std::max(1.0, cost));
  EXPECT_LE(det, request.eps);
}

TEST(RigTree, FindsValidSolutionsOnEveryReferenceProblem) {
  for (const auto& problem : testing::referenceProblems()) {
    SCOPED_TRACE(problem.id);
    PlanRequest request = problem.request;
    request.params.max_iterations = 1500;
    const RigRun run = runRig(request, 120.0);
    expectValidSolution(problem.request, run);
    // A peer, not a toy: within 2x of the lattice optimum (it is not bound to the lattice, so it
    // may also come in below it; its short steps, each a measurement that adds det Sigma_i to J,
    // are what keeps it above).
    EXPECT_LE(run.cost, 2.0 * problem.optimal_cost);
  }
}

TEST(RigTree, SolvesHardCorrelatedScenesWithTheJointComponent) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(seed);
    // Smaller than the benchmark's scenes (which RIG-tree often cannot solve in seconds).
    testing::HardSceneSpec spec;
    spec.objects = 8;
    spec.size = 8.0;
    spec.walls = 4;
    spec.disks = 8;
    spec.eps = 1e-5;
    PlanRequest request = testing::hardScene(spec, seed);
    request.params.first_solution = true;
    request.params.max_iterations = 20000;
    ASSERT_GT(PlanningContext(request).component().size(), 1u);
    expectValidSolution(request, runRig(request, 120.0, seed));
  }
}

TEST(RigTree, SameSeedSamePlan) {
  const PlanRequest request = testing::referenceProblems()[1].request;
  PlanRequest bounded = request;
  bounded.params.max_iterations = 1500;
  const RigRun a = runRig(bounded, 30.0, 5);
  const RigRun b = runRig(bounded, 30.0, 5);
  ASSERT_EQ(a.status, ompl::base::PlannerStatus::EXACT_SOLUTION);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.path, b.path);
}

TEST(RigTree, ParametersAreDeclaredByNameAndRefuseBadValues) {
  const PlanRequest request = testing::referenceProblems()[1].request;
  auto context = std::make_shared<PlanningContext>(request);
  RigTree rig(context->spaceInformation(), context);
  for (const char* name : {"step", "near_radius", "prune_radius", "budget", "max_iterations", "first_solution", "seed"})
    EXPECT_TRUE(rig.params().hasParam(name)) << name;
  EXPECT_TRUE(rig.params().setParam("near_radius", "1.5"));
  EXPECT_DOUBLE_EQ(rig.getNearRadius(), 1.5);
  EXPECT_FALSE(rig.params().setParam("step", "-1"));
  EXPECT_DOUBLE_EQ(rig.getStep(), request.params.step);
  EXPECT_EQ(rig.getPlannerProgressProperties().count("best cost REAL"), 1u);
}

TEST(RigTree, TravelBudgetShorterThanTheWayToTheTargetFindsNothing) {
  const PlanRequest request = testing::referenceProblems()[1].request;
  auto context = std::make_shared<PlanningContext>(request);
  const auto& si = context->spaceInformation();
  auto pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
  ompl::base::ScopedState<> start(si);
  fromVec2(request.start.position, start.get());
  pdef->addStartState(start);
  pdef->setGoal(std::make_shared<InformationGoal>(si));
  RigTree rig(si, context);
  rig.setProblemDefinition(pdef);
  rig.setBudget(1.0);  // 1 m of travel cannot reach the sensing region
  rig.setMaxIterations(800);
  rig.setup();
  EXPECT_EQ(rig.solve(120.0), ompl::base::PlannerStatus::TIMEOUT);
  EXPECT_FALSE(rig.hasSolution());
  for (const RigTree::Node& node : rig.nodes()) EXPECT_LE(node.travel, 1.0 + request.params.step);
  // The same planner without the budget solves it.
  rig.setBudget(0.0);
  rig.setMaxIterations(1500);
  EXPECT_EQ(rig.solve(120.0), ompl::base::PlannerStatus::EXACT_SOLUTION);
}

}  // namespace
}  // namespace rimp::informative

#include "rimp/informative/exact_oracle.hpp"
#include "rimp/informative/informative_planner.hpp"
#include "rimp/informative/sampling.hpp"

#include "reference_problems.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/base/samplers/UniformValidStateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <cmath>
#include <sstream>
#include <thread>

namespace rimp::informative {
namespace {

using testing::rectangle;
using testing::ReferenceProblem;

class ReferenceProblemTest : public ::testing::TestWithParam<int> {
 protected:
  static const std::vector<ReferenceProblem>& problems() {
    static const std::vector<ReferenceProblem> all = testing::referenceProblems();
    return all;
  }
  const ReferenceProblem& problem() const { return problems()[GetParam()]; }
};

std::string problemName(const ::testing::TestParamInfo<int>& info) {
  std::string id = testing::referenceProblems()[info.param].id;
  for (char& c : id)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return id;
}

TEST_P(ReferenceProblemTest, ExactOracleReproducesTheReferenceOptimum) {
  const PlanningContext context(problem().request);
  const OracleResult oracle = solveExactly(context);
  ASSERT_TRUE(oracle.feasible && oracle.complete);
  EXPECT_NEAR(oracle.cost, problem().optimal_cost, 1e-4);
  EXPECT_EQ(oracle.moves, problem().optimal_moves);
}

TEST_P(ReferenceProblemTest, TwentySeedsAllFindASolutionWithinFivePercentOfTheOptimum) {
  InformativePlanner planner;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    PlanRequest request = problem().request;
    request.params.seed = seed;
    const PlanResult result = planner.plan(request);
    ASSERT_EQ(result.outcome, PlanOutcome::found) << "seed " << seed << ": " << result.reason;
    EXPECT_LE(result.stats.cost, 1.05 * problem().optimal_cost) << "seed " << seed;
    // The reference optimum is given to 4 decimals.
    EXPECT_GE(result.stats.cost, problem().optimal_cost - 1e-4) << "seed " << seed << " beat the optimum";
    EXPECT_LE(result.waypoints[result.waypoints.size() - 2].det_sigma_offline, request.eps);
  }
}

TEST_P(ReferenceProblemTest, SameSeedGivesIdenticalWaypoints) {
  PlanRequest request = problem().request;
  request.params.seed = 42;
  request.params.time_budget = 30.0;  // stop by iterations only, so both runs do the same work
  request.params.max_iterations = 300;
  request.params.p_v = 0.5;
  InformativePlanner a;
  InformativePlanner b;
  const PlanResult first = a.plan(request);
  const PlanResult second = b.plan(request);
  ASSERT_EQ(first.outcome, PlanOutcome::found) << first.reason;
  ASSERT_EQ(first.waypoints.size(), second.waypoints.size());
  for (std::size_t k = 0; k < first.waypoints.size(); ++k) {
    EXPECT_EQ(first.waypoints[k].position, second.waypoints[k].position) << "waypoint " << k;
    EXPECT_EQ(first.waypoints[k].det_sigma_offline, second.waypoints[k].det_sigma_offline);
  }
  EXPECT_EQ(first.stats.nodes, second.stats.nodes);
}

TEST_P(ReferenceProblemTest, UnbiasedVariantStillSucceeds) {
  InformativePlanner planner;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    PlanRequest request = problem().request;
    request.params.p_v = 0.05;
    request.params.p_u = 0.05;
    request.params.seed = seed;
    request.params.time_budget = 2.0;
    request.params.max_iterations = 200000;
    const PlanResult result = planner.plan(request);
    EXPECT_EQ(result.outcome, PlanOutcome::found) << "seed " << seed << ": " << result.reason;
  }
}

TEST_P(ReferenceProblemTest, WaypointsAreFreeAndTheGraspPointIsOnTheCircleAroundTheMean) {
  InformativePlanner planner;
  const PlanRequest& request = problem().request;
  const PlanResult result = planner.plan(request);
  ASSERT_EQ(result.outcome, PlanOutcome::found) << result.reason;
  const CollisionMap map(request.map);
  const PriorObject& object = request.objects.front();
  for (std::size_t k = 0; k < result.waypoints.size(); ++k) {
    EXPECT_TRUE(map.isDiskFree(result.waypoints[k].position, request.robot_radius)) << "waypoint " << k;
    if (k > 0 && !result.waypoints[k].is_grasp_point) {
      EXPECT_TRUE(map.isSweptDiskFree(result.waypoints[k - 1].position, result.waypoints[k].position,
                                      request.robot_radius))
          << "segment " << k;
    }
  }
  const PlannedWaypoint& last = result.waypoints.back();
  EXPECT_TRUE(last.is_grasp_point);
  EXPECT_EQ(last.position, result.grasp_point);
  EXPECT_NEAR((last.position - object.mean).norm(), request.robot_radius + object.radius, 1e-9);
  EXPECT_EQ(result.waypoints.front().position, request.start.position);
}

TEST_P(ReferenceProblemTest, OfflineStatisticsFollowTheRiccatiMapAndTheCostIsTheirSum) {
  InformativePlanner planner;
  const PlanRequest& request = problem().request;
  const PlanResult result = planner.plan(request);
  ASSERT_EQ(result.outcome, PlanOutcome::found) << result.reason;
  const PlanningContext context(request);
  Eigen::Matrix2d sigma = context.rootCovariance();
  double cost = 0.0;
  for (std::size_t k = 0; k + 1 < result.waypoints.size(); ++k) {
    const PlannedWaypoint& w = result.waypoints[k];
    if (k > 0) sigma = context.stepBlock(context.lattice().nearestIndex(w.position), sigma);
    EXPECT_LT((w.sigma_offline - sigma).cwiseAbs().maxCoeff(), 1e-15) << "waypoint " << k;
    EXPECT_DOUBLE_EQ(w.det_sigma_offline, w.sigma_offline.determinant());
    EXPECT_EQ(w.mu_offline, request.objects.front().mean);  // Remark 3
    if (k > 0) {
      EXPECT_LE(w.det_sigma_offline, result.waypoints[k - 1].det_sigma_offline);
    }
    cost += w.det_sigma_offline;
    EXPECT_NEAR(w.cost, cost, 1e-12);
  }
  EXPECT_NEAR(result.stats.cost, cost, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Reference, ReferenceProblemTest, ::testing::Range(0, 9), problemName);

// ---- random small scenes ------------------------------------------------------------------

// A random 5 m x 5 m scene with up to three rectangles; start and target mean drawn with OMPL's
// valid state sampler (free for the robot's disk), seeded per scene.
PlanRequest randomScene(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  PlanRequest request;
  request.map.boundary = rectangle(0, 0, 5, 5);
  const int walls = static_cast<int>(seed % 4);
  for (int k = 0; k < walls; ++k) {
    const double x = 0.5 + 3.5 * unit(rng);
    const double y = 0.5 + 3.5 * unit(rng);
    const bool vertical = unit(rng) < 0.5;
    const double length = 1.0 + 2.0 * unit(rng);
    request.map.polygons.push_back(vertical ? rectangle(x, y, x + 0.3, std::min(5.0, y + length))
                                            : rectangle(x, y, std::min(5.0, x + length), y + 0.3));
  }
  request.robot_radius = 0.2;

  auto space = std::make_shared<ompl::base::RealVectorStateSpace>(2);
  space->setBounds(0.0, 5.0);
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  auto map = std::make_shared<CollisionMap>(request.map);
  si->setStateValidityChecker(std::make_shared<DiskValidityChecker>(si, map, request.robot_radius));
  si->setup();
  SeededUniformValidStateSampler sampler(si.get(), seed);
  sampler.setNrAttempts(1000);
  ompl::base::ScopedState<> state(si);
  const auto draw = [&]() {
    if (!sampler.sample(state.get())) throw std::runtime_error("no valid state in the random scene");
    return toVec2(state.get());
  };
  request.start.position = draw();
  PriorObject object;
  object.id = 3;
  object.radius = 0.1;
  object.mean = draw();
  object.covariance << 1.0 + unit(rng), 0.3, 0.3, 0.5 + unit(rng);
  request.objects.push_back(object);
  request.object_id = 3;
  request.sensor.range = 1.0 + 2.0 * unit(rng);
  request.params.step = 0.5;
  request.params.seed = seed;
  request.params.time_budget = 5.0;
  request.params.max_iterations = 200000;
  return request;
}

TEST(InformationTree, AgreesWithTheExactOracleOnRandomSmallMaps) {
  InformativePlanner planner;
  int compared = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const PlanRequest request = randomScene(seed);
    const PlanningContext context(request);
    const OracleResult oracle = solveExactly(context);
    ASSERT_TRUE(oracle.complete) << "seed " << seed;
    const PlanResult result = planner.plan(request);
    if (!oracle.feasible) {
      EXPECT_EQ(result.outcome, PlanOutcome::infeasible) << "seed " << seed;
      continue;
    }
    ASSERT_EQ(result.outcome, PlanOutcome::found) << "seed " << seed << ": " << result.reason;
    ASSERT_TRUE(result.stats.tree_exhausted) << "seed " << seed;
    EXPECT_NEAR(result.stats.cost, oracle.cost, 1e-9 * oracle.cost) << "seed " << seed;
    EXPECT_EQ(static_cast<int>(result.waypoints.size()) - 2, oracle.moves) << "seed " << seed;
    ++compared;
  }
  EXPECT_GE(compared, 25);
}

TEST(InformationTree, CorrelatedPriorUsesTheJointComponentAndMatchesTheOracle) {
  // Object 2 is correlated with the target 1 and sits next to the start: measuring it informs
  // the target, so the component path must beat ignoring the correlation.
  PlanRequest request = testing::referenceProblems()[1].request;  // B-3
  PriorObject other;
  other.id = 2;
  other.radius = 0.1;
  other.mean = Vec2(2.0, 2.0);
  other.covariance = Eigen::Matrix2d::Identity();
  request.objects.push_back(other);
  Eigen::MatrixXd joint = Eigen::MatrixXd::Identity(4, 4);
  joint.block<2, 2>(0, 2) = 0.95 * Eigen::Matrix2d::Identity();
  joint.block<2, 2>(2, 0) = 0.95 * Eigen::Matrix2d::Identity();
  request.joint_covariance = joint;
  const PlanningContext context(request);
  ASSERT_EQ(context.component().size(), 2u);
  const OracleResult oracle = solveExactly(context);
  ASSERT_TRUE(oracle.feasible && oracle.complete);
  InformativePlanner planner;
  const PlanResult result = planner.plan(request);
  ASSERT_EQ(result.outcome, PlanOutcome::found) << result.reason;
  EXPECT_GE(result.stats.cost, oracle.cost - 1e-9);
  EXPECT_LE(result.stats.cost, 1.05 * oracle.cost);
  EXPECT_LT(result.waypoints.front().det_sigma_offline, 0.2);  // object 2 seen from the start
}

TEST(InformationTree, FullyCorrelatedPriorOfSixtyObjectsStaysWithinItsBudget) {
  PlanRequest request = testing::referenceProblems()[1].request;  // B-3
  const int n = 60;
  for (int k = 1; k < n; ++k) {
    PriorObject object;
    object.id = 1 + k;
    object.radius = 0.1;
    object.mean = Vec2(0.5 + 0.15 * k, 9.5 - 0.1 * k);
    request.objects.push_back(object);
  }
  // Equicorrelated 0.2 between every pair of objects, per axis: SPD, one component of 60.
  Eigen::MatrixXd joint = Eigen::MatrixXd::Identity(2 * n, 2 * n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      if (a != b) joint.block(2 * a, 2 * b, 2, 2) = 0.2 * Eigen::Matrix2d::Identity();
  request.joint_covariance = joint;
  request.params.time_budget = 0.3;
  const PlanResult result = InformativePlanner().plan(request);
  EXPECT_TRUE(result.outcome == PlanOutcome::found || result.outcome == PlanOutcome::infeasible) << result.reason;
  EXPECT_LT(result.stats.elapsed, 3.0);
  RecordProperty("outcome", toString(result.outcome));
  RecordProperty("cost", std::to_string(result.stats.cost));
  RecordProperty("nodes", std::to_string(result.stats.nodes));
  if (result.outcome == PlanOutcome::found) {
    EXPECT_LE(result.waypoints[result.waypoints.size() - 2].det_sigma_offline, request.eps);
  } else {
    EXPECT_NE(result.reason.find("not proven infeasible"), std::string::npos) << result.reason;
  }
}

TEST(InformationTree, UncorrelatedObjectsDoNotChangeThePlan) {
  PlanRequest one = testing::referenceProblems()[2].request;  // C-3
  PlanRequest many = one;
  for (int k = 0; k < 99; ++k) {
    PriorObject object;
    object.id = 100 + k;
    object.radius = 0.1;
    object.mean = Vec2(0.5 + 0.09 * k, 9.5 - 0.05 * k);
    object.covariance = (1.0 + 0.01 * k) * Eigen::Matrix2d::Identity();
    many.objects.push_back(object);
  }
  InformativePlanner planner;
  const PlanResult a = planner.plan(one);
  const PlanResult b = planner.plan(many);
  ASSERT_EQ(a.outcome, PlanOutcome::found);
  ASSERT_EQ(b.outcome, PlanOutcome::found);
  ASSERT_EQ(a.waypoints.size(), b.waypoints.size());
  for (std::size_t k = 0; k < a.waypoints.size(); ++k) EXPECT_EQ(a.waypoints[k].position, b.waypoints[k].position);
}

// ---- infeasible, invalid, interrupted ------------------------------------------------------

// A closed box of 0.2 m walls around the mean (8.5, 8.5) of A-3, with the given inner half-width.
PlanRequest walledIn(double half_width) {
  PlanRequest request = testing::referenceProblems()[0].request;
  const double lo = 8.5 - half_width;
  const double hi = 8.5 + half_width;
  request.map.polygons = {rectangle(lo - 0.2, lo - 0.2, hi + 0.2, lo), rectangle(lo - 0.2, hi, hi + 0.2, hi + 0.2),
                          rectangle(lo - 0.2, lo, lo, hi), rectangle(hi, lo, hi + 0.2, hi)};
  request.objects[0].radius = 0.1;
  return request;
}

TEST(InformativePlanner, WalledInObjectIsReportedInfeasibleByTheFailFastCheck) {
  InformativePlanner planner;
  // A tight box: no free cell sees the object.
  const PlanResult tight = planner.plan(walledIn(0.15));
  EXPECT_EQ(tight.outcome, PlanOutcome::infeasible);
  EXPECT_NE(tight.reason.find("sensing region of object 1 is empty"), std::string::npos) << tight.reason;
  EXPECT_EQ(tight.stats.iterations, 0);
  EXPECT_TRUE(tight.waypoints.empty());
  // A roomy box: cells inside see it, but none is reachable.
  const PlanResult roomy = planner.plan(walledIn(0.8));
  EXPECT_EQ(roomy.outcome, PlanOutcome::infeasible);
  EXPECT_NE(roomy.reason.find("is not reachable from the start"), std::string::npos) << roomy.reason;
  EXPECT_EQ(roomy.stats.iterations, 0);
}

TEST(InformativePlanner, RobotWalledAwayFromTheSensingRegionIsInfeasibleWithoutSearching) {
  PlanRequest request = testing::referenceProblems()[0].request;  // start (1, 1)
  request.map.polygons = {rectangle(0.0, 2.0, 2.2, 2.2), rectangle(2.0, 0.0, 2.2, 2.0)};
  InformativePlanner planner;
  const PlanResult result = planner.plan(request);
  EXPECT_EQ(result.outcome, PlanOutcome::infeasible);
  EXPECT_NE(result.reason.find("not reachable"), std::string::npos) << result.reason;
  EXPECT_EQ(result.stats.iterations, 0);
}

// A wall across the map with one doorway 0.8 m wide (0.3 m of room for the disk's centre) that
// no row of the lattice of step 0.5 through the start crosses: the object behind it is seen
// only from the far room. The step is halved until the doorway is found (PlannerParams::min_step).
PlanRequest behindNarrowDoorway(double door_y) {
  PlanRequest request = testing::referenceProblems()[0].request;  // 10 x 10 m, start (1, 1)
  request.map.polygons = {rectangle(4.9, 0.0, 5.1, door_y), rectangle(4.9, door_y + 0.8, 5.1, 10.0)};
  request.objects[0].mean = Vec2(8.5, 8.5);
  request.objects[0].radius = 0.2;
  return request;
}

TEST(InformativePlanner, ADoorwayBetweenTheLatticeRowsIsFoundOnAFinerLattice) {
  InformativePlanner planner;
  // Rows of the step-0.5 lattice lie at y = 1 + 0.5 k; the centre's room in the doorway is
  // (door_y + 0.25, door_y + 0.55): 6.05..6.35, 6.55..6.85, 2.55..2.85 hold no row.
  for (double door_y : {5.8, 6.3, 2.3}) {
    PlanRequest coarse = behindNarrowDoorway(door_y);
    coarse.params.min_step = coarse.params.step;  // no refinement: the old lattice alone
    const PlanResult without = planner.plan(coarse);
    EXPECT_EQ(without.outcome, PlanOutcome::infeasible) << "door at " << door_y;
    EXPECT_NE(without.reason.find("not reachable"), std::string::npos) << without.reason;

    const PlanRequest request = behindNarrowDoorway(door_y);
    const PlanResult result = planner.plan(request);
    ASSERT_EQ(result.outcome, PlanOutcome::found) << "door at " << door_y << ": " << result.reason;
    EXPECT_LT(result.stats.lattice_step, request.params.step);
    EXPECT_GE(result.stats.lattice_step, request.params.min_step);
    // Every waypoint and every move between two is free for the disk, and the path passes the wall.
    const CollisionMap map(request.map);
    for (std::size_t k = 0; k + 1 < result.waypoints.size(); ++k) {
      EXPECT_TRUE(map.isDiskFree(result.waypoints[k].position, request.robot_radius));
      if (k + 2 < result.waypoints.size()) {
        EXPECT_TRUE(map.isSweptDiskFree(result.waypoints[k].position, result.waypoints[k + 1].position,
                                        request.robot_radius));
      }
    }
    EXPECT_GT(result.waypoints[result.waypoints.size() - 2].position.x(), 5.1);
    EXPECT_LE(result.waypoints[result.waypoints.size() - 2].det_sigma_offline, request.eps);
  }
}

TEST(InformativePlanner, AMapTheStepServesIsNotRefined) {
  InformativePlanner planner;
  PlanRequest wide = behindNarrowDoorway(0.0);
  wide.map.polygons = {rectangle(4.9, 0.0, 5.1, 4.0), rectangle(4.9, 6.0, 5.1, 10.0)};  // a 2 m doorway
  const PlanResult result = planner.plan(wide);
  ASSERT_EQ(result.outcome, PlanOutcome::found) << result.reason;
  EXPECT_DOUBLE_EQ(result.stats.lattice_step, wide.params.step);
}

// A prior mean inside a wall (a prior drawn across it): no line of sight ends there, so the
// sensing region was empty. The planner looks at the most probable point where the object fits
// instead; mu_offline stays the prior mean.
TEST(InformativePlanner, APriorMeanInsideAWallIsLookedAtWhereTheObjectFits) {
  PlanRequest request = testing::referenceProblems()[0].request;  // start (1, 1)
  request.map.polygons = {rectangle(4.9, 0.0, 5.1, 8.0)};          // open to the north
  request.objects[0].mean = Vec2(5.05, 3.0);
  request.objects[0].radius = 0.2;
  // Elongated across the wall, tilted; the object fits from x = 5.3 east and x = 4.7 west.
  request.objects[0].covariance << 0.2, 0.02, 0.02, 0.05;
  InformativePlanner planner;
  PlanRequest paper = request;
  paper.params.feasible_mean_sigmas = 0.01;  // too close to leave the wall: the old behaviour
  const PlanResult old = planner.plan(paper);
  EXPECT_EQ(old.outcome, PlanOutcome::infeasible);
  EXPECT_NE(old.reason.find("sensing region of object 1 is empty"), std::string::npos) << old.reason;

  const PlanResult result = planner.plan(request);
  ASSERT_EQ(result.outcome, PlanOutcome::found) << result.reason;
  for (const auto& w : result.waypoints) EXPECT_EQ(w.mu_offline, request.objects[0].mean);
  const CollisionMap map(request.map);
  EXPECT_TRUE(map.isDiskFree(result.grasp_point, request.robot_radius));
  EXPECT_LE(result.waypoints[result.waypoints.size() - 2].det_sigma_offline, request.eps);
  // The point looked at fits the object and lies within the search limit of the mean.
  const PlanningContext context(request);
  const Vec2 looked = context.targetMean();
  EXPECT_TRUE(map.isDiskFree(looked, request.objects[0].radius)) << looked.transpose();
  const Vec2 d = looked - request.objects[0].mean;
  EXPECT_LE(std::sqrt(d.dot(request.objects[0].covariance.inverse() * d)), request.params.feasible_mean_sigmas + 1e-9);
  EXPECT_NEAR((result.grasp_point - looked).norm(), request.robot_radius + request.objects[0].radius, 1e-9);
  // East of the wall: 0.25 m from the mean against 0.35 m west (the start's side).
  EXPECT_GT(looked.x(), 5.1);
}

TEST(InformativePlanner, InvalidRequestsAreRejectedWithTheirReason) {
  const PlanRequest good = testing::referenceProblems()[1].request;
  InformativePlanner planner;
  const auto expectRejected = [&](PlanRequest request, const std::string& fragment) {
    const PlanResult result = planner.plan(request);
    EXPECT_EQ(result.outcome, PlanOutcome::invalid_request) << fragment;
    EXPECT_NE(result.reason.find(fragment), std::string::npos) << "reason: " << result.reason;
  };
  PlanRequest r = good;
  r.object_id = 9;
  expectRejected(r, "object_id 9 is not among");
  r = good;
  r.objects[0].mean.x() = std::nan("");
  expectRejected(r, "mean is not finite");
  r = good;
  r.objects[0].covariance << 1.0, 2.0, 2.0, 1.0;
  expectRejected(r, "covariance is not symmetric positive definite");
  r = good;
  r.start.position = Vec2(4.25, 3.0);  // inside a wall
  expectRejected(r, "in collision");
  r = good;
  r.map.polygons.push_back({Vec2(1, 1), Vec2(2, 2)});
  expectRejected(r, "map.polygons[2] has 2 vertices");
  r = good;
  r.map.polygons.push_back({Vec2(1, 5), Vec2(2, 5), Vec2(3, 5)});  // zero area
  expectRejected(r, "map.polygons[2] is degenerate");
  r = good;
  r.params.p_v = 1.0;
  expectRejected(r, "params.p_v");
  r = good;
  r.objects.push_back(r.objects[0]);
  expectRejected(r, "duplicate id");
  r = good;
  r.joint_covariance = Eigen::MatrixXd::Identity(3, 3);
  expectRejected(r, "joint_covariance is 3x3");
  r = good;
  r.sensor.range = -1.0;
  expectRejected(r, "range must be > 0");
  EXPECT_EQ(validateRequest(good), "");
}

TEST(InformativePlanner, ANewerRequestInterruptsARunningPlan) {
  // eps far below what the noise floor allows in a few shots: the tree keeps searching.
  PlanRequest request = testing::referenceProblems()[6].request;
  request.eps = 1e-30;
  request.params.time_budget = 30.0;
  request.params.max_iterations = 100000000;
  InformativePlanner planner;
  std::thread newer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    planner.interrupt();
  });
  const PlanResult result = planner.plan(request);
  newer.join();
  EXPECT_EQ(result.outcome, PlanOutcome::interrupted) << result.reason;
  EXPECT_LT(result.stats.elapsed, 5.0);  // far below the 30 s budget: the interrupt stopped it

  std::atomic<bool> stop{true};
  const PlanResult stopped = planner.plan(testing::referenceProblems()[1].request, &stop);
  EXPECT_EQ(stopped.outcome, PlanOutcome::interrupted);
  EXPECT_EQ(stopped.stats.iterations, 0);
}

TEST(InformativePlanner, FirstSolutionModeStopsAtTheFirstSolution) {
  PlanRequest request = testing::referenceProblems()[7].request;  // B-5
  request.params.first_solution = true;
  InformativePlanner planner;
  const PlanResult first = planner.plan(request);
  ASSERT_EQ(first.outcome, PlanOutcome::found);
  EXPECT_EQ(first.stats.solutions, 1);
  EXPECT_EQ(first.stats.cost, first.stats.first_solution_cost);
  request.params.first_solution = false;
  const PlanResult anytime = planner.plan(request);
  EXPECT_GT(anytime.stats.iterations, first.stats.iterations);
  EXPECT_LE(anytime.stats.cost, first.stats.cost);
}

TEST(InformativePlanner, PerAxisNoiseIsPlannedWithTheHeadingFacingTheTarget) {
  PlanRequest request = testing::referenceProblems()[2].request;  // C-3
  request.sensor.per_axis_noise = true;
  const PlanResult result = InformativePlanner().plan(request);
  ASSERT_EQ(result.outcome, PlanOutcome::found) << result.reason;
  // Replay with the estimation library's camera at the reported headings.
  estimation::CameraModel camera = estimation::CameraModel::fromSensorSpec(request.sensor);
  estimation::RiccatiMap xi(camera, {request.map.boundary, request.map.polygons, request.map.disks},
                            {request.objects[0].mean});
  Eigen::Matrix2d sigma = request.objects[0].covariance;
  for (std::size_t k = 0; k + 1 < result.waypoints.size(); ++k) {
    const PlannedWaypoint& w = result.waypoints[k];
    const Vec2 to_mean = w.mu_offline - w.position;
    EXPECT_NEAR(w.heading, std::atan2(to_mean.y(), to_mean.x()), 1e-12);
    sigma = xi.applyBlock({w.position, w.heading}, 0, sigma);
    EXPECT_LT((sigma - w.sigma_offline).cwiseAbs().maxCoeff(), 1e-14) << "waypoint " << k;
  }
  EXPECT_LE(sigma.determinant(), request.eps);
}

TEST(InformativePlanner, AlreadyLocalizedTargetNeedsOnlyTheStart) {
  PlanRequest request = testing::referenceProblems()[0].request;
  request.objects[0].covariance = 1e-3 * Eigen::Matrix2d::Identity();
  const PlanResult result = InformativePlanner().plan(request);
  ASSERT_EQ(result.outcome, PlanOutcome::found);
  ASSERT_EQ(result.waypoints.size(), 2u);  // w(0) = x(0), then x*
  EXPECT_LE(result.waypoints[0].det_sigma_offline, request.eps);
}

// ---- OMPL shape and export -----------------------------------------------------------------

TEST(InformationTree, ParametersAreDeclaredByNameAndPrintable) {
  const PlanRequest request = testing::referenceProblems()[1].request;
  auto context = std::make_shared<PlanningContext>(request);
  InformationTree tree(context->spaceInformation(), context);
  for (const char* name : {"p_v", "p_u", "group_cap", "allow_stay", "max_iterations", "first_solution", "seed", "step"})
    EXPECT_TRUE(tree.params().hasParam(name)) << name;
  EXPECT_TRUE(tree.params().setParam("p_v", "0.55"));
  EXPECT_DOUBLE_EQ(tree.getPV(), 0.55);
  EXPECT_TRUE(tree.params().setParam("group_cap", "7"));
  EXPECT_EQ(tree.getGroupCap(), 7);
  // Out-of-domain values and the lattice step are refused, not silently applied.
  EXPECT_FALSE(tree.params().setParam("p_v", "1.0"));
  EXPECT_DOUBLE_EQ(tree.getPV(), 0.55);
  EXPECT_FALSE(tree.params().setParam("step", "1.0"));
  EXPECT_DOUBLE_EQ(tree.getStep(), 0.5);
  std::ostringstream out;
  tree.printParameters(out);
  EXPECT_NE(out.str().find("p_v = 0.55"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("step = 0.5"), std::string::npos) << out.str();
}

TEST(InformationTree, SolvesAsAnOmplPlannerAndStoresThePathInTheProblemDefinition) {
  const PlanRequest request = testing::referenceProblems()[2].request;  // C-3
  auto context = std::make_shared<PlanningContext>(request);
  const auto& si = context->spaceInformation();
  auto pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
  ompl::base::ScopedState<> start(si);
  fromVec2(request.start.position, start.get());
  pdef->addStartState(start);
  pdef->setGoal(std::make_shared<InformationGoal>(si));
  InformationTree tree(si, context);
  tree.setProblemDefinition(pdef);
  tree.setup();
  const ompl::base::PlannerStatus status = tree.solve(1.0);
  ASSERT_EQ(status, ompl::base::PlannerStatus::EXACT_SOLUTION);
  ASSERT_TRUE(pdef->hasSolution());
  const auto* path = pdef->getSolutionPath()->as<ompl::geometric::PathGeometric>();
  const std::vector<int> best = tree.bestPath();
  ASSERT_EQ(path->getStateCount(), best.size());
  for (std::size_t k = 0; k < best.size(); ++k)
    EXPECT_EQ(toVec2(path->getState(k)), context->lattice().position(tree.groups()[tree.nodes()[best[k]].group].cell));
  EXPECT_NEAR(tree.bestCost(), 23.0004, 1e-4);
  EXPECT_TRUE(path->check());  // OMPL's own validity and motion checks agree with the tree's
}

TEST(InformationTree, ZeroCrossCovariancesTakeTheFastPathWithTheSameResult) {
  PlanRequest request = testing::referenceProblems()[7].request;  // B-5
  PriorObject other;
  other.id = 2;
  other.radius = 0.1;
  other.mean = Vec2(2.0, 2.0);
  request.objects.push_back(other);
  PlanRequest with_joint = request;
  with_joint.joint_covariance = Eigen::MatrixXd::Identity(4, 4);
  EXPECT_TRUE(PlanningContext(with_joint).blockPath());
  const PlanResult a = InformativePlanner().plan(request);
  const PlanResult b = InformativePlanner().plan(with_joint);
  ASSERT_EQ(a.outcome, PlanOutcome::found);
  ASSERT_EQ(b.outcome, PlanOutcome::found);
  EXPECT_EQ(a.stats.cost, b.stats.cost);
  ASSERT_EQ(a.waypoints.size(), b.waypoints.size());
  for (std::size_t k = 0; k < a.waypoints.size(); ++k) EXPECT_EQ(a.waypoints[k].position, b.waypoints[k].position);
}

TEST(InformationTree, ExportsTheTreeAsGraphMLCsvAndJsonWithDetPerNode) {
  const PlanRequest request = testing::referenceProblems()[1].request;
  InformativePlanner planner;
  const PlanResult result = planner.plan(request);
  ASSERT_EQ(result.outcome, PlanOutcome::found);
  const auto tree = planner.lastTree();
  ASSERT_TRUE(tree);
  const std::size_t n = tree->nodes().size();

  std::ostringstream csv;
  tree->exportCsv(csv);
  const std::string csv_text = csv.str();
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv_text.begin(), csv_text.end(), '\n')), n + 1);
  EXPECT_EQ(csv_text.rfind("id,parent,x,y,depth,cost,det_sigma,solution", 0), 0u);

  std::ostringstream json_text;
  tree->exportJson(json_text);
  const nlohmann::json json = nlohmann::json::parse(json_text.str());
  ASSERT_EQ(json.at("nodes").size(), n);
  const auto best = json.at("best").get<std::vector<int>>();
  ASSERT_EQ(best.size() + 1, result.waypoints.size());
  EXPECT_DOUBLE_EQ(json.at("nodes")[best.back()].at("det_sigma").get<double>(),
                   result.waypoints[best.size() - 1].det_sigma_offline);

  std::ostringstream graphml;
  tree->exportGraphML(graphml);
  const std::string graphml_text = graphml.str();
  std::size_t vertices = 0;
  for (std::size_t at = graphml_text.find("<node "); at != std::string::npos; at = graphml_text.find("<node ", at + 1))
    ++vertices;
  EXPECT_EQ(vertices, n);

  ompl::base::PlannerData data(tree->getSpaceInformation());
  tree->getPlannerData(data);
  EXPECT_EQ(data.numVertices(), n);
  EXPECT_EQ(data.numEdges(), n - 1);
}

}  // namespace
}  // namespace rimp::informative

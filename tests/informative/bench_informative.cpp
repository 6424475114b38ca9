// bench_informative: figures for the informative planner on the nine reference problems and its
// scaling with the number of objects. Prints a table; the targets (informative.md, issue) are
// first solution < 5 ms median, cost within 1 % of the optimum within 100 ms, and flat (within
// 2x) time from 1 to 100 objects.
#include "rimp/informative/exact_oracle.hpp"
#include "rimp/informative/informative_planner.hpp"

#include "reference_problems.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

using namespace rimp::informative;
using Clock = std::chrono::steady_clock;

namespace {

double median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

double seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

// Follows the geodesic (lattice shortest path) to the prior mean, measuring at every waypoint,
// until det Sigma_i <= eps: the baseline informative.md calls near-optimal here.
double geodesicToMeanCost(const PlanningContext& context) {
  const Lattice& lattice = context.lattice();
  const std::vector<int> field = lattice.distanceField({lattice.nearestIndex(context.targetMean())});
  int cell = lattice.originIndex();
  if (field[cell] < 0) return std::nan("");
  Eigen::Matrix2d sigma = context.rootCovariance();
  double cost = sigma.determinant();
  for (int step = 0; step < 1000 && sigma.determinant() > context.request().eps; ++step) {
    int next = -1;
    for (int u = 0; u < Lattice::kMoves; ++u)
      if (lattice.isMoveFree(cell, u) && field[lattice.neighbour(cell, u)] >= 0 &&
          (next < 0 || field[lattice.neighbour(cell, u)] < field[next]))
        next = lattice.neighbour(cell, u);
    if (next < 0 || field[next] >= field[cell]) {
      // At the mean: keep measuring by stepping to the best neighbour and back.
      for (int u = 0; u < Lattice::kMoves && next < 0; ++u)
        if (lattice.isMoveFree(cell, u)) next = lattice.neighbour(cell, u);
      if (next < 0) return std::nan("");
    }
    cell = next;
    sigma = context.stepBlock(cell, sigma);
    cost += sigma.determinant();
  }
  return sigma.determinant() <= context.request().eps ? cost : std::nan("");
}

// Myopic next-best-view: the free move whose measurement lowers det Sigma_i most, ties at random.
bool greedyNextBestViewSucceeds(const PlanningContext& context, std::uint64_t seed, int max_steps) {
  std::mt19937_64 rng(seed);
  const Lattice& lattice = context.lattice();
  int cell = lattice.originIndex();
  Eigen::Matrix2d sigma = context.rootCovariance();
  for (int step = 0; step < max_steps; ++step) {
    if (sigma.determinant() <= context.request().eps) return true;
    double best = std::numeric_limits<double>::infinity();
    std::vector<std::pair<int, Eigen::Matrix2d>> ties;
    for (int u = 0; u < Lattice::kMoves; ++u) {
      if (!lattice.isMoveFree(cell, u)) continue;
      const int next = lattice.neighbour(cell, u);
      const Eigen::Matrix2d after = context.stepBlock(next, sigma);
      const double det = after.determinant();
      if (det < best - 1e-15) {
        best = det;
        ties.assign(1, {next, after});
      } else if (det <= best + 1e-15) {
        ties.emplace_back(next, after);
      }
    }
    if (ties.empty()) return false;
    const auto& pick = ties[std::uniform_int_distribution<std::size_t>(0, ties.size() - 1)(rng)];
    cell = pick.first;
    sigma = pick.second;
  }
  return sigma.determinant() <= context.request().eps;
}

PlanRequest withObjects(PlanRequest request, int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coordinate(0.5, 9.5);
  for (int k = 1; k < count; ++k) {
    PriorObject object;
    object.id = 100 + k;
    object.radius = 0.1;
    object.mean = Vec2(coordinate(rng), coordinate(rng));
    object.covariance = Eigen::Matrix2d::Identity();
    request.objects.push_back(object);
  }
  return request;
}

}  // namespace

int main() {
  const auto problems = testing::referenceProblems();
  constexpr int kSeeds = 20;
  InformativePlanner planner;

  std::printf("informative planner benchmark (%d seeds per problem, default budget %.0f ms / %d iterations, group cap %d)\n",
              kSeeds, 1e3 * rimp::scenario::PlannerParams{}.time_budget, rimp::scenario::PlannerParams{}.max_iterations,
              rimp::scenario::PlannerParams{}.group_cap);
  std::printf("%-6s %9s %9s %9s %9s %9s %9s %8s %8s %7s %6s %8s\n", "case", "J*", "geodesic", "J_first",
              "J_final", "t_first", "t_1pct", "t_total", "nodes", "greedy", "exh", "oracle");
  std::printf("%-6s %9s %9s %9s %9s %9s %9s %8s %8s %7s %6s %8s\n", "", "", "baseline", "median", "median",
              "med[ms]", "med[ms]", "med[ms]", "median", "/50", "/20", "[ms]");
  std::vector<double> all_first;
  std::vector<double> all_1pct;
  for (const auto& problem : problems) {
    const PlanningContext context(problem.request);
    const auto t_oracle = Clock::now();
    const OracleResult oracle = solveExactly(context);
    const double oracle_ms = 1e3 * seconds(t_oracle);
    int greedy = 0;
    for (std::uint64_t seed = 1; seed <= 50; ++seed) greedy += greedyNextBestViewSucceeds(context, seed, 200);

    std::vector<double> first_time, first_cost, final_cost, total_time, one_percent, nodes;
    int exhausted = 0;
    for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
      PlanRequest request = problem.request;
      request.params.seed = seed;
      const PlanResult result = planner.plan(request);
      if (result.outcome != PlanOutcome::found) {
        std::printf("  %s seed %llu: %s (%s)\n", problem.id.c_str(), static_cast<unsigned long long>(seed),
                    toString(result.outcome), result.reason.c_str());
        continue;
      }
      first_time.push_back(1e3 * result.stats.time_to_first_solution);
      first_cost.push_back(result.stats.first_solution_cost);
      final_cost.push_back(result.stats.cost);
      total_time.push_back(1e3 * result.stats.elapsed);
      nodes.push_back(static_cast<double>(result.stats.nodes));
      exhausted += result.stats.tree_exhausted;
      const auto tree = planner.lastTree();
      // History times are from solve(); shift them to plan() like time_to_first_solution.
      double reached = std::nan("");
      for (const auto& [t, cost] : tree->solutionHistory())
        if (cost <= 1.01 * oracle.cost) {
          reached = 1e3 * (t + (result.stats.time_to_first_solution - tree->firstSolutionTime()));
          break;
        }
      one_percent.push_back(reached);
    }
    all_first.insert(all_first.end(), first_time.begin(), first_time.end());
    all_1pct.insert(all_1pct.end(), one_percent.begin(), one_percent.end());
    std::printf("%-6s %9.4f %9.4f %9.4f %9.4f %9.2f %9.2f %8.2f %8.0f %7d %6d %8.1f\n", problem.id.c_str(),
                oracle.cost, geodesicToMeanCost(context), median(first_cost), median(final_cost),
                median(first_time), median(one_percent), median(total_time), median(nodes), greedy, exhausted,
                oracle_ms);
  }
  std::printf("all problems: first solution median %.2f ms (max %.2f), within 1 %% of J* median %.2f ms (max %.2f)\n",
              median(all_first), *std::max_element(all_first.begin(), all_first.end()), median(all_1pct),
              *std::max_element(all_1pct.begin(), all_1pct.end()));

  std::printf("\nscaling with the number of objects (problem B-3, block-diagonal prior, %d seeds x 5 rounds)\n", kSeeds);
  std::printf("%5s %12s %12s %10s %10s\n", "N", "t_first[ms]", "t_total[ms]", "nodes", "J_final");
  // Interleaved over N so that load drift on a shared machine hits every N alike.
  const std::vector<int> counts{1, 10, 30, 60, 100};
  std::vector<std::vector<double>> first_time(counts.size()), total_time(counts.size()), nodes(counts.size()),
      cost(counts.size());
  for (int round = 0; round < 5; ++round)
    for (std::uint64_t seed = 1; seed <= kSeeds; ++seed)
      for (std::size_t c = 0; c < counts.size(); ++c) {
        PlanRequest request = withObjects(problems[1].request, counts[c], seed);
        request.params.seed = seed;
        const PlanResult result = planner.plan(request);
        if (result.outcome != PlanOutcome::found) continue;
        first_time[c].push_back(1e3 * result.stats.time_to_first_solution);
        total_time[c].push_back(1e3 * result.stats.elapsed);
        nodes[c].push_back(static_cast<double>(result.stats.nodes));
        cost[c].push_back(result.stats.cost);
      }
  for (std::size_t c = 0; c < counts.size(); ++c)
    std::printf("%5d %12.2f %12.2f %10.0f %10.4f   (%.2fx of N = 1)\n", counts[c], median(first_time[c]),
                median(total_time[c]), median(nodes[c]), median(cost[c]), median(total_time[c]) / median(total_time[0]));

  // Cluttered scenes: 20 m x 20 m, 15 random walls, range 3, start and mean drawn free.
  std::printf("\ncluttered 20 m x 20 m scenes (15 random walls, range 3 m, default budget)\n");
  std::printf("%5s %10s %10s %10s %12s %12s %10s %6s\n", "scene", "J*", "J_first", "J_final", "t_first[ms]",
              "t_total[ms]", "nodes", "exh");
  std::vector<double> clutter_first;
  int within_1pct = 0;
  int clutter_found = 0;
  for (std::uint64_t scene = 1; scene <= 10; ++scene) {
    std::mt19937_64 rng(1000 + scene);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    PlanRequest request = problems[0].request;
    request.map.boundary = testing::rectangle(0, 0, 20, 20);
    request.map.polygons.clear();
    for (int k = 0; k < 15; ++k) {
      const double x = 1.0 + 17.0 * unit(rng);
      const double y = 1.0 + 17.0 * unit(rng);
      const double length = 2.0 + 4.0 * unit(rng);
      request.map.polygons.push_back(unit(rng) < 0.5 ? testing::rectangle(x, y, x + 0.3, std::min(20.0, y + length))
                                                     : testing::rectangle(x, y, std::min(20.0, x + length), y + 0.3));
    }
    const CollisionMap map(request.map);
    const auto draw = [&] {
      for (;;) {
        const Vec2 p(0.5 + 19.0 * unit(rng), 0.5 + 19.0 * unit(rng));
        if (map.isDiskFree(p, request.robot_radius)) return p;
      }
    };
    request.start.position = draw();
    request.objects[0].mean = draw();
    request.params.seed = scene;
    const PlanningContext context(request);
    const OracleResult oracle = solveExactly(context);
    const PlanResult result = planner.plan(request);
    if (result.outcome != PlanOutcome::found) {
      std::printf("%5llu  %s: %s\n", static_cast<unsigned long long>(scene), toString(result.outcome),
                  result.reason.c_str());
      continue;
    }
    ++clutter_found;
    clutter_first.push_back(1e3 * result.stats.time_to_first_solution);
    within_1pct += result.stats.cost <= 1.01 * oracle.cost;
    std::printf("%5llu %10.4f %10.4f %10.4f %12.2f %12.2f %10ld %6d\n", static_cast<unsigned long long>(scene),
                oracle.cost, result.stats.first_solution_cost, result.stats.cost,
                1e3 * result.stats.time_to_first_solution, 1e3 * result.stats.elapsed, result.stats.nodes,
                result.stats.tree_exhausted ? 1 : 0);
  }
  std::printf("cluttered: %d/10 found, %d within 1 %% of J*, first solution median %.2f ms\n", clutter_found,
              within_1pct, median(clutter_first));

  // A correlated prior (slow path: the joint of the target and a coupled neighbour per node).
  {
    PlanRequest request = problems[1].request;
    PriorObject other;
    other.id = 2;
    other.radius = 0.1;
    other.mean = Vec2(2.0, 2.0);
    request.objects.push_back(other);
    Eigen::MatrixXd joint = Eigen::MatrixXd::Identity(4, 4);
    joint.block<2, 2>(0, 2) = joint.block<2, 2>(2, 0) = 0.95 * Eigen::Matrix2d::Identity();
    request.joint_covariance = joint;
    const PlanningContext context(request);
    const auto t_oracle = Clock::now();
    const OracleResult oracle = solveExactly(context);
    const double oracle_ms = 1e3 * seconds(t_oracle);
    std::vector<double> first, final_cost;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      request.params.seed = seed;
      const PlanResult result = planner.plan(request);
      if (result.outcome != PlanOutcome::found) continue;
      first.push_back(1e3 * result.stats.time_to_first_solution);
      final_cost.push_back(result.stats.cost);
    }
    std::printf("\ncorrelated prior (B-3 + coupled neighbour, 5 seeds): J* %.4f (oracle %.0f ms), found %zu/5, "
                "first solution median %.2f ms, final J median %.4f\n",
                oracle.cost, oracle_ms, first.size(), median(first), median(final_cost));
  }
  return 0;
}

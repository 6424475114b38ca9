// RIG-tree: rapidly-exploring information gathering (Hollinger and Sukhatme, "Sampling-based
// robotic information gathering algorithms", IJRR 2014, Algorithm 3), as a peer baseline for the
// information tree, in the same OMPL planner shape.
//
// The tree grows in the continuous plane, not on a lattice. Each iteration samples a point,
// steers from the nearest open node towards it by at most the step Delta (x_feasible), and then
// extends *every* open node within the near radius R towards x_feasible (the near-neighbour
// "rewiring" of RIG: information is path-dependent, so instead of re-parenting nodes, each near
// node gets its own child). A node is q = [x, Sigma] with Sigma after measuring at x (facing
// mu_i), J(child) = J(parent) + det Sigma_i(child) as in problem (2); det Sigma_i <= eps is a
// solution. The budget of RIG (a travel distance) closes nodes whose path exceeds it; the best
// solution's J closes (branch and bound) every node whose J reaches it. RIG's pruning: a new node
// is dropped when a node within the pruning radius has J no larger and Sigma no larger in the
// Loewner order (its information is at least as high). Correlated priors: the node carries the
// joint covariance of the target's component, as the information tree does.
#pragma once

#include "rimp/informative/planning_context.hpp"

#include <ompl/base/Planner.h>
#include <ompl/base/StateSampler.h>
#include <ompl/datastructures/NearestNeighbors.h>

#include <Eigen/Core>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace rimp::informative {

class RigTree : public ompl::base::Planner {
 public:
  struct Node {
    Vec2 position{0.0, 0.0};
    int parent{-1};
    int depth{0};
    double cost{0.0};     ///< J
    double det{0.0};      ///< det Sigma_i
    double travel{0.0};   ///< path length from the root [m] (RIG's budgeted resource)
    Eigen::Matrix2d sigma;
    int joint{-1};        ///< index into the component covariances (correlated priors)
    bool solution{false};
    bool closed{false};
  };

  RigTree(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<const PlanningContext> context);
  ~RigTree() override;

  void setup() override;
  void clear() override;
  using ompl::base::Planner::solve;
  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  void getPlannerData(ompl::base::PlannerData& data) const override;

  // Tunables (declared by name). Setters throw std::invalid_argument outside their domain.
  void setStep(double step);  ///< Delta [m]: the longest extension
  double getStep() const { return step_; }
  void setNearRadius(double radius);  ///< R [m]: open nodes this close to x_feasible are extended
  double getNearRadius() const { return near_radius_; }
  void setPruneRadius(double radius);  ///< co-location radius of the pruning test [m] (0: same point)
  double getPruneRadius() const { return prune_radius_; }
  void setBudget(double budget);  ///< travel budget [m]; 0 = none
  double getBudget() const { return budget_; }
  void setMaxIterations(int n);
  int getMaxIterations() const { return max_iterations_; }
  void setFirstSolution(bool first) { first_solution_ = first; }
  bool getFirstSolution() const { return first_solution_; }
  void setSeed(std::uint64_t seed);
  std::uint64_t getSeed() const { return seed_; }

  bool hasSolution() const { return best_ >= 0; }
  double bestCost() const { return best_ >= 0 ? nodes_[best_].cost : std::numeric_limits<double>::infinity(); }
  std::vector<int> bestPath() const;
  const std::vector<Node>& nodes() const { return nodes_; }
  long iterations() const { return iterations_; }
  double firstSolutionTime() const { return first_solution_time_; }
  const std::vector<std::pair<double, double>>& solutionHistory() const { return history_; }
  const std::string& failureReason() const { return failure_; }

 private:
  Eigen::Matrix2d measureBlock(const Vec2& at, const Eigen::Matrix2d& sigma) const;
  Pose2 poseAt(const Vec2& at) const;
  Vec2 steer(const Vec2& from, const Vec2& to) const;
  bool pruned(const Node& candidate, const Eigen::MatrixXd* joint);
  int add(Node node, const Eigen::MatrixXd* joint);
  void close(int id);

  std::shared_ptr<const PlanningContext> context_;
  double step_;
  double near_radius_;
  double prune_radius_;
  double budget_{0.0};
  int max_iterations_{200000};
  bool first_solution_{false};
  std::uint64_t seed_{1};

  ompl::base::StateSamplerPtr sampler_;
  std::shared_ptr<ompl::NearestNeighbors<int>> open_;  ///< open nodes, for Nearest and Near
  std::shared_ptr<ompl::NearestNeighbors<int>> all_;   ///< every node, for the pruning test
  std::vector<Node> nodes_;
  std::vector<Eigen::MatrixXd> joints_;
  Vec2 query_{0.0, 0.0};
  int best_{-1};
  long iterations_{0};
  double first_solution_time_{-1.0};
  std::vector<std::pair<double, double>> history_;
  std::string failure_;
  std::chrono::steady_clock::time_point start_time_;
  // Read by ompl::tools::Benchmark's progress thread while solve() runs.
  std::atomic<double> progress_cost_{std::numeric_limits<double>::infinity()};
  std::atomic<long> progress_iterations_{0};
  mutable std::vector<ompl::base::State*> export_states_;
};

}  // namespace rimp::informative

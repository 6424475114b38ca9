// The information tree of the paper's Section IV (after Kantaros et al., RSS 2019, and Tzes et al.,
// IROS 2021), in OMPL's planner shape: setup / clear / solve(PlannerTerminationCondition) /
// getPlannerData, tunables declared by name.
//
// A node is q = [w, Sigma]: a lattice waypoint and the target's covariance after measuring at w;
// J(child) = J(parent) + det Sigma_i(child), J(root) = det Sigma_i(root) (objective (2a)). A group
// is the set of nodes at one lattice cell. Each iteration picks a group by f_V, an input by f_U,
// and expands the group's members with it. Pruning that keeps optimality: solutions are never
// expanded, branch and bound on J plus an admissible bound (det Sigma_i cannot change before the
// sensing region is reached, so J + g(w) det Sigma_i bounds every completion on the fast path),
// and dominance within a group (J_a <= J_b and Sigma_a ⪯ Sigma_b). Sigma never enters OMPL states.
#pragma once

#include "rimp/informative/planning_context.hpp"

#include <ompl/base/Goal.h>
#include <ompl/base/Planner.h>
#include <ompl/base/StateSampler.h>
#include <ompl/datastructures/NearestNeighbors.h>

#include <Eigen/Core>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <iosfwd>
#include <memory>
#include <random>
#include <vector>

namespace rimp::informative {

/// The goal of problem (2) lives in information space (det Sigma_i <= eps), which a state alone
/// cannot decide; the tree tests it on nodes. This goal completes OMPL's problem definition.
class InformationGoal : public ompl::base::Goal {
 public:
  using ompl::base::Goal::Goal;
  bool isSatisfied(const ompl::base::State*) const override { return false; }
};

class InformationTree : public ompl::base::Planner {
 public:
  struct Node {
    int group{-1};
    int parent{-1};
    int depth{0};
    double cost{0.0};               ///< J
    double det{0.0};                ///< det Sigma_i
    Eigen::Matrix2d sigma;          ///< the target's 2x2 block (all the fast path stores)
    int joint{-1};                  ///< index into the component covariances (slow path)
    std::uint16_t tried{0};         ///< inputs already applied (or invalid) at this node
    bool solution{false};
    bool dominated{false};
  };

  struct Group {
    int cell{-1};
    std::vector<int> members;       ///< not dominated nodes (solutions included)
    ompl::base::State* state{nullptr};
    std::uint16_t valid_inputs{0};  ///< inputs whose move from this cell is free
  };

  InformationTree(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<const PlanningContext> context);
  ~InformationTree() override;

  void setup() override;
  void clear() override;
  using ompl::base::Planner::solve;  // solve(seconds) as well
  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  void getPlannerData(ompl::base::PlannerData& data) const override;

  // Tunables (declared by name: "step" is fixed by the context's lattice and only reported).
  // Setters throw std::invalid_argument outside the parameter's domain (OMPL's setParam then
  // returns false with a warning).
  void setPV(double p) { p_v_ = checkedProbability("p_v", p); }
  double getPV() const { return p_v_; }
  void setPU(double p) { p_u_ = checkedProbability("p_u", p); }
  double getPU() const { return p_u_; }
  /// Heuristic cap K: at most K members of the chosen group are expanded per iteration (cheapest
  /// J first, the preferred node always); the others keep the input untried for later
  /// iterations, so the cap bounds the work per iteration rather than removing branches.
  /// 0 = no cap.
  void setGroupCap(int cap);
  int getGroupCap() const { return group_cap_; }
  void setAllowStay(bool allow) { allow_stay_ = allow; }
  bool getAllowStay() const { return allow_stay_; }
  void setMaxIterations(int n);
  int getMaxIterations() const { return max_iterations_; }
  void setFirstSolution(bool first) { first_solution_ = first; }
  bool getFirstSolution() const { return first_solution_; }
  void setSeed(std::uint64_t seed);
  std::uint64_t getSeed() const { return seed_; }
  double getStep() const { return context_->lattice().step(); }

  /// Applies every field of PlannerParams.
  void setParams(const scenario::PlannerParams& params);
  /// "name = value" for every declared parameter.
  void printParameters(std::ostream& out) const;

  // Results of the last solve().
  bool hasSolution() const { return best_ >= 0; }
  /// Root-to-solution node indices of the cheapest solution.
  std::vector<int> bestPath() const;
  double bestCost() const;
  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<Group>& groups() const { return groups_; }
  long iterations() const { return iterations_; }
  int solutionCount() const { return solutions_; }
  bool exhausted() const { return exhausted_; }
  double firstSolutionTime() const { return first_solution_time_; }  ///< [s] since solve() began
  double firstSolutionCost() const { return first_solution_cost_; }
  /// Every improvement of the best solution: (seconds since solve() began, J).
  const std::vector<std::pair<double, double>>& solutionHistory() const { return history_; }
  const std::string& failureReason() const { return failure_; }
  const PlanningContext& context() const { return *context_; }

  /// One line per node: id, parent, x, y, depth, cost, det Sigma_i, solution.
  void exportCsv(std::ostream& out) const;
  /// {"parameters": {...}, "nodes": [{id, parent, x, y, depth, cost, det, sigma, solution}], "best": [...]}.
  void exportJson(std::ostream& out) const;
  /// OMPL PlannerData (vertex tag = node id) printed as GraphML.
  void exportGraphML(std::ostream& out) const;

 private:
  static double checkedProbability(const char* name, double p);
  bool isOpen(int node) const;
  double lowerBound(int node) const;
  int addNode(Node node, const Eigen::MatrixXd* joint);
  int groupOf(int cell);
  int pickPreferredNode();
  int pickInput(const std::vector<int>& candidates, int cell);
  void expand(int node, int input);
  std::uint16_t allInputsMask() const;

  std::shared_ptr<const PlanningContext> context_;
  double p_v_{0.7};
  double p_u_{0.85};
  int group_cap_{3};
  bool allow_stay_{false};
  int max_iterations_{20000};
  bool first_solution_{false};
  std::uint64_t seed_{1};

  std::mt19937_64 rng_;
  ompl::base::StateSamplerPtr sampler_;
  std::shared_ptr<ompl::NearestNeighbors<int>> nearest_;
  std::vector<Node> nodes_;
  std::vector<Group> groups_;
  std::vector<int> group_of_cell_;
  std::vector<Eigen::MatrixXd> joints_;
  struct HeapEntry {
    double det;  ///< log-bucket of det Sigma_i
    int distance;
    double cost;
    int node;
    bool operator>(const HeapEntry& other) const;
  };
  std::vector<HeapEntry> heap_;
  int best_{-1};
  long iterations_{0};
  int solutions_{0};
  bool exhausted_{false};
  double first_solution_time_{-1.0};
  double first_solution_cost_{-1.0};
  std::string failure_;
  std::vector<std::pair<double, double>> history_;
  std::chrono::steady_clock::time_point start_time_;
  Vec2 query_{0.0, 0.0};  ///< the f_V sample, distance-function stand-in for NN id -1
  // Read by ompl::tools::Benchmark's progress thread while solve() runs ("best cost REAL",
  // "iterations INTEGER"), hence atomics rather than the vectors above.
  std::atomic<double> progress_cost_{std::numeric_limits<double>::infinity()};
  std::atomic<long> progress_iterations_{0};
  mutable std::vector<ompl::base::State*> export_states_;
 public:
  std::chrono::steady_clock::time_point solveStartTime() const { return start_time_; }
};

}  // namespace rimp::informative

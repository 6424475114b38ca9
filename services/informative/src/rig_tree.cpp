#include "rimp/informative/rig_tree.hpp"

#include "rimp/estimation/spd.hpp"
#include "rimp/informative/sampling.hpp"
#include "tree_data.hpp"

#include <ompl/base/PlannerData.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/datastructures/NearestNeighborsGNATNoThreadSafety.h>
#include <ompl/geometric/PathGeometric.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rimp::informative {
namespace {

constexpr double kCostTolerance = 1e-12;

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

RigTree::RigTree(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<const PlanningContext> context)
    : ompl::base::Planner(si, "RIG-tree"), context_(std::move(context)) {
  specs_.approximateSolutions = false;
  specs_.optimizingPaths = true;
  specs_.canReportIntermediateSolutions = false;
  // Defaults on the scale of the information tree's lattice: steps of d, near radius 2 d (about
  // the 8 lattice neighbours' reach), co-location a quarter step.
  const double d = context_->request().params.step;
  step_ = d;
  near_radius_ = 2.0 * d;
  prune_radius_ = 0.25 * d;
  max_iterations_ = std::max(1, context_->request().params.max_iterations);
  first_solution_ = context_->request().params.first_solution;
  seed_ = context_->request().params.seed;
  declareParam<double>("step", this, &RigTree::setStep, &RigTree::getStep, "0.05:0.05:5.");
  declareParam<double>("near_radius", this, &RigTree::setNearRadius, &RigTree::getNearRadius, "0.:0.05:10.");
  declareParam<double>("prune_radius", this, &RigTree::setPruneRadius, &RigTree::getPruneRadius, "0.:0.05:5.");
  declareParam<double>("budget", this, &RigTree::setBudget, &RigTree::getBudget, "0.:1.:1000.");
  declareParam<int>("max_iterations", this, &RigTree::setMaxIterations, &RigTree::getMaxIterations,
                    "1:1000:10000000");
  declareParam<bool>("first_solution", this, &RigTree::setFirstSolution, &RigTree::getFirstSolution);
  declareParam<std::uint64_t>("seed", this, &RigTree::setSeed, &RigTree::getSeed);
  addPlannerProgressProperty("best cost REAL", [this] { return std::to_string(progress_cost_.load()); });
  addPlannerProgressProperty("iterations INTEGER",
                             [this] { return std::to_string(progress_iterations_.load()); });
}

RigTree::~RigTree() { clear(); }

void RigTree::setStep(double step) {
  if (!(step > 0.0) || !std::isfinite(step)) throw std::invalid_argument("step must be > 0, got " + std::to_string(step));
  step_ = step;
}
void RigTree::setNearRadius(double radius) {
  if (!(radius >= 0.0) || !std::isfinite(radius))
    throw std::invalid_argument("near_radius must be >= 0, got " + std::to_string(radius));
  near_radius_ = radius;
}
void RigTree::setPruneRadius(double radius) {
  if (!(radius >= 0.0) || !std::isfinite(radius))
    throw std::invalid_argument("prune_radius must be >= 0, got " + std::to_string(radius));
  prune_radius_ = radius;
}
void RigTree::setBudget(double budget) {
  if (!(budget >= 0.0) || !std::isfinite(budget))
    throw std::invalid_argument("budget must be >= 0 (0 = none), got " + std::to_string(budget));
  budget_ = budget;
}
void RigTree::setMaxIterations(int n) {
  if (n <= 0) throw std::invalid_argument("max_iterations must be > 0, got " + std::to_string(n));
  max_iterations_ = n;
}
void RigTree::setSeed(std::uint64_t seed) {
  seed_ = seed;
  sampler_.reset();
}

void RigTree::setup() {
  ompl::base::Planner::setup();
  const auto distance = [this](const int& a, const int& b) {
    const Vec2& pa = a < 0 ? query_ : nodes_[a].position;
    const Vec2& pb = b < 0 ? query_ : nodes_[b].position;
    return (pa - pb).norm();
  };
  if (!open_) {
    open_ = std::make_shared<ompl::NearestNeighborsGNATNoThreadSafety<int>>();
    open_->setDistanceFunction(distance);
  }
  if (!all_) {
    all_ = std::make_shared<ompl::NearestNeighborsGNATNoThreadSafety<int>>();
    all_->setDistanceFunction(distance);
  }
}

void RigTree::clear() {
  ompl::base::Planner::clear();
  for (ompl::base::State* state : export_states_) si_->freeState(state);
  export_states_.clear();
  nodes_.clear();
  joints_.clear();
  if (open_) open_->clear();
  if (all_) all_->clear();
  best_ = -1;
  iterations_ = 0;
  first_solution_time_ = -1.0;
  history_.clear();
  failure_.clear();
  progress_cost_.store(std::numeric_limits<double>::infinity());
  progress_iterations_.store(0);
}

Pose2 RigTree::poseAt(const Vec2& at) const {
  const Vec2 delta = context_->targetMean() - at;
  return {at, delta.squaredNorm() > 0.0 ? std::atan2(delta.y(), delta.x()) : 0.0};
}

Eigen::Matrix2d RigTree::measureBlock(const Vec2& at, const Eigen::Matrix2d& sigma) const {
  const Pose2 pose = poseAt(at);
  Eigen::Matrix2d updated = sigma;
  if (const auto noise = context_->riccati().noiseOf(pose, context_->targetIndex()))
    estimation::josephUpdate(updated, estimation::CameraModel::measurementMatrix(pose.psi), *noise);
  return updated;
}

Vec2 RigTree::steer(const Vec2& from, const Vec2& to) const {
  const Vec2 delta = to - from;
  const double length = delta.norm();
  return length <= step_ ? to : Vec2(from + (step_ / length) * delta);
}

bool RigTree::pruned(const Node& candidate, const Eigen::MatrixXd* joint) {
  // RIG's PRUNE: a co-located node with lower cost and higher information makes this one useless.
  std::vector<int> near;
  query_ = candidate.position;
  all_->nearestR(-1, prune_radius_, near);
  const double tolerance = 1e-12 * std::max(1e-300, candidate.sigma.trace());
  for (int m : near) {
    const Node& other = nodes_[m];
    if (other.cost > candidate.cost + kCostTolerance) continue;
    // The target's block first: a principal block of A <= B is itself <=, and it is 2x2.
    if (!estimation::isLoewnerLessEqual(other.sigma, candidate.sigma, tolerance)) continue;
    const bool informed = joint ? estimation::isLoewnerLessEqual(joints_[other.joint], *joint, tolerance)
                                : estimation::isLoewnerLessEqual(other.sigma, candidate.sigma, tolerance);
    if (informed) return true;
  }
  return false;
}

int RigTree::add(Node node, const Eigen::MatrixXd* joint) {
  if (joint) {
    node.joint = static_cast<int>(joints_.size());
    joints_.push_back(*joint);
  }
  const int id = static_cast<int>(nodes_.size());
  node.solution = node.det <= context_->request().eps;
  node.closed = node.solution || (budget_ > 0.0 && node.travel > budget_);
  nodes_.push_back(node);
  all_->add(id);
  if (!node.closed) open_->add(id);
  if (node.solution && node.cost < bestCost()) {
    best_ = id;
    const double now = secondsSince(start_time_);
    history_.emplace_back(now, node.cost);
    if (first_solution_time_ < 0.0) first_solution_time_ = now;
    progress_cost_.store(node.cost);
  }
  return id;
}

void RigTree::close(int id) {
  if (nodes_[id].closed) return;
  nodes_[id].closed = true;
  open_->remove(id);
}

ompl::base::PlannerStatus RigTree::solve(const ompl::base::PlannerTerminationCondition& ptc) {
  checkValidity();
  clear();
  start_time_ = std::chrono::steady_clock::now();
  if (!sampler_) sampler_ = std::make_shared<SeededRealVectorSampler>(si_->getStateSpace().get(), seed_);
  if (!open_ || !all_) setup();
  if (!context_->infeasibility().empty()) {
    failure_ = context_->infeasibility();
    return ompl::base::PlannerStatus::ABORT;
  }
  const bool block = context_->blockPath();
  const double r = context_->request().robot_radius;
  const CollisionMap& map = context_->collisionMap();

  Node root;
  root.position = context_->request().start.position;
  const Eigen::MatrixXd root_joint = context_->rootCovariance();
  root.sigma = root_joint.topLeftCorner<2, 2>();
  root.det = root.sigma.determinant();
  root.cost = root.det;
  add(root, block ? nullptr : &root_joint);

  ompl::base::State* sample = si_->allocState();
  std::vector<int> near;
  bool exhausted = false;
  while (!(first_solution_ && best_ >= 0)) {
    if (iterations_ >= max_iterations_ || ptc()) break;
    ++iterations_;
    progress_iterations_.store(iterations_);
    // Nearest open node to a uniform sample; nodes the best solution bounds are closed lazily.
    sampler_->sampleUniform(sample);
    query_ = toVec2(sample);
    int nearest = -1;
    while (open_->size() > 0) {
      nearest = open_->nearest(-1);
      if (best_ < 0 || nodes_[nearest].cost < bestCost() - kCostTolerance) break;
      close(nearest);
      nearest = -1;
    }
    if (nearest < 0) {
      exhausted = true;
      break;
    }
    const Vec2 feasible = steer(nodes_[nearest].position, query_);
    query_ = feasible;
    near.clear();
    open_->nearestR(-1, near_radius_, near);
    if (std::find(near.begin(), near.end(), nearest) == near.end()) near.push_back(nearest);
    for (int id : near) {
      const Node parent = nodes_[id];
      if (parent.closed || (best_ >= 0 && parent.cost >= bestCost() - kCostTolerance)) continue;
      const Vec2 next = steer(parent.position, feasible);
      const double length = (next - parent.position).norm();
      if (length < 1e-6 * step_) continue;  // no stay input
      if (!map.isSweepFromFreeStartFree(parent.position, next, r)) continue;
      Node child;
      child.position = next;
      child.parent = id;
      child.depth = parent.depth + 1;
      child.travel = parent.travel + length;
      Eigen::MatrixXd joint;
      if (block) {
        child.sigma = measureBlock(next, parent.sigma);
      } else {
        joint = context_->riccati().applySubset(poseAt(next), context_->component(), joints_[parent.joint]);
        child.sigma = joint.topLeftCorner<2, 2>();
      }
      child.det = child.sigma.determinant();
      child.cost = parent.cost + child.det;
      if (best_ >= 0 && child.cost >= bestCost() - kCostTolerance) continue;  // branch and bound
      if (pruned(child, block ? nullptr : &joint)) continue;
      add(child, block ? nullptr : &joint);
    }
  }
  si_->freeState(sample);

  if (best_ < 0) {
    failure_ = std::string(exhausted ? "RIG-tree closed every node (budget or bound)" : "no solution within the budget") +
               " (" + std::to_string(iterations_) + " iterations, " + std::to_string(nodes_.size()) + " nodes)";
    return exhausted ? ompl::base::PlannerStatus::ABORT : ompl::base::PlannerStatus::TIMEOUT;
  }
  if (pdef_) {
    auto path = std::make_shared<ompl::geometric::PathGeometric>(si_);
    ompl::base::State* state = si_->allocState();
    for (int id : bestPath()) {
      fromVec2(nodes_[id].position, state);
      path->append(state);
    }
    si_->freeState(state);
    pdef_->addSolutionPath(path, false, 0.0, getName());
  }
  return ompl::base::PlannerStatus::EXACT_SOLUTION;
}

std::vector<int> RigTree::bestPath() const { return detail::pathTo(nodes_, best_); }

void RigTree::getPlannerData(ompl::base::PlannerData& data) const {
  ompl::base::Planner::getPlannerData(data);
  detail::addTree(
      data, *si_, nodes_, best_, export_states_,
      [this](std::size_t id, ompl::base::State* state) { fromVec2(nodes_[id].position, state); },
      [](std::size_t) { return false; });
}

}  // namespace rimp::informative

#include "rimp/informative/information_tree.hpp"

#include "rimp/estimation/spd.hpp"
#include "rimp/informative/sampling.hpp"
#include "tree_data.hpp"

#include <nlohmann/json.hpp>
#include <ompl/base/PlannerData.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/samplers/UniformValidStateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsGNATNoThreadSafety.h>
#include <ompl/geometric/PathGeometric.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>
#include <stdexcept>

namespace rimp::informative {
namespace {

constexpr double kCostTolerance = 1e-12;

bool dominates(const InformationTree::Node& a, const InformationTree::Node& b,
               const std::vector<Eigen::MatrixXd>& joints) {
  if (a.cost > b.cost + kCostTolerance) return false;
  const double tolerance = 1e-12 * std::max(1e-300, b.sigma.trace());
  if (a.joint < 0) return estimation::isLoewnerLessEqual(a.sigma, b.sigma, tolerance);
  return estimation::isLoewnerLessEqual(joints[a.joint], joints[b.joint], tolerance);
}

}  // namespace

bool InformationTree::HeapEntry::operator>(const HeapEntry& other) const {
  if (det != other.det) return det > other.det;
  if (distance != other.distance) return distance > other.distance;
  if (cost != other.cost) return cost > other.cost;
  return node > other.node;
}

InformationTree::InformationTree(const ompl::base::SpaceInformationPtr& si,
                                 std::shared_ptr<const PlanningContext> context)
    : ompl::base::Planner(si, "InformationTree"), context_(std::move(context)) {
  specs_.approximateSolutions = false;
  specs_.optimizingPaths = true;
  specs_.canReportIntermediateSolutions = false;
  declareParam<double>("p_v", this, &InformationTree::setPV, &InformationTree::getPV, "0.:0.05:0.95");
  declareParam<double>("p_u", this, &InformationTree::setPU, &InformationTree::getPU, "0.:0.05:0.95");
  declareParam<int>("group_cap", this, &InformationTree::setGroupCap, &InformationTree::getGroupCap, "0:1:20");
  declareParam<bool>("allow_stay", this, &InformationTree::setAllowStay, &InformationTree::getAllowStay);
  declareParam<int>("max_iterations", this, &InformationTree::setMaxIterations,
                    &InformationTree::getMaxIterations, "1:1000:1000000");
  declareParam<bool>("first_solution", this, &InformationTree::setFirstSolution,
                     &InformationTree::getFirstSolution);
  declareParam<std::uint64_t>("seed", this, &InformationTree::setSeed, &InformationTree::getSeed);
  // The lattice step is fixed by the context (PlannerParams::step): reported, not settable here.
  params_.declareParam<double>(
      "step",
      [](double) {
        throw std::invalid_argument("step is fixed by the planning context's lattice; set PlannerParams::step");
      },
      [this] { return getStep(); });
  setParams(context_->request().params);
  addPlannerProgressProperty("best cost REAL", [this] { return std::to_string(progress_cost_.load()); });
  addPlannerProgressProperty("iterations INTEGER",
                             [this] { return std::to_string(progress_iterations_.load()); });
}

InformationTree::~InformationTree() { clear(); }

double InformationTree::checkedProbability(const char* name, double p) {
  // Theorem 1 (probabilistic completeness) needs every group and input to keep a chance.
  if (!(p >= 0.0 && p < 1.0))
    throw std::invalid_argument(std::string(name) + " must be in [0, 1), got " + std::to_string(p));
  return p;
}

void InformationTree::setGroupCap(int cap) {
  if (cap < 0) throw std::invalid_argument("group_cap must be >= 0 (0 = no cap), got " + std::to_string(cap));
  group_cap_ = cap;
}

void InformationTree::setMaxIterations(int n) {
  if (n <= 0) throw std::invalid_argument("max_iterations must be > 0, got " + std::to_string(n));
  max_iterations_ = n;
}

void InformationTree::setSeed(std::uint64_t seed) {
  seed_ = seed;
  sampler_.reset();  // re-created with the new seed by setup()
  setup_ = false;
}

void InformationTree::setParams(const scenario::PlannerParams& params) {
  p_v_ = params.p_v;
  p_u_ = params.p_u;
  group_cap_ = params.group_cap;
  allow_stay_ = params.allow_stay;
  max_iterations_ = params.max_iterations;
  first_solution_ = params.first_solution;
  setSeed(params.seed);
}

void InformationTree::printParameters(std::ostream& out) const {
  std::map<std::string, std::string> values;
  params().getParams(values);
  for (const auto& [name, value] : values) out << name << " = " << value << "\n";
}

void InformationTree::setup() {
  ompl::base::Planner::setup();
  if (!sampler_) sampler_ = std::make_shared<SeededRealVectorSampler>(si_->getStateSpace().get(), seed_);
  if (!nearest_) {
    nearest_ = std::make_shared<ompl::NearestNeighborsGNATNoThreadSafety<int>>();
    nearest_->setDistanceFunction([this](const int& a, const int& b) {
      const Vec2 pa = a < 0 ? query_ : context_->lattice().position(groups_[a].cell);
      const Vec2 pb = b < 0 ? query_ : context_->lattice().position(groups_[b].cell);
      return (pa - pb).norm();
    });
  }
}

void InformationTree::clear() {
  ompl::base::Planner::clear();
  for (Group& group : groups_)
    if (group.state) si_->freeState(group.state);
  for (ompl::base::State* state : export_states_) si_->freeState(state);
  export_states_.clear();
  groups_.clear();
  nodes_.clear();
  joints_.clear();
  heap_.clear();
  group_of_cell_.clear();
  if (nearest_) nearest_->clear();
  best_ = -1;
  iterations_ = 0;
  solutions_ = 0;
  exhausted_ = false;
  first_solution_time_ = -1.0;
  first_solution_cost_ = -1.0;
  failure_.clear();
  history_.clear();
  progress_cost_.store(std::numeric_limits<double>::infinity());
  progress_iterations_.store(0);
}

std::uint16_t InformationTree::allInputsMask() const { return allow_stay_ ? 0x1FF : 0xFF; }

int InformationTree::groupOf(int cell) {
  int& index = group_of_cell_[static_cast<std::size_t>(cell)];
  if (index >= 0) return index;
  index = static_cast<int>(groups_.size());
  Group group;
  group.cell = cell;
  group.state = si_->allocState();
  fromVec2(context_->lattice().position(cell), group.state);
  for (int u = 0; u < static_cast<int>(Lattice::kInputs.size()); ++u)
    if ((allInputsMask() >> u & 1) && context_->lattice().isMoveFree(cell, u))
      group.valid_inputs |= static_cast<std::uint16_t>(1u << u);
  groups_.push_back(std::move(group));
  nearest_->add(index);
  return index;
}

double InformationTree::lowerBound(int node) const {
  const Node& n = nodes_[node];
  if (n.solution) return n.cost;
  return context_->lowerBound(groups_[n.group].cell, n.cost, n.det);
}

double InformationTree::bestCost() const {
  return best_ >= 0 ? nodes_[best_].cost : std::numeric_limits<double>::infinity();
}

bool InformationTree::isOpen(int node) const {
  const Node& n = nodes_[node];
  if (n.solution || n.dominated || n.tried == allInputsMask()) return false;
  return best_ < 0 || lowerBound(node) < bestCost() - kCostTolerance;
}

int InformationTree::addNode(Node node, const Eigen::MatrixXd* joint) {
  Group& group = groups_[static_cast<std::size_t>(node.group)];
  if (joint) {
    node.joint = static_cast<int>(joints_.size());
    joints_.push_back(*joint);
  }
  // Dominance within the group: drop the newcomer when a member is at least as good in both J
  // and Sigma; retire members the newcomer dominates.
  for (int m : group.members)
    if (dominates(nodes_[m], node, joints_)) {
      if (joint) joints_.pop_back();
      return -1;
    }
  const int id = static_cast<int>(nodes_.size());
  auto& members = groups_[static_cast<std::size_t>(node.group)].members;
  members.erase(std::remove_if(members.begin(), members.end(),
                               [&](int m) {
                                 if (!dominates(node, nodes_[m], joints_)) return false;
                                 nodes_[m].dominated = true;
                                 return true;
                               }),
                members.end());
  node.tried = static_cast<std::uint16_t>(allInputsMask() & ~groups_[node.group].valid_inputs);
  nodes_.push_back(node);
  members.push_back(id);
  if (node.solution) {
    ++solutions_;
    if (best_ < 0 || node.cost < bestCost()) {
      best_ = id;
      progress_cost_.store(node.cost);
      const double now = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time_).count();
      history_.emplace_back(now, node.cost);
      if (first_solution_time_ < 0.0) {
        first_solution_time_ = now;
        first_solution_cost_ = node.cost;
      }
    }
  } else {
    // f_V's preferred order: smallest det Sigma_i compared at 1 % resolution (so that a crawl of
    // ever smaller gains, e.g. re-measuring a correlated neighbour, does not starve the target),
    // then the geodesic distance to the target, then J.
    const double bucket = std::floor(std::log(std::max(node.det, 1e-300)) / std::log(1.01));
    const int g = context_->distanceToTarget()[groups_[node.group].cell];
    heap_.push_back({bucket, g < 0 ? std::numeric_limits<int>::max() : g, node.cost, id});
    std::push_heap(heap_.begin(), heap_.end(), std::greater<HeapEntry>());
  }
  return id;
}

int InformationTree::pickPreferredNode() {
  while (!heap_.empty() && !isOpen(heap_.front().node)) {
    std::pop_heap(heap_.begin(), heap_.end(), std::greater<HeapEntry>());
    heap_.pop_back();
  }
  return heap_.empty() ? -1 : heap_.front().node;
}

int InformationTree::pickInput(const std::vector<int>& candidates, int cell) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::uint16_t allowed = allInputsMask();
  if (unit(rng_) >= p_u_) {
    // Uniform over U (a move that is invalid or already tried is a wasted iteration, which keeps
    // every input's probability non-zero as Theorem 1 requires).
    std::vector<int> inputs;
    for (int u = 0; u < 9; ++u)
      if (allowed >> u & 1) inputs.push_back(u);
    return inputs[std::uniform_int_distribution<std::size_t>(0, inputs.size() - 1)(rng_)];
  }
  // Greedy: the untried input that most decreases the geodesic distance to the sensing region;
  // ties by the distance to mu_i, then uniformly.
  std::uint16_t untried = 0;
  for (int c : candidates) untried |= static_cast<std::uint16_t>(~nodes_[c].tried & allowed);
  untried &= groups_[group_of_cell_[cell]].valid_inputs;
  if (!untried) return -1;
  const Lattice& lattice = context_->lattice();
  const auto& field = context_->distanceToTarget();
  long best_g = std::numeric_limits<long>::max();
  double best_d = std::numeric_limits<double>::infinity();
  std::vector<int> ties;
  for (int u = 0; u < 9; ++u) {
    if (!(untried >> u & 1)) continue;
    const int next = lattice.neighbour(cell, u);
    const long g = field[next] < 0 ? std::numeric_limits<long>::max() - 1 : field[next];
    const double d = std::round((lattice.position(next) - context_->targetMean()).norm() * 1e9);
    if (g < best_g || (g == best_g && d < best_d)) {
      best_g = g;
      best_d = d;
      ties.assign(1, u);
    } else if (g == best_g && d == best_d) {
      ties.push_back(u);
    }
  }
  return ties[std::uniform_int_distribution<std::size_t>(0, ties.size() - 1)(rng_)];
}

void InformationTree::expand(int node, int input) {
  nodes_[node].tried |= static_cast<std::uint16_t>(1u << input);
  const Node parent = nodes_[node];
  const int cell = groups_[parent.group].cell;
  if (!context_->lattice().isMoveFree(cell, input)) return;
  const int next = context_->lattice().neighbour(cell, input);
  Node child;
  child.parent = node;
  child.depth = parent.depth + 1;
  Eigen::MatrixXd joint;
  if (context_->blockPath()) {
    child.sigma = context_->stepBlock(next, parent.sigma);
  } else {
    joint = context_->stepComponent(next, joints_[parent.joint]);
    child.sigma = joint.topLeftCorner<2, 2>();
  }
  child.det = child.sigma.determinant();
  child.cost = parent.cost + child.det;
  child.solution = child.det <= context_->request().eps;
  if (best_ >= 0) {
    // Branch and bound before storing anything (not even a new group).
    const double bound = child.solution ? child.cost : context_->lowerBound(next, child.cost, child.det);
    if (bound >= bestCost() - kCostTolerance) return;
  }
  child.group = groupOf(next);
  addNode(child, context_->blockPath() ? nullptr : &joint);
}

ompl::base::PlannerStatus InformationTree::solve(const ompl::base::PlannerTerminationCondition& ptc) {
  checkValidity();
  clear();
  start_time_ = std::chrono::steady_clock::now();
  rng_.seed(seed_);
  if (!sampler_ || !nearest_) setup();
  if (!context_->infeasibility().empty()) {
    failure_ = context_->infeasibility();
    return ompl::base::PlannerStatus::ABORT;
  }
  group_of_cell_.assign(static_cast<std::size_t>(context_->lattice().cellCount()), -1);

  // Root: x(0) and Sigma after measuring there; J = det Sigma_i.
  Node root;
  const Eigen::MatrixXd root_joint = context_->rootCovariance();
  root.sigma = root_joint.topLeftCorner<2, 2>();
  root.det = root.sigma.determinant();
  root.cost = root.det;
  root.solution = root.det <= context_->request().eps;
  root.group = groupOf(context_->lattice().originIndex());
  addNode(root, context_->blockPath() ? nullptr : &root_joint);

  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ompl::base::State* sample = si_->allocState();
  std::vector<int> candidates;
  // The slow path stores a (2m x 2m) joint per node: cap its memory at about 512 MB.
  const double joint_bytes = 8.0 * std::pow(2.0 * static_cast<double>(context_->component().size()), 2.0);
  const std::size_t max_joints = static_cast<std::size_t>(std::max(1000.0, 512e6 / joint_bytes));
  bool memory_capped = false;
  while (best_ < 0 || !first_solution_) {
    if (iterations_ >= max_iterations_ || ptc()) break;
    if (!context_->blockPath() && joints_.size() >= max_joints) {
      memory_capped = true;
      break;
    }
    const int preferred = pickPreferredNode();
    if (preferred < 0) {
      exhausted_ = true;  // every node expanded, dominated or bounded: best_ is lattice-optimal
      break;
    }
    ++iterations_;
    progress_iterations_.store(iterations_);
    int group = -1;
    if (unit(rng_) < p_v_) {
      group = nodes_[preferred].group;
    } else {
      // Voronoi bias: the group nearest to a uniform sample of the workspace.
      sampler_->sampleUniform(sample);
      query_ = toVec2(sample);
      group = nearest_->nearest(-1);
    }
    candidates.clear();
    for (int m : groups_[group].members)
      if (isOpen(m) && m != preferred) candidates.push_back(m);
    std::sort(candidates.begin(), candidates.end(),
              [&](int a, int b) { return nodes_[a].cost < nodes_[b].cost || (nodes_[a].cost == nodes_[b].cost && a < b); });
    if (nodes_[preferred].group == group) candidates.insert(candidates.begin(), preferred);
    if (candidates.empty()) continue;
    const int input = pickInput(candidates, groups_[group].cell);
    if (input < 0) continue;
    int expanded = 0;
    for (int c : candidates) {
      if (group_cap_ > 0 && expanded >= group_cap_) break;
      if (nodes_[c].tried >> input & 1) continue;
      if (!isOpen(c)) continue;  // an earlier expansion may have tightened the bound
      expand(c, input);
      ++expanded;
    }
  }
  si_->freeState(sample);

  if (best_ < 0) {
    if (exhausted_) {
      failure_ = "information tree exhausted after " + std::to_string(iterations_) +
                 " iterations: no waypoint sequence on the lattice reaches det Sigma_i <= eps";
      return ompl::base::PlannerStatus::ABORT;
    }
    failure_ = std::string(memory_capped ? "node memory cap reached for the joint covariances of " +
                                               std::to_string(context_->component().size()) +
                                               " correlated objects"
                                         : "no solution within the budget") +
               " (" + std::to_string(iterations_) + " iterations, " + std::to_string(nodes_.size()) +
               " nodes); not proven infeasible";
    return ompl::base::PlannerStatus::TIMEOUT;
  }
  if (pdef_) {
    auto path = std::make_shared<ompl::geometric::PathGeometric>(si_);
    for (int id : bestPath()) path->append(groups_[nodes_[id].group].state);
    pdef_->addSolutionPath(path, false, 0.0, getName());
  }
  return ompl::base::PlannerStatus::EXACT_SOLUTION;
}

std::vector<int> InformationTree::bestPath() const { return detail::pathTo(nodes_, best_); }

void InformationTree::getPlannerData(ompl::base::PlannerData& data) const {
  ompl::base::Planner::getPlannerData(data);
  // One state per node: a group's state is shared by its nodes.
  detail::addTree(
      data, *si_, nodes_, best_, export_states_,
      [this](std::size_t id, ompl::base::State* state) { si_->copyState(state, groups_[nodes_[id].group].state); },
      [this](std::size_t id) { return nodes_[id].solution; });
}

void InformationTree::exportCsv(std::ostream& out) const {
  out << "id,parent,x,y,depth,cost,det_sigma,solution\n" << std::setprecision(12);
  for (std::size_t id = 0; id < nodes_.size(); ++id) {
    const Node& n = nodes_[id];
    const Vec2 w = context_->lattice().position(groups_[n.group].cell);
    out << id << ',' << n.parent << ',' << w.x() << ',' << w.y() << ',' << n.depth << ',' << n.cost << ','
        << n.det << ',' << (n.solution ? 1 : 0) << '\n';
  }
}

void InformationTree::exportJson(std::ostream& out) const {
  nlohmann::json json;
  std::map<std::string, std::string> values;
  params().getParams(values);
  json["parameters"] = values;
  json["eps"] = context_->request().eps;
  nlohmann::json nodes = nlohmann::json::array();
  for (std::size_t id = 0; id < nodes_.size(); ++id) {
    const Node& n = nodes_[id];
    const Vec2 w = context_->lattice().position(groups_[n.group].cell);
    nodes.push_back({{"id", id}, {"parent", n.parent}, {"x", w.x()}, {"y", w.y()}, {"depth", n.depth},
                     {"cost", n.cost}, {"det_sigma", n.det},
                     {"sigma", {n.sigma(0, 0), n.sigma(0, 1), n.sigma(1, 0), n.sigma(1, 1)}},
                     {"solution", n.solution}});
  }
  json["nodes"] = std::move(nodes);
  json["best"] = bestPath();
  out << json.dump(1) << "\n";
}

void InformationTree::exportGraphML(std::ostream& out) const {
  ompl::base::PlannerData data(si_);
  getPlannerData(data);
  data.printGraphML(out);
}

}  // namespace rimp::informative

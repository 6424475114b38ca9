#include "rimp/informative/planning_context.hpp"

#include "rimp/plan/sensor_model.hpp"

#include "rimp/estimation/spd.hpp"

#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <algorithm>
#include <deque>
#include <limits>
#include <stdexcept>

namespace rimp::informative {

// ---- Lattice ---------------------------------------------------------------------------

const std::array<std::array<int, 2>, 9> Lattice::kInputs{
    {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}, {0, 0}}};

Lattice::Lattice(const Vec2& origin, double step, const Vec2& lower, const Vec2& upper,
                 ompl::base::SpaceInformationPtr si, bool check_segments)
    : origin_(origin), step_(step), si_(std::move(si)), check_segments_(check_segments) {
  imin_ = static_cast<int>(std::ceil((lower.x() - origin.x()) / step - 1e-9));
  jmin_ = static_cast<int>(std::ceil((lower.y() - origin.y()) / step - 1e-9));
  const int imax = static_cast<int>(std::floor((upper.x() - origin.x()) / step + 1e-9));
  const int jmax = static_cast<int>(std::floor((upper.y() - origin.y()) / step + 1e-9));
  nx_ = std::max(0, imax - imin_ + 1);
  ny_ = std::max(0, jmax - jmin_ + 1);
  free_.assign(static_cast<std::size_t>(cellCount()), -1);
  moves_.assign(static_cast<std::size_t>(cellCount()) * kInputs.size(), -1);
  scratch_a_ = si_->allocState();
  scratch_b_ = si_->allocState();
}

Lattice::~Lattice() {
  si_->freeState(scratch_a_);
  si_->freeState(scratch_b_);
}

int Lattice::indexOf(int i, int j) const {
  const int a = i - imin_;
  const int b = j - jmin_;
  if (a < 0 || b < 0 || a >= nx_ || b >= ny_) return -1;
  return a * ny_ + b;
}

Vec2 Lattice::position(int index) const {
  const int i = index / ny_ + imin_;
  const int j = index % ny_ + jmin_;
  return origin_ + step_ * Vec2(i, j);
}

int Lattice::neighbour(int index, int input) const {
  const int i = index / ny_ + imin_ + kInputs[input][0];
  const int j = index % ny_ + jmin_ + kInputs[input][1];
  return indexOf(i, j);
}

int Lattice::nearestIndex(const Vec2& point) const {
  const Vec2 q = (point - origin_) / step_;
  const int i = std::clamp(static_cast<int>(std::lround(q.x())), imin_, imin_ + nx_ - 1);
  const int j = std::clamp(static_cast<int>(std::lround(q.y())), jmin_, jmin_ + ny_ - 1);
  return indexOf(i, j);
}

bool Lattice::isFree(int index) const {
  signed char& known = free_[static_cast<std::size_t>(index)];
  if (known < 0) {
    fromVec2(position(index), scratch_a_);
    known = si_->isValid(scratch_a_) ? 1 : 0;
  }
  return known == 1;
}

bool Lattice::isMoveFree(int index, int input) const {
  signed char& known = moves_[static_cast<std::size_t>(index) * kInputs.size() + input];
  if (known < 0) {
    const int next = neighbour(index, input);
    bool free = next >= 0 && isFree(index) && isFree(next);
    if (free && check_segments_ && input != kStay) {
      fromVec2(position(index), scratch_a_);
      fromVec2(position(next), scratch_b_);
      free = si_->checkMotion(scratch_a_, scratch_b_);
    }
    known = free ? 1 : 0;
    // Moves are symmetric: store the reverse too.
    if (next >= 0 && input != kStay)
      moves_[static_cast<std::size_t>(next) * kInputs.size() + (input + 4) % 8] = known;
  }
  return known == 1;
}

std::vector<int> Lattice::distanceField(const std::vector<int>& sources) const {
  std::vector<int> distance(static_cast<std::size_t>(cellCount()), -1);
  std::deque<int> queue;
  for (int s : sources)
    if (s >= 0 && distance[s] < 0 && isFree(s)) {
      distance[s] = 0;
      queue.push_back(s);
    }
  while (!queue.empty()) {
    const int cell = queue.front();
    queue.pop_front();
    for (int u = 0; u < kMoves; ++u) {
      if (!isMoveFree(cell, u)) continue;
      const int next = neighbour(cell, u);
      if (distance[next] >= 0) continue;
      distance[next] = distance[cell] + 1;
      queue.push_back(next);
    }
  }
  return distance;
}

// ---- PlanningContext -------------------------------------------------------------------

PlanningContext::PlanningContext(const PlanRequest& request)
    : PlanningContext(request, std::make_shared<CollisionMap>(request.map)) {}

PlanningContext::PlanningContext(const PlanRequest& request, std::shared_ptr<CollisionMap> map)
    : request_(request), collision_(std::move(map)) {

  auto space = std::make_shared<ompl::base::RealVectorStateSpace>(2);
  const auto [lower, upper] = geometry::boundingBox(request_.map.boundary);
  ompl::base::RealVectorBounds bounds(2);
  bounds.setLow(0, lower.x());
  bounds.setLow(1, lower.y());
  bounds.setHigh(0, upper.x());
  bounds.setHigh(1, upper.y());
  space->setBounds(bounds);
  si_ = std::make_shared<ompl::base::SpaceInformation>(space);
  si_->setStateValidityChecker(std::make_shared<DiskValidityChecker>(si_, collision_, request_.robot_radius));
  si_->setMotionValidator(std::make_shared<SweptDiskMotionValidator>(si_, collision_, request_.robot_radius));
  // Resolution as a fraction of the space extent (used only by OMPL-side helpers; our motion
  // validator is exact).
  si_->setStateValidityCheckingResolution(0.005);
  si_->setup();

  if (!collision_->isDiskFree(request_.start.position, request_.robot_radius))
    throw std::invalid_argument("start " + geometry::toString(request_.start.position) +
                                " is in collision: the robot's disk (radius " +
                                std::to_string(request_.robot_radius) +
                                ") leaves the boundary or touches an obstacle");

  std::vector<Vec2> means;
  for (std::size_t k = 0; k < request_.objects.size(); ++k) {
    means.push_back(feasibleMean(request_.objects[k]));
    if (request_.objects[k].id == request_.object_id) target_ = static_cast<int>(k);
  }
  prior_mean_ = request_.objects[target_].mean;
  target_mean_ = means[static_cast<std::size_t>(target_)];
  target_radius_ = request_.objects[target_].radius;

  // The sensor model of rimp/plan/sensor_model.hpp: the executor evaluates the same one.
  const plan::SensorModel sensor(request_.sensor, request_.map);
  riccati_ = std::make_unique<estimation::RiccatiMap>(sensor.camera(), sensor.map(), means);

  // The component: objects coupled to the target through non-zero cross-covariances
  // (transitively). Outside it, measurements cannot change the target's marginal.
  component_ = {target_};
  if (request_.joint_covariance) {
    const Eigen::MatrixXd& joint = *request_.joint_covariance;
    const int n = static_cast<int>(request_.objects.size());
    std::vector<bool> in(static_cast<std::size_t>(n), false);
    in[target_] = true;
    for (std::size_t head = 0; head < component_.size(); ++head)
      for (int j = 0; j < n; ++j)
        if (!in[j] && joint.block(2 * component_[head], 2 * j, 2, 2).cwiseAbs().maxCoeff() > 0.0) {
          in[j] = true;
          component_.push_back(j);
        }
  }
  const Eigen::Index m = static_cast<Eigen::Index>(component_.size());
  component_prior_ = Eigen::MatrixXd::Zero(2 * m, 2 * m);
  for (Eigen::Index a = 0; a < m; ++a)
    for (Eigen::Index b = 0; b < m; ++b)
      component_prior_.block(2 * a, 2 * b, 2, 2) =
          request_.joint_covariance
              ? Eigen::MatrixXd(request_.joint_covariance->block(2 * component_[a], 2 * component_[b], 2, 2))
              : (a == b ? Eigen::MatrixXd(request_.objects[component_[a]].covariance) : Eigen::MatrixXd::Zero(2, 2));

  // The lattice of step d; when its sensing region is empty or cut off from the start, the
  // lattice of half the step, down to min_step. A passage narrower than d + 2r (a doorway) holds
  // a row or column of a lattice of step d only by luck of where x(0) puts it; halving the step
  // finds every passage at least min_step wider than the robot's disk, while a map the coarse
  // lattice serves keeps its cheaper tree.
  for (double step = request_.params.step;; step /= 2.0) {
    lattice_ = std::make_unique<Lattice>(request_.start.position, step, lower, upper, si_,
                                         request_.params.check_segments);
    noise_known_.assign(static_cast<std::size_t>(lattice_->cellCount()), 0);
    noise_.assign(static_cast<std::size_t>(lattice_->cellCount()), std::nullopt);
    region_.clear();
    field_.clear();
    target_field_.clear();
    infeasibility_.clear();
    const bool reached = computeRegionAndField();
    if (reached || step / 2.0 < request_.params.min_step - 1e-12) break;
    refinements_++;
  }
  if (!infeasibility_.empty() && refinements_ > 0)
    infeasibility_ += " (on lattices of step " + std::to_string(request_.params.step) + " down to " +
                      std::to_string(lattice_->step()) + " m)";
}

PlanningContext::~PlanningContext() = default;

bool PlanningContext::insideObstacle(const Vec2& p) const {
  const PlanningMap& map = request_.map;
  if (!geometry::contains(map.boundary, p)) return true;
  // Polygons only: the disks are mostly other objects' beliefs, uncertain themselves (overlapping
  // priors are a case for the filter, not a place the object cannot be).
  for (const Polygon& polygon : map.polygons)
    if (geometry::contains(polygon, p)) return true;
  return false;
}

Vec2 PlanningContext::feasibleMean(const PriorObject& object) const {
  // A mean inside a wall (a prior drawn across it) is where the object cannot be, and no
  // viewpoint sees it: every line of sight ends in the wall, so the sensing region would be
  // empty. The planner looks instead at the most probable place the object fits: the point of
  // least Mahalanobis distance where its disk is free, searched on ellipses of the prior around
  // the mean (in steps of kSigmaStep standard deviations, kAngles points each) out to
  // feasible_mean_sigmas. The prior itself is unchanged (mu_offline stays the prior mean).
  constexpr double kSigmaStep = 0.05;
  constexpr int kAngles = 360;
  if (!insideObstacle(object.mean)) return object.mean;
  const Eigen::LLT<Eigen::Matrix2d> llt(object.covariance);
  if (llt.info() != Eigen::Success) return object.mean;
  const Eigen::Matrix2d L = llt.matrixL();
  for (double m = kSigmaStep; m <= request_.params.feasible_mean_sigmas + 1e-9; m += kSigmaStep) {
    std::optional<Vec2> best;
    double best_distance = std::numeric_limits<double>::infinity();
    for (int k = 0; k < kAngles; ++k) {
      const double angle = 2.0 * M_PI * k / kAngles;
      const Vec2 p = object.mean + m * (L * Vec2(std::cos(angle), std::sin(angle)));
      if (!geometry::contains(request_.map.boundary, p) || !collision_->isDiskFree(p, object.radius)) continue;
      // On one ellipse every point is equally probable: the nearest in metres breaks the tie.
      const double d = (p - object.mean).norm();
      if (d < best_distance) {
        best_distance = d;
        best = p;
      }
    }
    if (best) return *best;
  }
  return object.mean;
}

Pose2 PlanningContext::measurementPose(int index) const {
  return plan::measurementPose(lattice_->position(index), target_mean_);
}

Eigen::Matrix2d PlanningContext::stepBlock(int index, const Eigen::Matrix2d& sigma) const {
  if (!noise_known_[index]) {
    noise_[index] = riccati_->noiseOf(measurementPose(index), target_);
    noise_known_[index] = 1;
  }
  Eigen::Matrix2d updated = sigma;
  if (noise_[index])
    estimation::josephUpdate(updated, estimation::CameraModel::measurementMatrix(measurementPose(index).psi),
                             *noise_[index]);
  return updated;
}

Eigen::MatrixXd PlanningContext::stepComponent(int index, const Eigen::MatrixXd& sigma) const {
  return riccati_->applySubset(measurementPose(index), component_, sigma);
}

Eigen::MatrixXd PlanningContext::rootCovariance() const {
  return riccati_->applySubset(plan::measurementPose(request_.start.position, target_mean_), component_,
                               component_prior_);
}

double PlanningContext::lowerBound(int cell, double cost, double det) const {
  const int g = field_[static_cast<std::size_t>(cell)];
  if (g < 0) return std::numeric_limits<double>::infinity();
  return blockPath() ? cost + std::max(0, g - 1) * det : cost;
}

bool PlanningContext::computeRegionAndField() {
  const estimation::CameraModel& camera = riccati_->camera();
  std::vector<int> target_region;
  for (int index = 0; index < lattice_->cellCount(); ++index) {
    const Vec2 w = lattice_->position(index);
    bool sees = false;
    for (int object : component_) {
      const Vec2& mean = riccati_->means()[object];
      if (!camera.inRange(w, mean) || !lattice_->isFree(index)) continue;
      // A line of sight the clearance field certifies needs no exact test (most of them).
      const Pose2 pose = measurementPose(index);
      if (camera.inFieldOfView(pose, mean) &&
          (collision_->certifySegment(w, mean, 0.0) > 0 || estimation::isSegmentFree(riccati_->map(), w, mean))) {
        sees = true;
        if (object == target_) target_region.push_back(index);
        if (component_.size() == 1 || object == target_) break;
      }
    }
    if (sees) region_.push_back(index);
  }
  field_ = lattice_->distanceField(region_);
  if (component_.size() > 1) target_field_ = lattice_->distanceField(target_region);

  const std::string object = "object " + std::to_string(request_.object_id);
  if (region_.empty()) {
    infeasibility_ = "sensing region of " + object + " is empty: no free lattice cell within range " +
                     std::to_string(camera.range) + " m of mu_i " + geometry::toString(target_mean_) +
                     " with a free line of sight";
    return false;
  }
  if (field_[lattice_->originIndex()] < 0) {
    infeasibility_ = "sensing region of " + object + " (" + std::to_string(region_.size()) +
                     " cells) is not reachable from the start " +
                     geometry::toString(request_.start.position);
    return false;
  }
  if (!hasFreeGraspPoint()) {
    infeasibility_ = "no collision-free grasp point on the circle of radius r + rho_i = " +
                     std::to_string(request_.robot_radius + target_radius_) + " around mu_i " +
                     geometry::toString(target_mean_);
  }
  return true;
}

std::optional<Vec2> PlanningContext::graspPoint(const Vec2& from) const {
  constexpr int kSamples = 360;
  const double radius = request_.robot_radius + target_radius_;
  std::vector<std::pair<double, Vec2>> free_points;
  for (int k = 0; k < kSamples; ++k) {
    const double angle = 2.0 * M_PI * k / kSamples;
    const Vec2 point = target_mean_ + radius * Vec2(std::cos(angle), std::sin(angle));
    if (collision_->isDiskFree(point, request_.robot_radius)) free_points.emplace_back((point - from).norm(), point);
  }
  if (free_points.empty()) return std::nullopt;
  std::sort(free_points.begin(), free_points.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [distance, point] : free_points)
    if (collision_->isSweptDiskFree(from, point, request_.robot_radius)) return point;
  return free_points.front().second;
}

bool PlanningContext::hasFreeGraspPoint() const {
  constexpr int kSamples = 360;
  const double radius = request_.robot_radius + target_radius_;
  for (int k = 0; k < kSamples; ++k) {
    const double angle = 2.0 * M_PI * k / kSamples;
    if (collision_->isDiskFree(target_mean_ + radius * Vec2(std::cos(angle), std::sin(angle)),
                               request_.robot_radius))
      return true;
  }
  return false;
}

}  // namespace rimp::informative

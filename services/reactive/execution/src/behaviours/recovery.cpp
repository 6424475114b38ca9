#include "rimp/reactive/behaviours/recovery.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

namespace rimp::reactive {

void BackUp::start(const ExecutionContext& ctx, const StepInput& in, double distance) {
  from_ = in.pose.position;
  distance_ = distance;
  target_ = in.pose.position -
            (distance + ctx.knowledge.controller.goal_tolerance) * Vec2(std::cos(in.pose.psi), std::sin(in.pose.psi));
  start_time_ = in.time;
}

bool BackUp::startIfPressed(const ExecutionContext& ctx, const StepInput& in) {
  if (!in.scan) return false;
  double nearest = std::numeric_limits<double>::infinity();
  for (double rj : in.scan->ranges)
    if (std::isfinite(rj) && rj > in.scan->range_cutoff) nearest = std::min(nearest, rj);
  if (nearest > ctx.robotRadius() + ctx.params.recovery_trigger_gap) return false;  // not pressed against anything
  start(ctx, in, ctx.params.recovery_distance);
  spdlog::info("reactive: stalled {:.3f} m from an obstacle at {}: reverse law towards {}", nearest - ctx.robotRadius(),
               geometry::toString(in.pose.position), geometry::toString(target_));
  return true;
}

BackUp::State BackUp::step(const ExecutionContext& ctx, const StepInput& in, StepOutput& out) {
  if (!from_) return State::Idle;
  const double moved = (in.pose.position - *from_).norm();
  if (moved < distance_ && in.time - start_time_ < ctx.params.retreat_time) {
    // Carrying (the recovery ladder's back offs), the reverse drive is the carrying law's, whose
    // safety filter guards the object's disk too; the bare robot's law turned the pair in place
    // and swung the object into a pillar beside it (generated rooms seed 2011).
    std::optional<double> carried;
    if (in.held_object != 0)
      if (const auto* b = ctx.belief(in.held_object)) carried = b->radius;
    const Command c = ctx.lawStep(in, out, target_, DriveMode::kReverse, carried);
    if (c.status == CommandStatus::kMoving) return State::Running;
  }
  from_.reset();
  return State::Finished;
}

}  // namespace rimp::reactive

namespace rimp::reactive {

const char* toString(CarryRecovery::Rung rung) {
  switch (rung) {
    case CarryRecovery::Rung::BackOff: return "back off";
    case CarryRecovery::Rung::Reroute: return "another route";
    case CarryRecovery::Rung::Regrasp: return "set down and grasp again from another side";
  }
  return "?";
}

std::optional<CarryRecovery::Rung> CarryRecovery::take(const ExecutionContext& ctx) {
  const auto& P = ctx.params;
  const int budget[3] = {P.recovery_backoffs, P.recovery_reroutes, P.recovery_regrasps};
  for (int k = 0; k < 3; ++k) {
    if (used_[k] >= budget[k]) continue;
    ++used_[k];
    const auto rung = static_cast<Rung>(k);
    log_.back() += std::string(": ") + toString(rung);
    return rung;
  }
  log_.back() += ": no rung left";
  return std::nullopt;
}

std::optional<CarryRecovery::Rung> CarryRecovery::next(const ExecutionContext& ctx, const Stall& s) {
  char text[256];
  std::snprintf(text, sizeof text, "stall %d with the robot at %s, the object at %s (%.2f m from %s) for %.0f s",
                stalls() + 1, geometry::toString(s.robot).c_str(), geometry::toString(s.carried).c_str(),
                (s.carried - s.target).norm(), geometry::toString(s.target).c_str(), s.idle);
  log_.emplace_back(text);
  return take(ctx);
}

std::optional<CarryRecovery::Rung> CarryRecovery::skip(const ExecutionContext& ctx, const std::string& why) {
  log_.back() += " (not possible: " + why + ")";
  return take(ctx);
}

void CarryRecovery::note(const std::string& what) {
  if (!log_.empty()) log_.back() += " (" + what + ")";
}

std::string CarryRecovery::tried() const {
  std::string all;
  for (const auto& l : log_) all += (all.empty() ? "" : "; ") + l;
  return all.empty() ? "nothing" : all;
}

std::optional<ExecutionContext::Avoid> rerouteAround(ExecutionContext& ctx, const CarryRecovery::Stall& s,
                                                     const Vec2& body, double body_radius, int object) {
  const auto& P = ctx.params;
  // The target must stay reachable: the spot ends body_radius short of it.
  const double radius = std::min(P.recovery_avoid_radius, (s.target - s.carried).norm() - body_radius);
  if (radius < P.corridor_cell) return std::nullopt;
  const ExecutionContext::Avoid a{s.carried, radius};
  ctx.avoid.push_back(a);  // the search with the spot added; the caller adds it for good
  bool found = false;
  ctx.corridor(body, s.target, body_radius, object, found);
  ctx.avoid.pop_back();
  if (!found) return std::nullopt;
  return a;
}

bool roomBehind(const ExecutionContext& ctx, const geometry::Pose2& pose, double distance, int ignore_object) {
  const Vec2 back = -Vec2(std::cos(pose.psi), std::sin(pose.psi));
  const double step = std::max(1e-3, ctx.params.corridor_cell);
  for (double s = step; s <= distance + 1e-9; s += step)
    if (!ctx.freeForDisk(pose.position + s * back, ctx.robotRadius() + ctx.params.recovery_trigger_gap, ignore_object))
      return false;
  return true;
}

std::optional<std::string> whyNotSetDown(const ExecutionContext& ctx, int object, const Vec2& centre) {
  const ObjectBeliefState* b = ctx.belief(object);
  if (b == nullptr) return "object " + std::to_string(object) + " does not exist";
  // The held object's own returns are explained by its belief, so the map's clearance query sees
  // only what lies around it.
  if (!ctx.freeForDisk(centre, b->radius + ctx.params.regrasp_clearance, object))
    return "its disk at " + geometry::toString(centre) + " does not clear the obstacles by " +
           std::to_string(ctx.params.regrasp_clearance) + " m";
  for (const auto& region : ctx.knowledge.regions)
    if (geometry::signedDistance(region.polygon, centre) < b->radius)
      return "it would stand in region " + region.name;
  return std::nullopt;
}

std::vector<Vec2> heldSide(const ExecutionContext& ctx, int object, const Vec2& centre, const Vec2& robot) {
  const ObjectBeliefState* b = ctx.belief(object);
  if (b == nullptr) return {};
  const auto& P = ctx.params;
  const double ring = ctx.robotRadius() + b->radius + P.approach_margin;
  const Vec2 d = robot - centre;
  const double side = std::atan2(d.y(), d.x());
  // Points on the ring every failed_approach_radius (graspPoint excludes candidates within that
  // of any of them), so the arc within regrasp_turn of the held side is excluded whole.
  const double step = std::max(1e-3, std::min(P.failed_approach_radius / ring, P.regrasp_turn));
  std::vector<Vec2> points;
  for (double a = -P.regrasp_turn; a <= P.regrasp_turn + 1e-9; a += step)
    points.push_back(centre + ring * Vec2(std::cos(side + a), std::sin(side + a)));
  return points;
}

}  // namespace rimp::reactive

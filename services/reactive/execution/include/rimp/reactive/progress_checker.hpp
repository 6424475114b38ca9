// "No progress for T s" (Nav2's progress checker shape: check, reset). Progress is measured as
// the decrease of a distance still to go (the remaining length of a guide path, or the straight
// distance to the target), not as displacement: a body circling its target makes no progress.
//
// A route change for the same goal (the guide's new path, a new leg after a rung of the recovery
// ladder or after Fix mode) is not a new start: it is judged against the best remaining distance
// to the goal reached since reset() (issue 10: a robot that rerouted again and again had its
// clock restarted each time and never stalled, looping until the time limit). A route that
// lengthens what remains, or a new leg, may take a fresh baseline at most `max_reroutes` times
// between two real gains on that best; after that only beating it counts, so the stall comes
// and the caller escalates.
#pragma once

#include "rimp/geometry/polygon.hpp"

#include <cstdio>
#include <optional>
#include <string>

namespace rimp::reactive {

class ProgressChecker {
 public:
  /// Stalled when the measure has not decreased by min_progress [m] for stall_time [s].
  /// law_stop_time [s]: lawStopped() reports a stall once the law has been stopped this long.
  ProgressChecker(double min_progress, double stall_time, int max_reroutes = 0, double law_stop_time = 0.0)
      : min_progress_(min_progress), stall_time_(stall_time), max_reroutes_(max_reroutes),
        law_stop_time_(law_stop_time) {}

  /// A new goal from `now`: the clock restarts, nothing is measured yet, every reroute is free.
  void reset(double now, std::optional<geometry::Vec2> goal = std::nullopt) {
    best_ = goal_best_ = kNone;
    since_ = now;
    reroutes_ = 0;
    goal_ = goal;
    stopped_since_.reset();
  }
  /// The goal moved while the leg goes on (the grasp point chosen anew on the way): measured
  /// anew against `measure` with every reroute free, the clock kept so a body that is stuck
  /// still stalls. No effect on the clock before a first check.
  void retarget(double measure, const geometry::Vec2& goal) {
    goal_ = goal;
    reroutes_ = 0;
    if (best_ == kNone) return;
    best_ = goal_best_ = measure;
  }
  /// The goal reset() or retarget() was given, if any.
  const std::optional<geometry::Vec2>& goal() const { return goal_; }
  /// The measure changed meaning (a new path for the same goal, possibly longer): a longer one
  /// is the new baseline while reroutes are left, the clock keeps running so a body that is
  /// stuck still stalls. No effect before a first check.
  void rebase(double measure) {
    if (best_ == kNone) return;
    if (measure <= best_ + min_progress_) return;  // not longer: the old baseline stands
    if (takeReroute()) best_ = measure;
  }
  /// A new leg towards the same goal from `now` (after a back off, a regrasp, Fix mode): a fresh
  /// baseline and clock while reroutes are left; otherwise the leg has to beat the best so far
  /// within what is left of the old clock.
  void newLeg(double measure, double now) {
    if (best_ == kNone) {
      since_ = now;
      return;
    }
    if (takeReroute()) {
      best_ = measure;
      since_ = now;
    }
  }
  /// Records `measure` at `now`; true when it has not improved by min_progress for stall_time.
  bool check(double measure, double now) {
    if (goal_best_ == kNone || measure < goal_best_ - min_progress_) {
      goal_best_ = measure;
      reroutes_ = 0;  // a real gain towards the goal: reroutes are free again
    }
    if (best_ == kNone || measure < best_ - min_progress_) {
      best_ = measure;
      since_ = now;
    }
    return now - since_ > stall_time_;
  }
  /// The law's own stop (CommandStatus kBlocked or kInsideObstacle) this step, or not: true once
  /// it has been stopped without a break for law_stop_time. A law that stops for a step and then
  /// moves on (a return at the contact tolerance, a sensed point carved by the next scan) is not
  /// stalled; one that stays stopped is, well before stall_time.
  bool lawStopped(bool stopped, double now) {
    if (!stopped) {
      stopped_since_.reset();
      return false;
    }
    if (!stopped_since_) stopped_since_ = now;
    return now - *stopped_since_ >= law_stop_time_;
  }
  /// Seconds the law has been stopped without a break (0 when it is moving).
  double stoppedFor(double now) const { return stopped_since_ ? now - *stopped_since_ : 0.0; }
  /// Whether the law was stopped at the last lawStopped().
  bool lawIsStopped() const { return stopped_since_.has_value(); }
  double stallTime() const { return stall_time_; }
  /// Seconds since the last progress (or the reset).
  double idle(double now) const { return now - since_; }
  /// What made the last stall, for the logs and the failure's evidence: the law's own stop
  /// (law_stop_time, long before stall_time) or no progress.
  std::string stallCause(double now) const {
    char why[96];
    if (stopped_since_ && now - *stopped_since_ >= law_stop_time_)
      std::snprintf(why, sizeof why, "the control law stopped for %.1f s", now - *stopped_since_);
    else
      std::snprintf(why, sizeof why, "no progress for %.0f s", idle(now));
    return why;
  }
  /// Fresh baselines taken since the last gain on the best remaining distance.
  int reroutes() const { return reroutes_; }

 private:
  bool takeReroute() {
    if (reroutes_ >= max_reroutes_) return false;
    ++reroutes_;
    return true;
  }
  static constexpr double kNone = 1e300;
  double min_progress_;
  double stall_time_;
  int max_reroutes_;
  double best_{kNone};       // baseline of the current route
  double goal_best_{kNone};  // best remaining distance to the goal since reset()
  double since_{0.0};
  int reroutes_{0};
  double law_stop_time_;
  std::optional<double> stopped_since_;
  std::optional<geometry::Vec2> goal_;
};

}  // namespace rimp::reactive

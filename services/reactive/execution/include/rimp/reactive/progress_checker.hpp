// "No progress for T s" (Nav2's progress checker shape: check, reset). Progress is measured as
// the decrease of a distance still to go (the remaining length of a guide path, or the straight
// distance to the target), not as displacement: a body circling its target makes no progress.
#pragma once

namespace rimp::reactive {

class ProgressChecker {
 public:
  /// Stalled when the measure has not decreased by min_progress [m] for stall_time [s].
  ProgressChecker(double min_progress, double stall_time) : min_progress_(min_progress), stall_time_(stall_time) {}

  /// A new leg starts at `now`: the clock restarts, nothing is measured yet.
  void reset(double now) {
    best_ = kNone;
    since_ = now;
  }
  /// The measure changed meaning (a new path, possibly longer): compare anew against `measure`,
  /// keep the clock running so a body that is stuck still stalls. No effect before a first check.
  void rebase(double measure) {
    if (best_ != kNone) best_ = measure;
  }
  /// Records `measure` at `now`; true when it has not improved by min_progress for stall_time.
  bool check(double measure, double now) {
    if (best_ == kNone || measure < best_ - min_progress_) {
      best_ = measure;
      since_ = now;
    }
    return now - since_ > stall_time_;
  }
  double stallTime() const { return stall_time_; }
  /// Seconds since the last progress (or the reset).
  double idle(double now) const { return now - since_; }

 private:
  static constexpr double kNone = 1e300;
  double min_progress_;
  double stall_time_;
  double best_{kNone};
  double since_{0.0};
};

}  // namespace rimp::reactive

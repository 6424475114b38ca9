// The progress line of `rimp monitor`, apart from DDS so it can be tested alone.
#pragma once

#include <cstddef>
#include <map>
#include <string>

namespace rimp::cli {

struct ProgressState {
  double sim_time{0.0};
  std::string action{"-"};  ///< TaskStatus.current_action, "-" when none
  long distance{-1};        ///< d_F of the current automaton state
  int target{0};            ///< object of the current action, 0 before the first action
  struct Belief {
    double det{0.0};
    bool held{false};       ///< in the gripper: its covariance is pinned, not measured
  };
  std::map<int, Belief> beliefs;  ///< by object id, from ObjectBelief: only objects that exist
  std::size_t replans{0};
};

/// "t =  12.30 s | GraspObject(1) | d_F   2 | det Sigma_1 3.2e-03 | replans 1". The det field
/// shows the current action's object only once a belief of it has arrived, and "held" instead of
/// the pinned covariance while it is carried.
std::string progressLine(const ProgressState& state);

/// Passes a line only when it differs from the last one passed: one line per change.
class ChangedLines {
 public:
  bool changed(const std::string& line) {
    if (line == last_) return false;
    last_ = line;
    return true;
  }

 private:
  std::string last_;
};

}  // namespace rimp::cli

// The symbolic controller of the paper (Section III) without DDS: the task automaton pruned to
// one action per step, its product with the gripper automaton, the distance d_F to the accepting
// states on feasible cycles, next-state choice with a geometric tie-break, and the three-level
// fallback (another action for the same edge, another next state, "cannot be accomplished").
#pragma once

#include "rimp/symbolic/buchi.hpp"
#include "rimp/symbolic/ltl.hpp"
#include "rimp/symbolic/translator.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

namespace rimp::symbolic {

/// One action the controller may command: an automaton atom, read as an action predicate when
/// it is one (grasp_<i>, release_<i>_<region>).
struct CandidateAction {
  std::string predicate;                 ///< atom name, e.g. "release_1_r2"
  std::optional<ActionPredicate> action;  ///< GraspObject / ReleaseObject, when the atom is one
  int to_distance{0};                    ///< d_F of the state the action leads to
};

/// Geometric tie-break supplied by the caller (distance from the robot to the object's mean, or
/// the planner's expected cost). Lower is preferred.
using ActionCost = std::function<double(const CandidateAction&)>;

struct ControllerOptions {
  bool gripper{true};                   ///< product with the gripper automaton {empty, holding i}
  bool clear_blocks_on_progress{true};  ///< a success clears the temporary blocks
  int explain_steps{64};                ///< bound of the nominal sequence in explain()
  int max_states{kDefaultMaxStates};    ///< fromTask: the translation's state limit (StateLimitError)
  /// A blocked (state, action, next state) is unblocked and sent again at most this many times
  /// (after the world changed since its failed attempt began, or after other progress); once it
  /// failed max_retries + 1 times it stays blocked (the scenario's executor.action_retries).
  int max_retries{2};
};

enum class DecisionKind {
  Command,       ///< send `action`
  Accomplished,  ///< the task is done (an accepting state with an idle self-loop)
  Infeasible,    ///< no action sequence satisfies the task with the current blocks
};

struct Decision {
  DecisionKind kind{DecisionKind::Infeasible};
  CandidateAction action;  ///< when Command
  int fallback_level{0};   ///< 0 nominal, 1 another action for the failed edge, 2 another next state
  int distance{-1};        ///< d_F of the current state (-1 = infinite)
  int next_distance{-1};   ///< d_F of the chosen next state
  int automaton_from{-1}, automaton_to{-1};  ///< Büchi states of the chosen edge
  int idle_before{0};      ///< idle (∅) steps the run takes before the action (free moves)
  std::string message;     ///< Infeasible: names the blocked actions
  std::string retried;     ///< Command: the blocked actions unblocked for it (a retry), with why
};

/// A blocked (state, action, next state) triple in restart-stable ids: Büchi state and held
/// object (0 = gripper empty) on both ends.
struct BlockedAction {
  int from_state{0}, from_holding{0}, to_state{0}, to_holding{0};
  std::string predicate;
  bool operator<(const BlockedAction& o) const {
    return std::tie(from_state, from_holding, to_state, to_holding, predicate) <
           std::tie(o.from_state, o.from_holding, o.to_state, o.to_holding, o.predicate);
  }
  bool operator==(const BlockedAction& o) const { return !(*this < o) && !(o < *this); }
};

/// The command sent and not yet answered, in restart-stable ids: the product states it starts
/// from, leaves by (after idle moves) and reaches, and its predicate.
struct PendingAction {
  int from_state{0}, from_holding{0}, via_state{0}, via_holding{0}, to_state{0}, to_holding{0};
  std::string predicate;
};

/// What survives a restart: the automaton state, the held object, the blocks and the command
/// in flight (so a result that arrives while the controller is down can still be applied).
/// How often one (state, action, next state) failed, and the world epoch its last failed
/// attempt started at (a retry needs a later one).
struct FailureCount {
  BlockedAction action;
  int failures{0};
  std::uint64_t epoch{0};
};

struct ControllerState {
  int automaton_state{0};
  int holding{0};  ///< object id in the gripper, 0 = empty
  std::vector<BlockedAction> blocks;
  std::vector<FailureCount> failures;  ///< the retry counters
  std::uint64_t epoch{0};              ///< world changes seen (onWorldChange)
  std::optional<PendingAction> pending;
  std::string serialize() const;                          ///< one line per item, text
  static ControllerState parse(const std::string& text);  ///< throws std::invalid_argument
};

struct Explanation {
  int automaton_states{0};
  std::size_t automaton_edges{0};
  int pruned_states{0};            ///< states reachable over one-action edges
  std::size_t pruned_edges{0};     ///< edges with a cube of at most one positive predicate
  int product_states{0};           ///< reachable (automaton state, gripper) pairs
  std::size_t product_edges{0};
  int initial_distance{-1};
  std::vector<CandidateAction> nominal;  ///< the actions if every action succeeds
  bool nominal_accomplishes{false};      ///< the nominal sequence ends the task
  bool nominal_recurrent{false};         ///< the nominal sequence entered the accepting cycle again
  std::string toString() const;
};

class SymbolicController {
 public:
  explicit SymbolicController(BuchiAutomaton ba, ControllerOptions options = {});

  /// Parses the task (task mode, predicates checked), translates, builds the controller.
  static SymbolicController fromTask(const std::string& formula, const PredicateSet& predicates,
                                     ControllerOptions options = {});

  /// The next command from the current state (or Accomplished / Infeasible). Remembers it as the
  /// pending command for onSuccess()/onFailure().
  Decision next(const ActionCost& cost = {});
  /// The pending action completed: follow its edge (the letter is checked against the guard).
  void onSuccess();
  /// The pending action could not be done: block it; the next call to next() falls back.
  void onFailure();
  /// The world model changed (new obstacle, object moved): forget the temporary blocks (those
  /// that failed more than max_retries times stay).
  void clearBlocks();
  /// The world changed (the map): an action blocked after an attempt that started before this
  /// may be retried, when nothing else is left, before the task is called impossible.
  void onWorldChange() { ++epoch_; }
  /// How often (state, action, next state) failed, per action predicate summed (for reports).
  int failures(const std::string& predicate) const;

  ControllerState state() const;
  void restore(const ControllerState& s);  ///< throws std::invalid_argument on foreign ids
  Explanation explain(const ActionCost& cost = {}) const;

  int distance() const;  ///< d_F of the current state, -1 = infinite
  /// d_F per Büchi state with an empty gripper (for writeDot), -1 = infinite.
  std::vector<int> automatonDistances() const;
  const BuchiAutomaton& automaton() const { return ba_; }
  const std::vector<BlockedAction>& blocks() const { return blocks_; }
  bool hasPending() const { return pending_.has_value(); }
  /// The pending command as a Decision (to send it again after a restart); nullopt when none.
  std::optional<Decision> pendingDecision() const;

 private:
  struct Letter {
    std::string predicate;  ///< empty for the idle letter ∅
    std::optional<ActionPredicate> action;
    std::uint64_t mask{0};  ///< the letter as a set of automaton atoms
    int object_slot{0};     ///< gripper slot of its object (0 = none)
  };
  struct Edge {
    int dst;
    int letter;
  };
  struct Pending {
    int from, via, to, letter;
    std::uint64_t epoch{0};  ///< world epoch when it was sent
  };
  using Triple = std::tuple<int, int, int>;  ///< (via, to, letter)
  struct Failures {
    int count{0};
    std::uint64_t epoch{0};
  };
  bool exhausted(const Triple& t) const;
  /// Unblocks the blocks whose failed attempt began before the latest world change and which
  /// have retries left; returns their names ("" when none).
  std::string retryAfterChange();

  int productId(int q, int g) const { return q * slots_ + g; }
  void build();
  void computeDistances();
  bool blocked(int from, int to, int letter) const;
  CandidateAction candidate(int letter, int to) const;
  BlockedAction toBlock(int from, int to, int letter) const;
  std::string blockedList() const;

  BuchiAutomaton ba_;
  ControllerOptions opt_;
  std::vector<Letter> letters_;      ///< letters_[0] is ∅
  std::vector<int> slot_object_;     ///< gripper slot -> object id (slot 0 = empty)
  int slots_{1};
  std::vector<std::vector<Edge>> out_, in_;
  std::vector<int> dist_;
  std::vector<char> finished_;       ///< accepting states on an idle (∅) cycle
  std::vector<char> feasible_accepting_;
  int current_{0};
  std::optional<Pending> pending_;
  std::optional<Pending> last_failure_;
  std::vector<BlockedAction> blocks_;
  std::set<std::tuple<int, int, int>> blocked_;
  std::map<Triple, Failures> failures_;
  std::uint64_t epoch_{0};
};

}  // namespace rimp::symbolic

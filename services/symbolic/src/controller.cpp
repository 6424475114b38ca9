#include "rimp/symbolic/controller.hpp"

#include "graph.hpp"
#include "rimp/symbolic/translator.hpp"

#include <algorithm>
#include <deque>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

namespace rimp::symbolic {

SymbolicController::SymbolicController(BuchiAutomaton ba, ControllerOptions options)
    : ba_(std::move(ba)), opt_(options) {
  ba_.validate();
  if (ba_.stateCount() == 0) {
    ba_.accepting = {false};
    ba_.edges = {{}};
    ba_.initial = 0;
  }
  build();
  current_ = productId(ba_.initial, 0);
  computeDistances();
}

SymbolicController SymbolicController::fromTask(const std::string& formula, const PredicateSet& predicates,
                                                ControllerOptions options) {
  ParseOptions p;
  p.mode = LtlMode::Task;
  p.predicates = predicates;
  p.source = "task";
  TranslateOptions translate;
  translate.max_states = options.max_states;
  return SymbolicController(translateLtl(formula, p, translate), options);
}

// Letters of the robot's word: ∅ (nothing completed) and one letter per action, never two
// predicates at once (symbolic.md, Section 3).
void SymbolicController::build() {
  letters_.clear();
  letters_.push_back(Letter{});
  std::set<int> grasped, released;
  for (std::size_t a = 0; a < ba_.atoms.size(); ++a) {
    Letter l;
    l.predicate = ba_.atoms[a];
    l.action = parseActionPredicate(l.predicate);
    l.mask = 1ull << a;
    if (l.action) (l.action->kind == ActionPredicate::Kind::Grasp ? grasped : released).insert(l.action->object);
    letters_.push_back(l);
  }
  // ReleaseObject(i, r) needs object i in the gripper: a grasp the formula does not mention is
  // still a possible action (it satisfies only guards without positive literals).
  for (int obj : released)
    if (!grasped.count(obj)) {
      Letter l;
      l.action = ActionPredicate{ActionPredicate::Kind::Grasp, obj, ""};
      l.predicate = l.action->name();
      letters_.push_back(l);
    }
  slot_object_ = {0};
  if (opt_.gripper) {
    std::set<int> objects;
    for (const auto& l : letters_)
      if (l.action) objects.insert(l.action->object);
    slot_object_.insert(slot_object_.end(), objects.begin(), objects.end());
  }
  slots_ = static_cast<int>(slot_object_.size());
  for (auto& l : letters_) {
    l.object_slot = 0;
    if (opt_.gripper && l.action)
      l.object_slot = static_cast<int>(std::find(slot_object_.begin(), slot_object_.end(), l.action->object) -
                                       slot_object_.begin());
  }
  const int nq = ba_.stateCount();
  out_.assign(static_cast<std::size_t>(nq * slots_), {});
  in_.assign(static_cast<std::size_t>(nq * slots_), {});
  for (int q = 0; q < nq; ++q) {
    for (const auto& e : ba_.edges[static_cast<std::size_t>(q)]) {
      // pruning: only cubes with at most one positive predicate can be met by one letter
      std::vector<char> enabled(letters_.size(), 0);
      for (const auto& c : e.label) {
        if (!c.consistent() || c.positives() > 1) continue;
        for (std::size_t l = 0; l < letters_.size(); ++l)
          if (c.satisfiedBy(letters_[l].mask)) enabled[l] = 1;
      }
      for (std::size_t l = 0; l < letters_.size(); ++l) {
        if (!enabled[l]) continue;
        const Letter& L = letters_[l];
        for (int g = 0; g < slots_; ++g) {
          int g2 = g;
          if (opt_.gripper && L.action) {
            if (L.action->kind == ActionPredicate::Kind::Grasp) {
              if (g != 0) continue;  // one gripper holds at most one object
              g2 = L.object_slot;
            } else {
              if (g != L.object_slot) continue;  // release_i needs object i in hand
              g2 = 0;
            }
          }
          int from = productId(q, g), to = productId(e.dst, g2);
          out_[static_cast<std::size_t>(from)].push_back(Edge{to, static_cast<int>(l)});
        }
      }
    }
  }
  for (auto& es : out_) {
    std::sort(es.begin(), es.end(), [](const Edge& a, const Edge& b) {
      return a.letter != b.letter ? a.letter < b.letter : a.dst < b.dst;
    });
    es.erase(std::unique(es.begin(), es.end(), [](const Edge& a, const Edge& b) {
               return a.letter == b.letter && a.dst == b.dst;
             }),
             es.end());
  }
  for (std::size_t v = 0; v < out_.size(); ++v)
    for (const auto& e : out_[v]) in_[static_cast<std::size_t>(e.dst)].push_back(Edge{static_cast<int>(v), e.letter});
}

bool SymbolicController::exhausted(const Triple& t) const {
  const auto it = failures_.find(t);
  return it != failures_.end() && it->second.count > opt_.max_retries;
}

bool SymbolicController::blocked(int from, int to, int letter) const {
  return !blocked_.empty() && blocked_.count({from, to, letter}) > 0;
}

// d_F (Kantaros et al., ICRA 2020; Vasilopoulos et al., ICRA 2021): hop distance over feasible
// edges to an accepting state on a feasible cycle; idle (∅) edges cost nothing. One multi-source
// 0-1 BFS on the reversed graph.
void SymbolicController::computeDistances() {
  const std::size_t n = out_.size();
  std::vector<std::vector<int>> adj(n), idle(n);
  for (std::size_t v = 0; v < n; ++v)
    for (const auto& e : out_[v]) {
      if (blocked(static_cast<int>(v), e.dst, e.letter)) continue;
      adj[v].push_back(e.dst);
      if (e.letter == 0) idle[v].push_back(e.dst);
    }
  auto scc = detail::stronglyConnected(adj);
  auto iscc = detail::stronglyConnected(idle);
  feasible_accepting_.assign(n, 0);
  finished_.assign(n, 0);
  for (std::size_t v = 0; v < n; ++v) {
    if (!ba_.accepting[v / static_cast<std::size_t>(slots_)]) continue;
    feasible_accepting_[v] = detail::onCycle(adj, scc, static_cast<int>(v));
    finished_[v] = detail::onCycle(idle, iscc, static_cast<int>(v));
  }
  dist_.assign(n, -1);
  std::deque<int> dq;
  for (std::size_t v = 0; v < n; ++v)
    if (feasible_accepting_[v]) {
      dist_[v] = 0;
      dq.push_back(static_cast<int>(v));
    }
  std::vector<char> done(n, 0);
  while (!dq.empty()) {
    int v = dq.front();
    dq.pop_front();
    if (done[static_cast<std::size_t>(v)]) continue;
    done[static_cast<std::size_t>(v)] = 1;
    for (const auto& e : in_[static_cast<std::size_t>(v)]) {
      int u = e.dst;  // reversed edge u -> v
      if (blocked(u, v, e.letter)) continue;
      int w = e.letter == 0 ? 0 : 1;
      int nd = dist_[static_cast<std::size_t>(v)] + w;
      int& du = dist_[static_cast<std::size_t>(u)];
      if (du < 0 || nd < du) {
        du = nd;
        if (w == 0) dq.push_front(u);
        else dq.push_back(u);
      }
    }
  }
}

CandidateAction SymbolicController::candidate(int letter, int to) const {
  CandidateAction c;
  c.predicate = letters_[static_cast<std::size_t>(letter)].predicate;
  c.action = letters_[static_cast<std::size_t>(letter)].action;
  c.to_distance = dist_[static_cast<std::size_t>(to)];
  return c;
}

BlockedAction SymbolicController::toBlock(int from, int to, int letter) const {
  BlockedAction b;
  b.from_state = from / slots_;
  b.from_holding = slot_object_[static_cast<std::size_t>(from % slots_)];
  b.to_state = to / slots_;
  b.to_holding = slot_object_[static_cast<std::size_t>(to % slots_)];
  b.predicate = letters_[static_cast<std::size_t>(letter)].predicate;
  return b;
}

std::string SymbolicController::blockedList() const {
  std::vector<std::string> names;
  for (const auto& b : blocks_) {
    auto a = parseActionPredicate(b.predicate);
    std::string s = a ? a->toString() : b.predicate;
    if (const int n = failures(b.predicate); n > 0) s += " (failed " + std::to_string(n) + (n == 1 ? " time)" : " times)");
    if (std::find(names.begin(), names.end(), s) == names.end()) names.push_back(s);
  }
  std::string r;
  for (std::size_t i = 0; i < names.size(); ++i) r += (i ? ", " : "") + names[i];
  return r;
}

Decision SymbolicController::next(const ActionCost& cost) {
  Decision d;
  pending_.reset();
  const int dcur = dist_[static_cast<std::size_t>(current_)];
  d.distance = dcur;
  d.automaton_from = current_ / slots_;
  if (dcur < 0) {
    if (const std::string again = retryAfterChange(); !again.empty()) {
      Decision r = next(cost);
      r.retried = again + (r.retried.empty() ? "" : ", " + r.retried);
      return r;
    }
    d.kind = DecisionKind::Infeasible;
    if (blocks_.empty())
      d.message = "the task cannot be accomplished: no sequence of single actions satisfies it from automaton state " +
                  std::to_string(current_ / slots_);
    else
      d.message = "the task cannot be accomplished: every remaining way needs a blocked action: " + blockedList();
    return d;
  }
  // states reachable without completing an action (idle letters)
  std::vector<int> closure{current_};
  std::map<int, int> idle_depth{{current_, 0}};
  for (std::size_t i = 0; i < closure.size(); ++i)
    for (const auto& e : out_[static_cast<std::size_t>(closure[i])])
      if (e.letter == 0 && idle_depth.emplace(e.dst, idle_depth[closure[i]] + 1).second) closure.push_back(e.dst);
  for (int v : closure)
    if (finished_[static_cast<std::size_t>(v)]) {
      d.kind = DecisionKind::Accomplished;
      d.message = "the task is accomplished";
      return d;
    }
  struct Best {
    int via{-1}, to{-1}, letter{-1}, dist{0};
    double cost{0};
  } best;
  auto consider = [&](int via, const Edge& e) {
    int dt = dist_[static_cast<std::size_t>(e.dst)];
    if (e.letter == 0 || dt < 0 || blocked(via, e.dst, e.letter)) return;
    if (dcur > 0 && dt >= dcur) return;
    double c = cost ? cost(candidate(e.letter, e.dst)) : 0.0;
    auto key = std::make_tuple(dt, c, e.letter, e.dst);
    if (best.letter < 0 || key < std::make_tuple(best.dist, best.cost, best.letter, best.to))
      best = Best{via, e.dst, e.letter, dt, c};
  };
  // Level 1: another predicate enabling the same automaton edge as the failed one.
  if (last_failure_ && last_failure_->from == current_) {
    int via = last_failure_->via;
    int target_q = last_failure_->to / slots_;
    for (const auto& e : out_[static_cast<std::size_t>(via)])
      if (e.dst / slots_ == target_q && e.letter != last_failure_->letter) consider(via, e);
    if (best.letter >= 0) d.fallback_level = 1;
  }
  // Level 2 (or the nominal choice): any next state closer to F_feas. At distance 0 the run is at
  // an accepting state of a recurrent task: follow the cycle from an accepting state.
  if (best.letter < 0) {
    for (int v : closure) {
      if (dcur > 0 && dist_[static_cast<std::size_t>(v)] != dcur) continue;
      if (dcur == 0 && !feasible_accepting_[static_cast<std::size_t>(v)]) continue;
      for (const auto& e : out_[static_cast<std::size_t>(v)]) consider(v, e);
    }
    d.fallback_level = last_failure_ && last_failure_->from == current_ ? 2 : 0;
  }
  if (best.letter < 0) {
    if (const std::string again = retryAfterChange(); !again.empty()) {
      Decision r = next(cost);
      r.retried = again + (r.retried.empty() ? "" : ", " + r.retried);
      return r;
    }
    d.kind = DecisionKind::Infeasible;
    d.message = "the task cannot be accomplished: no action leads closer to acceptance" +
                (blocks_.empty() ? std::string() : "; blocked: " + blockedList());
    return d;
  }
  d.kind = DecisionKind::Command;
  d.action = candidate(best.letter, best.to);
  d.next_distance = best.dist;
  d.automaton_from = best.via / slots_;
  d.automaton_to = best.to / slots_;
  d.idle_before = idle_depth[best.via];
  pending_ = Pending{current_, best.via, best.to, best.letter, epoch_};
  return d;
}

std::string SymbolicController::retryAfterChange() {
  // (reconstruction, issue 10 problem 5) A failure is evidence about the world as it was during
  // the attempt. Once the map changed after that attempt began, the same action may succeed
  // (rimp-reactive plans and drives on the newer map): it is tried again, a bounded number of
  // times, before the task is called impossible.
  std::vector<std::string> names;
  for (auto it = blocks_.begin(); it != blocks_.end();) {
    int via = -1, to = -1, letter = -1;
    for (const auto& t : blocked_) {
      if (toBlock(std::get<0>(t), std::get<1>(t), std::get<2>(t)) == *it) {
        std::tie(via, to, letter) = t;
        break;
      }
    }
    const Triple t{via, to, letter};
    const auto f = failures_.find(t);
    if (letter < 0 || exhausted(t) || f == failures_.end() || f->second.epoch >= epoch_) {
      ++it;
      continue;
    }
    auto a = parseActionPredicate(it->predicate);
    names.push_back((a ? a->toString() : it->predicate) + " (retry " + std::to_string(f->second.count) + " of " +
                    std::to_string(opt_.max_retries) + ", the map changed since its failed attempt began)");
    blocked_.erase(t);
    it = blocks_.erase(it);
  }
  if (names.empty()) return "";
  last_failure_.reset();
  computeDistances();
  std::string all;
  for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
  return all;
}

int SymbolicController::failures(const std::string& predicate) const {
  int n = 0;
  for (const auto& [t, f] : failures_)
    if (letters_[static_cast<std::size_t>(std::get<2>(t))].predicate == predicate) n += f.count;
  return n;
}

void SymbolicController::onSuccess() {
  if (!pending_) throw std::logic_error("SymbolicController::onSuccess: no pending command");
  const Pending p = *pending_;
  // the completed action's letter must satisfy the guard of the followed edge
  const std::uint64_t mask = letters_[static_cast<std::size_t>(p.letter)].mask;
  bool ok = false;
  for (const auto& e : ba_.edges[static_cast<std::size_t>(p.via / slots_)])
    if (e.dst == p.to / slots_)
      for (const auto& c : e.label) ok = ok || c.satisfiedBy(mask);
  if (!ok) throw std::logic_error("SymbolicController::onSuccess: the action does not satisfy the edge guard");
  pending_.reset();
  last_failure_.reset();
  failures_.erase({p.via, p.to, p.letter});  // it worked: its count starts again
  bool progress = p.to != current_;
  current_ = p.to;
  if (progress && opt_.clear_blocks_on_progress && !blocks_.empty()) {
    clearBlocks();
  }
}

void SymbolicController::onFailure() {
  if (!pending_) throw std::logic_error("SymbolicController::onFailure: no pending command");
  const Pending p = *pending_;
  pending_.reset();
  if (blocked_.insert({p.via, p.to, p.letter}).second) blocks_.push_back(toBlock(p.via, p.to, p.letter));
  auto& f = failures_[{p.via, p.to, p.letter}];
  ++f.count;
  f.epoch = p.epoch;
  last_failure_ = p;
  computeDistances();
}

void SymbolicController::clearBlocks() {
  // Blocks out of retries stay: clearing them would retry them without bound.
  std::set<Triple> keep;
  for (const auto& t : blocked_)
    if (exhausted(t)) keep.insert(t);
  blocks_.clear();
  for (const auto& t : keep) blocks_.push_back(toBlock(std::get<0>(t), std::get<1>(t), std::get<2>(t)));
  blocked_ = std::move(keep);
  last_failure_.reset();
  computeDistances();
}

int SymbolicController::distance() const { return dist_[static_cast<std::size_t>(current_)]; }

std::vector<int> SymbolicController::automatonDistances() const {
  std::vector<int> d(static_cast<std::size_t>(ba_.stateCount()));
  for (int q = 0; q < ba_.stateCount(); ++q) d[static_cast<std::size_t>(q)] = dist_[static_cast<std::size_t>(productId(q, 0))];
  return d;
}

ControllerState SymbolicController::state() const {
  ControllerState s;
  s.automaton_state = current_ / slots_;
  s.holding = slot_object_[static_cast<std::size_t>(current_ % slots_)];
  s.blocks = blocks_;
  s.epoch = epoch_;
  for (const auto& [t, f] : failures_)
    s.failures.push_back(FailureCount{toBlock(std::get<0>(t), std::get<1>(t), std::get<2>(t)), f.count, f.epoch});
  if (pending_) {
    auto held = [&](int product) { return slot_object_[static_cast<std::size_t>(product % slots_)]; };
    s.pending = PendingAction{pending_->from / slots_, held(pending_->from), pending_->via / slots_,
                              held(pending_->via), pending_->to / slots_, held(pending_->to),
                              letters_[static_cast<std::size_t>(pending_->letter)].predicate};
  }
  return s;
}

std::optional<Decision> SymbolicController::pendingDecision() const {
  if (!pending_) return std::nullopt;
  Decision d;
  d.kind = DecisionKind::Command;
  d.action = candidate(pending_->letter, pending_->to);
  d.distance = dist_[static_cast<std::size_t>(pending_->from)];
  d.next_distance = dist_[static_cast<std::size_t>(pending_->to)];
  d.automaton_from = pending_->via / slots_;
  d.automaton_to = pending_->to / slots_;
  return d;
}

void SymbolicController::restore(const ControllerState& s) {
  auto slotOf = [&](int object) {
    auto it = std::find(slot_object_.begin(), slot_object_.end(), object);
    if (it == slot_object_.end())
      throw std::invalid_argument("controller state: object " + std::to_string(object) + " is not in this task");
    return static_cast<int>(it - slot_object_.begin());
  };
  auto stateOk = [&](int q) {
    if (q < 0 || q >= ba_.stateCount())
      throw std::invalid_argument("controller state: automaton state " + std::to_string(q) + " out of range (0.." +
                                  std::to_string(ba_.stateCount() - 1) + ")");
    return q;
  };
  int cur = productId(stateOk(s.automaton_state), slotOf(s.holding));
  std::set<std::tuple<int, int, int>> bl;
  for (const auto& b : s.blocks) {
    int from = productId(stateOk(b.from_state), slotOf(b.from_holding));
    int to = productId(stateOk(b.to_state), slotOf(b.to_holding));
    int letter = -1;
    for (std::size_t l = 1; l < letters_.size(); ++l)
      if (letters_[l].predicate == b.predicate) letter = static_cast<int>(l);
    if (letter < 0) throw std::invalid_argument("controller state: unknown action '" + b.predicate + "'");
    bl.insert({from, to, letter});
  }
  std::optional<Pending> pending;
  if (s.pending) {
    const auto& p = *s.pending;
    int letter = -1;
    for (std::size_t l = 1; l < letters_.size(); ++l)
      if (letters_[l].predicate == p.predicate) letter = static_cast<int>(l);
    if (letter < 0) throw std::invalid_argument("controller state: unknown pending action '" + p.predicate + "'");
    const int from = productId(stateOk(p.from_state), slotOf(p.from_holding));
    const int via = productId(stateOk(p.via_state), slotOf(p.via_holding));
    const int to = productId(stateOk(p.to_state), slotOf(p.to_holding));
    if (from != cur) throw std::invalid_argument("controller state: the pending action does not start from the state");
    bool edge = false;
    for (const auto& e : out_[static_cast<std::size_t>(via)]) edge = edge || (e.dst == to && e.letter == letter);
    if (!edge) throw std::invalid_argument("controller state: the pending action is not an edge of the automaton");
    pending = Pending{from, via, to, letter, s.epoch};
  }
  std::map<Triple, Failures> failures;
  for (const auto& f : s.failures) {
    const auto& b = f.action;
    int letter = -1;
    for (std::size_t l = 1; l < letters_.size(); ++l)
      if (letters_[l].predicate == b.predicate) letter = static_cast<int>(l);
    if (letter < 0) throw std::invalid_argument("controller state: unknown failed action '" + b.predicate + "'");
    failures[{productId(stateOk(b.from_state), slotOf(b.from_holding)),
              productId(stateOk(b.to_state), slotOf(b.to_holding)), letter}] = Failures{f.failures, f.epoch};
  }
  current_ = cur;
  failures_ = std::move(failures);
  epoch_ = s.epoch;
  blocked_ = std::move(bl);
  blocks_ = s.blocks;
  pending_ = pending;
  last_failure_.reset();
  computeDistances();
}

std::string ControllerState::serialize() const {
  std::ostringstream o;
  o << "rimp-symbolic-state 1\nstate " << automaton_state << "\nholding " << holding << "\n";
  for (const auto& b : blocks)
    o << "block " << b.from_state << " " << b.from_holding << " " << b.to_state << " " << b.to_holding << " "
      << b.predicate << "\n";
  if (epoch != 0) o << "epoch " << epoch << "\n";
  for (const auto& f : failures)
    o << "failed " << f.action.from_state << " " << f.action.from_holding << " " << f.action.to_state << " "
      << f.action.to_holding << " " << f.action.predicate << " " << f.failures << " " << f.epoch << "\n";
  if (pending)
    o << "pending " << pending->from_state << " " << pending->from_holding << " " << pending->via_state << " "
      << pending->via_holding << " " << pending->to_state << " " << pending->to_holding << " " << pending->predicate
      << "\n";
  return o.str();
}

ControllerState ControllerState::parse(const std::string& text) {
  ControllerState s;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  bool header = false, have_state = false;
  while (std::getline(in, line)) {
    ++n;
    std::istringstream ls(line);
    std::string word;
    if (!(ls >> word)) continue;
    auto bad = [&](const std::string& why) {
      throw std::invalid_argument("controller state line " + std::to_string(n) + ": " + why + ": '" + line + "'");
    };
    if (!header) {
      int v = 0;
      if (word != "rimp-symbolic-state" || !(ls >> v) || v != 1) bad("expected 'rimp-symbolic-state 1'");
      header = true;
    } else if (word == "state") {
      if (!(ls >> s.automaton_state)) bad("expected an automaton state id");
      have_state = true;
    } else if (word == "holding") {
      if (!(ls >> s.holding)) bad("expected an object id (0 = empty)");
    } else if (word == "block") {
      BlockedAction b;
      if (!(ls >> b.from_state >> b.from_holding >> b.to_state >> b.to_holding >> b.predicate))
        bad("expected 'block FROM HOLDING TO HOLDING PREDICATE'");
      s.blocks.push_back(b);
    } else if (word == "epoch") {
      if (!(ls >> s.epoch)) bad("expected a world epoch");
    } else if (word == "failed") {
      FailureCount f;
      auto& b = f.action;
      if (!(ls >> b.from_state >> b.from_holding >> b.to_state >> b.to_holding >> b.predicate >> f.failures >>
            f.epoch) ||
          f.failures < 1)
        bad("expected 'failed FROM HOLDING TO HOLDING PREDICATE COUNT EPOCH'");
      s.failures.push_back(f);
    } else if (word == "pending") {
      PendingAction p;
      if (!(ls >> p.from_state >> p.from_holding >> p.via_state >> p.via_holding >> p.to_state >> p.to_holding >>
            p.predicate))
        bad("expected 'pending FROM HOLDING VIA HOLDING TO HOLDING PREDICATE'");
      s.pending = p;
    } else {
      bad("unknown item");
    }
  }
  if (!header || !have_state) throw std::invalid_argument("controller state: missing header or state line");
  return s;
}

Explanation SymbolicController::explain(const ActionCost& cost) const {
  Explanation x;
  x.automaton_states = ba_.stateCount();
  x.automaton_edges = ba_.edgeCount();
  std::vector<std::vector<int>> pruned(static_cast<std::size_t>(ba_.stateCount()));
  for (int q = 0; q < ba_.stateCount(); ++q)
    for (const auto& e : ba_.edges[static_cast<std::size_t>(q)]) {
      bool feasible = false;
      for (const auto& c : e.label) feasible = feasible || (c.consistent() && c.positives() <= 1);
      if (feasible) {
        ++x.pruned_edges;
        pruned[static_cast<std::size_t>(q)].push_back(e.dst);
      }
    }
  auto reach = detail::reachable(pruned, ba_.initial);
  x.pruned_states = static_cast<int>(std::count(reach.begin(), reach.end(), 1));
  std::vector<std::vector<int>> padj(out_.size());
  for (std::size_t v = 0; v < out_.size(); ++v)
    for (const auto& e : out_[v]) padj[v].push_back(e.dst);
  auto preach = detail::reachable(padj, productId(ba_.initial, 0));
  for (std::size_t v = 0; v < out_.size(); ++v)
    if (preach[v]) {
      ++x.product_states;
      x.product_edges += out_[v].size();
    }
  x.initial_distance = dist_[static_cast<std::size_t>(productId(ba_.initial, 0))];
  SymbolicController sim = *this;
  sim.current_ = productId(ba_.initial, 0);
  sim.failures_.clear();
  sim.clearBlocks();
  std::set<int> visited;
  for (int step = 0; step < opt_.explain_steps; ++step) {
    if (!visited.insert(sim.current_).second) {
      x.nominal_recurrent = true;
      break;
    }
    Decision d = sim.next(cost);
    if (d.kind == DecisionKind::Accomplished) {
      x.nominal_accomplishes = true;
      break;
    }
    if (d.kind != DecisionKind::Command) break;
    x.nominal.push_back(d.action);
    sim.onSuccess();
  }
  return x;
}

std::string Explanation::toString() const {
  std::ostringstream o;
  o << "automaton: " << automaton_states << " states, " << automaton_edges << " edges\n";
  o << "after pruning to one action per step: " << pruned_states << " reachable states, " << pruned_edges
    << " edges\n";
  o << "with the gripper: " << product_states << " states, " << product_edges << " edges\n";
  o << "distance of the initial state: " << (initial_distance < 0 ? std::string("infinite") : std::to_string(initial_distance))
    << "\n";
  o << "nominal actions:";
  for (const auto& a : nominal) o << " " << (a.action ? a.action->toString() : a.predicate);
  if (nominal.empty()) o << " none";
  o << (nominal_accomplishes ? " (task accomplished)" : nominal_recurrent ? " (then repeats)" : "") << "\n";
  return o.str();
}

}  // namespace rimp::symbolic

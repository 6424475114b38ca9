#include "rimp/symbolic/translator.hpp"

#include "graph.hpp"
#include "rimp/symbolic/rewrite.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <deque>
#include <map>
#include <set>
#include <stdexcept>
#include <unordered_map>

namespace rimp::symbolic {

namespace {

constexpr int kMaxBits = 256;

/// Fixed-width bit set: sets of alternating-automaton states and sets of acceptance marks.
struct Bits {
  std::array<std::uint64_t, kMaxBits / 64> w{};
  void set(int i) { w[static_cast<std::size_t>(i >> 6)] |= 1ull << (i & 63); }
  bool test(int i) const { return (w[static_cast<std::size_t>(i >> 6)] >> (i & 63)) & 1u; }
  Bits operator|(const Bits& o) const {
    Bits r;
    for (std::size_t k = 0; k < w.size(); ++k) r.w[k] = w[k] | o.w[k];
    return r;
  }
  Bits operator&(const Bits& o) const {
    Bits r;
    for (std::size_t k = 0; k < w.size(); ++k) r.w[k] = w[k] & o.w[k];
    return r;
  }
  bool subsetOf(const Bits& o) const {
    for (std::size_t k = 0; k < w.size(); ++k)
      if (w[k] & ~o.w[k]) return false;
    return true;
  }
  bool operator==(const Bits& o) const { return w == o.w; }
  bool operator<(const Bits& o) const { return w < o.w; }
  template <class Fn>
  void forEach(Fn fn) const {
    for (std::size_t k = 0; k < w.size(); ++k) {
      std::uint64_t x = w[k];
      while (x) {
        int b = __builtin_ctzll(x);
        fn(static_cast<int>(k * 64) + b);
        x &= x - 1;
      }
    }
  }
};
struct BitsHash {
  std::size_t operator()(const Bits& b) const {
    std::size_t h = 0;
    for (auto x : b.w) h = h * 0x9e3779b97f4a7c15ull + (x ^ (x >> 29));
    return h;
  }
};

Bits allBits(int n) {
  Bits b;
  for (int i = 0; i < n; ++i) b.set(i);
  return b;
}

/// A very weak alternating automaton transition (P, N, T) of Gastin & Oddoux: a cube and a
/// conjunctive successor set. `good` marks, for a state with an acceptance obligation, the triples
/// that discharge it (transition-based co-Büchi acceptance: a branch may take only finitely many
/// non-good triples of an obligation state).
struct VTrans {
  Cube cube;
  Bits succ;
  bool good{true};
};

// t1 makes t2 redundant: weaker letter condition, fewer obligations, at least as good.
bool dominates(const VTrans& a, const VTrans& b) {
  return b.cube.implies(a.cube) && a.succ.subsetOf(b.succ) && (a.good || !b.good);
}

void pruneDominated(std::vector<VTrans>& ts) {
  std::vector<char> gone(ts.size(), 0);
  for (std::size_t i = 0; i < ts.size(); ++i) {
    if (gone[i]) continue;
    for (std::size_t j = 0; j < ts.size(); ++j) {
      if (i == j || gone[j]) continue;
      if (dominates(ts[i], ts[j])) {
        // equal triples: keep the first one only
        if (dominates(ts[j], ts[i]) && j < i) continue;
        gone[j] = 1;
      }
    }
  }
  std::vector<VTrans> out;
  for (std::size_t i = 0; i < ts.size(); ++i)
    if (!gone[i]) out.push_back(ts[i]);
  ts = std::move(out);
}

std::vector<VTrans> product(const std::vector<VTrans>& a, const std::vector<VTrans>& b) {
  std::vector<VTrans> r;
  for (const auto& x : a)
    for (const auto& y : b) {
      Cube c = x.cube & y.cube;
      if (!c.consistent()) continue;
      r.push_back(VTrans{c, x.succ | y.succ, true});
    }
  pruneDominated(r);
  return r;
}

/// Generalized (transition-based) Büchi automaton transition.
struct GEdge {
  Cube cube;
  int dst;
  Bits marks;
};

struct Gba {
  int initial{0};
  int marks{0};
  std::vector<std::vector<GEdge>> out;
};

class Translator {
 public:
  Translator(LtlContext& ctx, const std::vector<int>& atom_map, const TranslateOptions& opt)
      : ctx_(ctx), atom_map_(atom_map), opt_(opt) {}

  // ---- alternating automaton ------------------------------------------------------------------
  int stateOf(Formula f) {
    auto it = state_index_.find(f->id);
    if (it != state_index_.end()) return it->second;
    int s = static_cast<int>(states_.size());
    if (s >= kMaxBits)
      throw std::invalid_argument("formula too large: more than " + std::to_string(kMaxBits) +
                                  " temporal subformulas");
    state_index_.emplace(f->id, s);
    VState v;
    v.f = f;
    if (f->op == LtlOp::Until || isGfForm(f)) v.obligation = obligations_++;
    states_.push_back(v);
    return s;
  }

  const std::vector<VTrans>& stateDelta(int s) {
    if (states_[static_cast<std::size_t>(s)].computed) return states_[static_cast<std::size_t>(s)].delta;
    Formula f = states_[static_cast<std::size_t>(s)].f;
    std::vector<VTrans> d;
    VTrans self{Cube{}, Bits{}, false};
    self.succ.set(s);
    switch (f->op) {
      case LtlOp::Until: {  // δ(φUψ) = δ(ψ) ∪ (δ(φ) ⊗ {(∅,∅,{φUψ})})
        const auto& dpsi = deltaOf(f->kids[1]);
        d.insert(d.end(), dpsi.begin(), dpsi.end());
        for (auto& t : d) t.good = true;
        for (auto t : product(deltaOf(f->kids[0]), {self})) {
          t.good = false;
          d.push_back(t);
        }
        break;
      }
      case LtlOp::Release: {
        if (isGfForm(f)) {
          // G F χ as one state: χ-triples discharge it and keep it; waiting is a non-good loop.
          for (auto t : product(deltaOf(f->kids[1]->kids[1]), {self})) {
            t.good = true;
            d.push_back(t);
          }
          d.push_back(self);
        } else {  // δ(φRψ) = (δ(ψ) ⊗ δ(φ)) ∪ (δ(ψ) ⊗ {(∅,∅,{φRψ})})
          const auto& dpsi = deltaOf(f->kids[1]);
          d = product(dpsi, deltaOf(f->kids[0]));
          auto loop = product(dpsi, {self});
          d.insert(d.end(), loop.begin(), loop.end());
          for (auto& t : d) t.good = true;
        }
        break;
      }
      case LtlOp::Next:
        for (const Bits& b : dnfSets(f->kids[0])) d.push_back(VTrans{Cube{}, b, true});
        break;
      case LtlOp::Atom:
      case LtlOp::Not: {
        const auto& lit = deltaOf(f);
        d.insert(d.end(), lit.begin(), lit.end());
        break;
      }
      default: throw std::logic_error("translator: not an automaton state");
    }
    pruneDominated(d);
    auto& st = states_[static_cast<std::size_t>(s)];
    st.delta = std::move(d);
    st.computed = true;
    return st.delta;
  }

  // Transitions of an arbitrary NNF formula "now" (Gastin & Oddoux, Δ).
  const std::vector<VTrans>& deltaOf(Formula f) {
    auto it = delta_memo_.find(f->id);
    if (it != delta_memo_.end()) return it->second;
    std::vector<VTrans> d;
    switch (f->op) {
      case LtlOp::True: d.push_back(VTrans{}); break;
      case LtlOp::False: break;
      case LtlOp::Atom: d.push_back(VTrans{Cube{bit(f->atom), 0}, Bits{}, true}); break;
      case LtlOp::Not: d.push_back(VTrans{Cube{0, bit(f->kids[0]->atom)}, Bits{}, true}); break;
      case LtlOp::And: {
        d.push_back(VTrans{});
        for (Formula k : f->kids) d = product(d, deltaOf(k));
        break;
      }
      case LtlOp::Or: {
        for (Formula k : f->kids) {
          const auto& x = deltaOf(k);
          d.insert(d.end(), x.begin(), x.end());
        }
        for (auto& t : d) t.good = true;
        pruneDominated(d);
        break;
      }
      case LtlOp::Until:
      case LtlOp::Release:
      case LtlOp::Next: {
        int s = stateOf(f);
        const auto& ds = stateDelta(s);
        d.insert(d.end(), ds.begin(), ds.end());
        for (auto& t : d) t.good = true;
        pruneDominated(d);
        break;
      }
      default: throw std::logic_error("translator: formula not in negation normal form");
    }
    return delta_memo_.emplace(f->id, std::move(d)).first->second;
  }

  // Conjunctive successor sets of X χ (Gastin & Oddoux, the bar operator).
  std::vector<Bits> dnfSets(Formula f) {
    switch (f->op) {
      case LtlOp::True: return {Bits{}};
      case LtlOp::False: return {};
      case LtlOp::And: {
        std::vector<Bits> acc{Bits{}};
        for (Formula k : f->kids) {
          std::vector<Bits> next;
          for (const auto& a : acc)
            for (const auto& b : dnfSets(k)) next.push_back(a | b);
          acc = minimalSets(std::move(next));
        }
        return acc;
      }
      case LtlOp::Or: {
        std::vector<Bits> acc;
        for (Formula k : f->kids)
          for (const auto& b : dnfSets(k)) acc.push_back(b);
        return minimalSets(std::move(acc));
      }
      default: {
        Bits b;
        b.set(stateOf(f));
        return {b};
      }
    }
  }

  static std::vector<Bits> minimalSets(std::vector<Bits> v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    std::vector<Bits> out;
    for (std::size_t i = 0; i < v.size(); ++i) {
      bool keep = true;
      for (std::size_t j = 0; j < v.size() && keep; ++j)
        if (i != j && v[j].subsetOf(v[i]) && !(v[j] == v[i])) keep = false;
      if (keep) out.push_back(v[i]);
    }
    return out;
  }

  // ---- generalized Büchi automaton -------------------------------------------------------------
  Gba buildGba(Formula f, TranslationStats* stats) {
    Gba g;
    auto configs = dnfSets(f);
    int pseudo = -1;
    Bits start;
    if (configs.size() == 1) {
      start = configs[0];
    } else if (configs.empty()) {
      g.marks = obligations_;
      return g;  // no state: empty language
    } else {
      // several initial configurations: one initial state whose transitions are δ(φ)
      VState v;
      v.f = f;
      v.delta = deltaOf(f);  // may create states: take the index afterwards
      v.computed = true;
      pseudo = static_cast<int>(states_.size());
      if (pseudo >= kMaxBits) throw std::invalid_argument("formula too large");
      states_.push_back(v);
      start.set(pseudo);
    }
    // state ids are fixed before the first product: obligation count is known after exploring δ
    std::unordered_map<Bits, int, BitsHash> index;
    std::vector<Bits> gstates;
    std::deque<int> todo;
    auto idOf = [&](const Bits& b) {
      auto it = index.find(b);
      if (it != index.end()) return it->second;
      int id = static_cast<int>(gstates.size());
      if (id >= opt_.max_states)
        throw StateLimitError("the formula needs more than " + std::to_string(opt_.max_states) +
                              " generalized automaton states (the state limit; raise it with --max-states)");
      index.emplace(b, id);
      gstates.push_back(b);
      g.out.emplace_back();
      todo.push_back(id);
      return id;
    };
    g.initial = idOf(start);
    std::vector<std::pair<int, std::vector<VTrans>>> pending_unused;
    struct Partial {
      Cube cube;
      Bits succ;
      Bits marks;
    };
    while (!todo.empty()) {
      int id = todo.front();
      todo.pop_front();
      Bits S = gstates[static_cast<std::size_t>(id)];
      // make sure every member's δ (and so every obligation below it) exists
      S.forEach([&](int s) { stateDelta(s); });
      Bits init_marks;
      for (std::size_t s = 0; s < states_.size(); ++s) {
        int ob = states_[s].obligation;
        if (ob >= 0 && !S.test(static_cast<int>(s))) init_marks.set(ob);
      }
      std::vector<Partial> partial{Partial{Cube{}, Bits{}, init_marks}};
      // Product of the members' δ, dropping implied partial transitions after every factor
      // (grouped construction: never the full cross product first).
      S.forEach([&](int s) {
        const auto& d = stateDelta(s);
        int ob = states_[static_cast<std::size_t>(s)].obligation;
        // A factor over atoms and successors that the partial transitions do not mention cannot
        // create a dominated pair (both sides are antichains): skip the quadratic pruning. This
        // keeps G F p1 & ... & G F pn and F p1 & ... & F pn linear in their 2^n transitions.
        std::uint64_t p_atoms = 0, t_atoms = 0;
        Bits p_succ, t_succ;
        for (const auto& p : partial) {
          p_atoms |= p.cube.pos | p.cube.neg;
          p_succ = p_succ | p.succ;
        }
        for (const auto& t : d) {
          t_atoms |= t.cube.pos | t.cube.neg;
          t_succ = t_succ | t.succ;
        }
        bool independent = (p_atoms & t_atoms) == 0 && (p_succ & t_succ) == Bits{};
        std::vector<Partial> next;
        next.reserve(partial.size() * d.size());
        for (const auto& p : partial)
          for (const auto& t : d) {
            Cube c = p.cube & t.cube;
            if (!c.consistent()) continue;
            Partial q{c, p.succ | t.succ, p.marks};
            if (ob >= 0 && t.good) q.marks.set(ob);
            next.push_back(q);
          }
        partial = independent ? std::move(next) : prunePartial(std::move(next));
      });
      for (const auto& p : partial) {
        // the pseudo initial state is never a successor
        int dst = idOf(p.succ);
        g.out[static_cast<std::size_t>(id)].push_back(GEdge{p.cube, dst, p.marks});
      }
    }
    g.marks = obligations_;
    // marks of obligations created after a state was expanded: such a state did not contain the
    // obligation state, so the obligation is satisfied on all its transitions.
    Bits all = allBits(g.marks);
    for (std::size_t q = 0; q < g.out.size(); ++q) {
      Bits present;
      gstates[q].forEach([&](int s) {
        int ob = states_[static_cast<std::size_t>(s)].obligation;
        if (ob >= 0) present.set(ob);
      });
      for (auto& e : g.out[q]) {
        Bits missing = all;
        for (std::size_t k = 0; k < missing.w.size(); ++k) missing.w[k] &= ~present.w[k];
        e.marks = e.marks | missing;
      }
    }
    if (stats) {
      stats->vwaa_states = static_cast<int>(states_.size()) - (pseudo >= 0 ? 1 : 0);
      stats->acceptance_sets = obligations_;
      stats->gba_states = static_cast<int>(g.out.size());
      std::size_t n = 0;
      for (const auto& es : g.out) n += es.size();
      stats->gba_transitions = n;
    }
    return g;
  }

  template <class P>
  static std::vector<P> prunePartial(std::vector<P> v) {
    // dominance: weaker cube, subset of successors, superset of marks
    std::vector<char> gone(v.size(), 0);
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (gone[i]) continue;
      for (std::size_t j = 0; j < v.size(); ++j) {
        if (i == j || gone[j]) continue;
        const P& a = v[i];
        const P& b = v[j];
        if (b.cube.implies(a.cube) && a.succ.subsetOf(b.succ) && b.marks.subsetOf(a.marks)) {
          bool equal = a.cube == b.cube && a.succ == b.succ && a.marks == b.marks;
          if (equal && j < i) continue;
          gone[j] = 1;
        }
      }
    }
    std::vector<P> out;
    out.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!gone[i]) out.push_back(v[i]);
    return out;
  }

  std::uint64_t bit(int ctx_atom) const { return 1ull << atom_map_[static_cast<std::size_t>(ctx_atom)]; }

 private:
  struct VState {
    Formula f{nullptr};
    int obligation{-1};
    std::vector<VTrans> delta;
    bool computed{false};
  };
  LtlContext& ctx_;
  const std::vector<int>& atom_map_;
  const TranslateOptions& opt_;
  std::vector<VState> states_;
  std::unordered_map<int, int> state_index_;
  std::unordered_map<int, std::vector<VTrans>> delta_memo_;
  int obligations_{0};
};

// ---- generalized automaton simplification ---------------------------------------------------------
std::vector<std::vector<int>> adjacency(const Gba& g) {
  std::vector<std::vector<int>> adj(g.out.size());
  for (std::size_t q = 0; q < g.out.size(); ++q)
    for (const auto& e : g.out[q]) adj[q].push_back(e.dst);
  return adj;
}

// Keeps the states listed (old -> new id, -1 = dropped).
Gba renumber(const Gba& g, const std::vector<int>& map, int count) {
  Gba r;
  r.marks = g.marks;
  r.out.assign(static_cast<std::size_t>(count), {});
  r.initial = map[static_cast<std::size_t>(g.initial)];
  for (std::size_t q = 0; q < g.out.size(); ++q) {
    int nq = map[q];
    if (nq < 0) continue;
    for (const auto& e : g.out[q]) {
      int nd = map[static_cast<std::size_t>(e.dst)];
      if (nd >= 0) r.out[static_cast<std::size_t>(nq)].push_back(GEdge{e.cube, nd, e.marks});
    }
  }
  return r;
}

void pruneEdges(std::vector<GEdge>& es) {
  std::sort(es.begin(), es.end(), [](const GEdge& a, const GEdge& b) {
    if (a.dst != b.dst) return a.dst < b.dst;
    int pa = a.cube.positives() + __builtin_popcountll(a.cube.neg);
    int pb = b.cube.positives() + __builtin_popcountll(b.cube.neg);
    if (pa != pb) return pa < pb;
    if (a.cube != b.cube) return a.cube < b.cube;
    return b.marks < a.marks;
  });
  std::vector<GEdge> out;
  std::size_t i = 0;
  while (i < es.size()) {
    std::size_t j = i;
    while (j < es.size() && es[j].dst == es[i].dst) ++j;
    std::size_t first = out.size();
    for (std::size_t k = i; k < j; ++k) {
      bool dominated = false;
      for (std::size_t m = first; m < out.size() && !dominated; ++m)
        dominated = es[k].cube.implies(out[m].cube) && es[k].marks.subsetOf(out[m].marks);
      if (!dominated) out.push_back(es[k]);
    }
    i = j;
  }
  es = std::move(out);
}

// Returns true when something changed.
bool simplifyGbaOnce(Gba& g) {
  const std::size_t n0 = g.out.size();
  std::size_t e0 = 0;
  for (const auto& es : g.out) e0 += es.size();
  if (g.out.empty()) return false;
  Bits all = allBits(g.marks);
  auto adj = adjacency(g);
  auto scc = detail::stronglyConnected(adj);
  std::vector<Bits> comp_marks(static_cast<std::size_t>(scc.count));
  std::vector<char> nontrivial(static_cast<std::size_t>(scc.count), 0);
  for (std::size_t q = 0; q < g.out.size(); ++q)
    for (const auto& e : g.out[q])
      if (scc.comp[q] == scc.comp[static_cast<std::size_t>(e.dst)]) {
        auto c = static_cast<std::size_t>(scc.comp[q]);
        nontrivial[c] = 1;
        comp_marks[c] = comp_marks[c] | e.marks;
      }
  std::vector<char> acc_comp(static_cast<std::size_t>(scc.count), 0);
  for (int c = 0; c < scc.count; ++c)
    acc_comp[static_cast<std::size_t>(c)] = nontrivial[static_cast<std::size_t>(c)] && all.subsetOf(comp_marks[static_cast<std::size_t>(c)]);
  // components are numbered in reverse topological order: successors first
  std::vector<char> useful(static_cast<std::size_t>(scc.count), 0);
  std::vector<std::vector<int>> members(static_cast<std::size_t>(scc.count));
  for (std::size_t q = 0; q < g.out.size(); ++q) members[static_cast<std::size_t>(scc.comp[q])].push_back(static_cast<int>(q));
  for (int c = 0; c < scc.count; ++c) {
    bool u = acc_comp[static_cast<std::size_t>(c)];
    for (int q : members[static_cast<std::size_t>(c)])
      for (const auto& e : g.out[static_cast<std::size_t>(q)])
        if (useful[static_cast<std::size_t>(scc.comp[static_cast<std::size_t>(e.dst)])]) u = true;
    useful[static_cast<std::size_t>(c)] = u;
  }
  // Acceptance only matters inside accepting components.
  std::vector<char> dirty(g.out.size(), 0);
  for (std::size_t q = 0; q < g.out.size(); ++q)
    for (auto& e : g.out[q]) {
      int cq = scc.comp[q], cd = scc.comp[static_cast<std::size_t>(e.dst)];
      Bits m = e.marks;
      if (cq != cd) m = all;
      else if (!acc_comp[static_cast<std::size_t>(cq)]) m = Bits{};
      if (!(m == e.marks)) {
        e.marks = m;
        dirty[q] = 1;
      }
    }
  // Drop states that cannot reach an accepting cycle, and unreachable ones.
  std::vector<int> map(g.out.size(), -1);
  {
    std::vector<std::vector<int>> live_adj(g.out.size());
    for (std::size_t q = 0; q < g.out.size(); ++q)
      for (const auto& e : g.out[q])
        if (useful[static_cast<std::size_t>(scc.comp[static_cast<std::size_t>(e.dst)])]) live_adj[q].push_back(e.dst);
    std::vector<char> reach = useful[static_cast<std::size_t>(scc.comp[static_cast<std::size_t>(g.initial)])]
                                  ? detail::reachable(live_adj, g.initial)
                                  : std::vector<char>(g.out.size(), 0);
    int count = 0;
    // breadth-first numbering from the initial state keeps the output order deterministic
    std::deque<int> bfs;
    if (reach[static_cast<std::size_t>(g.initial)]) {
      bfs.push_back(g.initial);
      map[static_cast<std::size_t>(g.initial)] = count++;
    }
    while (!bfs.empty()) {
      int q = bfs.front();
      bfs.pop_front();
      for (int d : live_adj[static_cast<std::size_t>(q)])
        if (map[static_cast<std::size_t>(d)] < 0) {
          map[static_cast<std::size_t>(d)] = count++;
          bfs.push_back(d);
        }
    }
    if (count == 0) {
      g.out.clear();
      return n0 != 0;
    }
    std::vector<char> ndirty(static_cast<std::size_t>(count), 0);
    for (std::size_t q = 0; q < map.size(); ++q)
      if (map[q] >= 0) ndirty[static_cast<std::size_t>(map[q])] = dirty[q];
    g = renumber(g, map, count);
    dirty = std::move(ndirty);
  }
  // edges straight from the grouped product are already free of implied ones
  for (std::size_t q = 0; q < g.out.size(); ++q)
    if (dirty[q]) pruneEdges(g.out[q]);
  // Coarsest bisimulation on (cube, marks, class of destination).
  std::vector<int> cls(g.out.size(), 0);
  int classes = 1;
  for (;;) {
    std::map<std::vector<std::tuple<std::uint64_t, std::uint64_t, int, Bits>>, int> sig_index;
    std::vector<int> next(g.out.size());
    for (std::size_t q = 0; q < g.out.size(); ++q) {
      std::vector<std::tuple<std::uint64_t, std::uint64_t, int, Bits>> sig;
      sig.reserve(g.out[q].size() + 1);
      sig.emplace_back(0, 0, -1 - cls[q], Bits{});  // refine, never merge across classes
      for (const auto& e : g.out[q]) sig.emplace_back(e.cube.pos, e.cube.neg, cls[static_cast<std::size_t>(e.dst)], e.marks);
      std::sort(sig.begin() + 1, sig.end());
      sig.erase(std::unique(sig.begin() + 1, sig.end()), sig.end());
      auto it = sig_index.emplace(std::move(sig), static_cast<int>(sig_index.size())).first;
      next[q] = it->second;
    }
    int n = static_cast<int>(sig_index.size());
    cls = std::move(next);
    if (n == classes) break;
    classes = n;
  }
  if (classes < static_cast<int>(g.out.size())) {
    // keep the representative with the smallest id for each class; renumber classes in id order
    std::vector<int> cmap(static_cast<std::size_t>(classes), -1), qmap(g.out.size(), -1), rep;
    int count = 0;
    for (std::size_t q = 0; q < g.out.size(); ++q) {
      int& c = cmap[static_cast<std::size_t>(cls[q])];
      if (c < 0) {
        c = count++;
        rep.push_back(static_cast<int>(q));
      }
      qmap[q] = c;
    }
    Gba r;
    r.marks = g.marks;
    r.initial = qmap[static_cast<std::size_t>(g.initial)];
    r.out.assign(static_cast<std::size_t>(count), {});
    for (int c = 0; c < count; ++c)
      for (const auto& e : g.out[static_cast<std::size_t>(rep[static_cast<std::size_t>(c)])])
        r.out[static_cast<std::size_t>(c)].push_back(GEdge{e.cube, qmap[static_cast<std::size_t>(e.dst)], e.marks});
    for (auto& es : r.out) pruneEdges(es);
    g = std::move(r);
  }
  std::size_t e1 = 0;
  for (const auto& es : g.out) e1 += es.size();
  return g.out.size() != n0 || e1 != e0;
}

// ---- degeneralization ---------------------------------------------------------------------------
// Level counter over the ordered acceptance sets, per strongly connected component: only the sets
// missing from some internal transition of an accepting component count, and the counter restarts
// at 0 when a run enters another component.
BuchiAutomaton degeneralize(const Gba& g, const std::vector<std::string>& atoms, int max_states) {
  BuchiAutomaton ba;
  ba.atoms = atoms;
  if (g.out.empty()) {
    ba.accepting = {false};
    ba.edges = {{}};
    return ba;
  }
  Bits all = allBits(g.marks);
  auto adj = adjacency(g);
  auto scc = detail::stronglyConnected(adj);
  std::vector<Bits> union_marks(static_cast<std::size_t>(scc.count)), inter_marks(static_cast<std::size_t>(scc.count), all);
  std::vector<char> nontrivial(static_cast<std::size_t>(scc.count), 0);
  for (std::size_t q = 0; q < g.out.size(); ++q)
    for (const auto& e : g.out[q])
      if (scc.comp[q] == scc.comp[static_cast<std::size_t>(e.dst)]) {
        auto c = static_cast<std::size_t>(scc.comp[q]);
        nontrivial[c] = 1;
        union_marks[c] = union_marks[c] | e.marks;
        inter_marks[c] = inter_marks[c] & e.marks;
      }
  std::vector<char> acc(static_cast<std::size_t>(scc.count), 0);
  std::vector<std::vector<int>> relevant(static_cast<std::size_t>(scc.count));
  for (int c = 0; c < scc.count; ++c) {
    auto uc = static_cast<std::size_t>(c);
    acc[uc] = nontrivial[uc] && all.subsetOf(union_marks[uc]);
    if (acc[uc])
      for (int m = 0; m < g.marks; ++m)
        if (!inter_marks[uc].test(m)) relevant[uc].push_back(m);
  }
  std::map<std::pair<int, int>, int> index;
  std::vector<std::pair<int, int>> states;
  std::deque<int> todo;
  auto idOf = [&](int q, int level) {
    auto key = std::make_pair(q, level);
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    int id = static_cast<int>(states.size());
    if (id >= max_states)
      throw StateLimitError("the formula needs more than " + std::to_string(max_states) +
                            " Büchi automaton states (the state limit; raise it with --max-states)");
    index.emplace(key, id);
    states.push_back(key);
    auto c = static_cast<std::size_t>(scc.comp[static_cast<std::size_t>(q)]);
    int r = static_cast<int>(relevant[c].size());
    ba.accepting.push_back(acc[c] && level == r);
    ba.edges.emplace_back();
    todo.push_back(id);
    return id;
  };
  // Entering a component (or starting) at its top level: the entering transition carries every
  // mark, so a run starts a fresh round there; this avoids a separate level-0 copy.
  auto entryLevel = [&](int q) {
    return static_cast<int>(relevant[static_cast<std::size_t>(scc.comp[static_cast<std::size_t>(q)])].size());
  };
  ba.initial = idOf(g.initial, entryLevel(g.initial));
  while (!todo.empty()) {
    int id = todo.front();
    todo.pop_front();
    auto [q, level] = states[static_cast<std::size_t>(id)];
    auto c = static_cast<std::size_t>(scc.comp[static_cast<std::size_t>(q)]);
    const auto& rel = relevant[c];
    int r = static_cast<int>(rel.size());
    std::map<int, std::vector<Cube>> by_dst;
    for (const auto& e : g.out[static_cast<std::size_t>(q)]) {
      int dl = entryLevel(e.dst);
      if (scc.comp[static_cast<std::size_t>(e.dst)] == scc.comp[static_cast<std::size_t>(q)] && r > 0) {
        dl = level == r ? 0 : level;
        while (dl < r && e.marks.test(rel[static_cast<std::size_t>(dl)])) ++dl;
      }
      by_dst[idOf(e.dst, dl)].push_back(e.cube);
    }
    for (auto& [dst, cubes] : by_dst) ba.edges[static_cast<std::size_t>(id)].push_back(BuchiEdge{dst, cubes});
  }
  return ba;
}

// ---- Büchi automaton simplification --------------------------------------------------------------
void simplifyLabel(std::vector<Cube>& cubes) {
  // drop cubes implied by another (weakest first, so the kept set stays small), then merge
  // c&p | c&!p into c, to a fixpoint
  auto literals = [](const Cube& c) { return __builtin_popcountll(c.pos) + __builtin_popcountll(c.neg); };
  for (;;) {
    std::vector<std::pair<int, Cube>> keyed;
    keyed.reserve(cubes.size());
    for (const Cube& c : cubes) keyed.emplace_back(literals(c), c);
    std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) {
      return a.first != b.first ? a.first < b.first : a.second < b.second;
    });
    cubes.clear();
    for (const auto& kc : keyed)
      if (cubes.empty() || cubes.back() != kc.second) cubes.push_back(kc.second);
    std::vector<Cube> kept;
    for (const Cube& c : cubes) {
      bool implied = false;
      for (const Cube& k : kept)
        if (c.implies(k)) {
          implied = true;
          break;
        }
      if (!implied) kept.push_back(c);
    }
    bool merged = false;
    for (std::size_t i = 0; i < kept.size() && !merged; ++i)
      for (std::size_t j = i + 1; j < kept.size() && !merged; ++j) {
        const Cube& a = kept[i];
        const Cube& b = kept[j];
        std::uint64_t diff_pos = a.pos ^ b.pos, diff_neg = a.neg ^ b.neg;
        if (diff_pos && diff_pos == diff_neg && __builtin_popcountll(diff_pos) == 1 &&
            (a.pos & diff_pos) == (b.neg & diff_pos)) {
          Cube m{a.pos & ~diff_pos, a.neg & ~diff_pos};
          kept.erase(kept.begin() + static_cast<long>(j));
          kept[i] = m;
          merged = true;
        }
      }
    cubes = std::move(kept);
    if (!merged) return;
  }
}

BuchiAutomaton simplifyBa(const BuchiAutomaton& in) {
  BuchiAutomaton ba = in;
  const int n = ba.stateCount();
  for (auto& es : ba.edges)
    for (auto& e : es) simplifyLabel(e.label);
  // trim: reachable from the initial state and able to reach an accepting cycle
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(n)), radj(static_cast<std::size_t>(n));
  for (int q = 0; q < n; ++q)
    for (const auto& e : ba.edges[static_cast<std::size_t>(q)])
      if (!e.label.empty()) {
        adj[static_cast<std::size_t>(q)].push_back(e.dst);
        radj[static_cast<std::size_t>(e.dst)].push_back(q);
      }
  auto scc = detail::stronglyConnected(adj);
  std::vector<char> good(static_cast<std::size_t>(n), 0);
  std::vector<int> todo;
  for (int q = 0; q < n; ++q)
    if (ba.accepting[static_cast<std::size_t>(q)] && detail::onCycle(adj, scc, q)) {
      good[static_cast<std::size_t>(q)] = 1;
      todo.push_back(q);
    }
  while (!todo.empty()) {
    int q = todo.back();
    todo.pop_back();
    for (int p : radj[static_cast<std::size_t>(q)])
      if (!good[static_cast<std::size_t>(p)]) {
        good[static_cast<std::size_t>(p)] = 1;
        todo.push_back(p);
      }
  }
  // An accepting state whose predecessors are all accepting (and which has no self-loop) need not
  // be: a run through it infinitely often passes them infinitely often. One at a time, so that a
  // state keeps its mark when it is the last witness.
  for (int q = 0; q < n; ++q) {
    if (!ba.accepting[static_cast<std::size_t>(q)] || !good[static_cast<std::size_t>(q)]) continue;
    bool ok = !radj[static_cast<std::size_t>(q)].empty();
    for (int p : radj[static_cast<std::size_t>(q)])
      if (p == q || !ba.accepting[static_cast<std::size_t>(p)]) ok = false;
    if (ok) ba.accepting[static_cast<std::size_t>(q)] = false;
  }
  BuchiAutomaton out;
  out.atoms = ba.atoms;
  out.formula = ba.formula;
  if (!good[static_cast<std::size_t>(ba.initial)]) {
    out.accepting = {false};
    out.edges = {{}};
    return out;
  }
  // bisimulation quotient, starting from the accepting / non-accepting partition
  std::vector<int> cls(static_cast<std::size_t>(n));
  for (int q = 0; q < n; ++q) cls[static_cast<std::size_t>(q)] = good[static_cast<std::size_t>(q)] ? (ba.accepting[static_cast<std::size_t>(q)] ? 1 : 0) : 2;
  int classes = 0;
  for (;;) {
    std::map<std::vector<std::tuple<int, std::uint64_t, std::uint64_t>>, int> index;
    std::vector<int> next(static_cast<std::size_t>(n));
    for (int q = 0; q < n; ++q) {
      std::vector<std::tuple<int, std::uint64_t, std::uint64_t>> sig;
      sig.emplace_back(-1 - cls[static_cast<std::size_t>(q)], 0, 0);
      for (const auto& e : ba.edges[static_cast<std::size_t>(q)])
        if (good[static_cast<std::size_t>(e.dst)])
          for (const auto& c : e.label) sig.emplace_back(cls[static_cast<std::size_t>(e.dst)], c.pos, c.neg);
      std::sort(sig.begin() + 1, sig.end());
      sig.erase(std::unique(sig.begin() + 1, sig.end()), sig.end());
      next[static_cast<std::size_t>(q)] = index.emplace(std::move(sig), static_cast<int>(index.size())).first->second;
    }
    int k = static_cast<int>(index.size());
    cls = std::move(next);
    if (k == classes) break;
    classes = k;
  }
  // breadth-first numbering of the quotient from the initial state
  std::vector<int> rep(static_cast<std::size_t>(classes), -1);
  for (int q = 0; q < n; ++q)
    if (rep[static_cast<std::size_t>(cls[static_cast<std::size_t>(q)])] < 0) rep[static_cast<std::size_t>(cls[static_cast<std::size_t>(q)])] = q;
  std::vector<int> num(static_cast<std::size_t>(classes), -1);
  std::deque<int> bfs{cls[static_cast<std::size_t>(ba.initial)]};
  int count = 0;
  num[static_cast<std::size_t>(bfs.front())] = count++;
  std::vector<int> order{bfs.front()};
  while (!bfs.empty()) {
    int c = bfs.front();
    bfs.pop_front();
    for (const auto& e : ba.edges[static_cast<std::size_t>(rep[static_cast<std::size_t>(c)])]) {
      if (!good[static_cast<std::size_t>(e.dst)] || e.label.empty()) continue;
      int d = cls[static_cast<std::size_t>(e.dst)];
      if (num[static_cast<std::size_t>(d)] < 0) {
        num[static_cast<std::size_t>(d)] = count++;
        order.push_back(d);
        bfs.push_back(d);
      }
    }
  }
  out.initial = 0;
  out.accepting.assign(static_cast<std::size_t>(count), false);
  out.edges.assign(static_cast<std::size_t>(count), {});
  for (int c : order) {
    int q = rep[static_cast<std::size_t>(c)];
    int nq = num[static_cast<std::size_t>(c)];
    out.accepting[static_cast<std::size_t>(nq)] = ba.accepting[static_cast<std::size_t>(q)];
    std::map<int, std::vector<Cube>> by_dst;
    for (const auto& e : ba.edges[static_cast<std::size_t>(q)]) {
      if (!good[static_cast<std::size_t>(e.dst)] || e.label.empty()) continue;
      auto& v = by_dst[num[static_cast<std::size_t>(cls[static_cast<std::size_t>(e.dst)])]];
      v.insert(v.end(), e.label.begin(), e.label.end());
    }
    for (auto& [d, cubes] : by_dst) {
      simplifyLabel(cubes);
      out.edges[static_cast<std::size_t>(nq)].push_back(BuchiEdge{d, cubes});
    }
  }
  return out;
}

void collectAtoms(Formula f, std::set<int>& atoms) {
  if (f->op == LtlOp::Atom) atoms.insert(f->atom);
  for (Formula k : f->kids) collectAtoms(k, atoms);
}

// Copies f into a fresh context with atoms in name order and And/Or operands in the order of a
// structural hash, so the output depends on the formula only (not on the history of its context
// nor on how the user ordered commutative operands).
class CanonicalCopy {
 public:
  CanonicalCopy(const LtlContext& src, LtlContext& dst) : src_(src), dst_(dst) {}

  Formula run(Formula f) {
    auto it = copy_.find(f->id);
    if (it != copy_.end()) return it->second;
    std::vector<Formula> kids = f->kids;
    if (f->op == LtlOp::And || f->op == LtlOp::Or) {
      // text order first: acceptance sets are numbered in this order, and the level counter of the
      // degeneralization visits them in it (GF(grasp_1 & F release_1_r1) & GF(grasp_2 & ...)
      // then cycles through grasp_1, release_1_r1, grasp_2, ... as written)
      std::vector<std::pair<std::pair<std::string, std::uint64_t>, Formula>> keyed;
      for (Formula k : kids) keyed.push_back({{toString(src_, k), hash(k)}, k});
      std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      for (std::size_t i = 0; i < kids.size(); ++i) kids[i] = keyed[i].second;
    }
    std::vector<Formula> nk;
    for (Formula k : kids) nk.push_back(run(k));
    Formula r;
    switch (f->op) {
      case LtlOp::True: r = dst_.top(); break;
      case LtlOp::False: r = dst_.bottom(); break;
      case LtlOp::Atom: r = dst_.atom(src_.atomName(f->atom)); break;
      case LtlOp::Not: case LtlOp::Next: case LtlOp::Finally: case LtlOp::Globally: r = dst_.unary(f->op, nk[0]); break;
      case LtlOp::And: r = dst_.conj(nk); break;
      case LtlOp::Or: r = dst_.disj(nk); break;
      default: r = dst_.binary(f->op, nk[0], nk[1]);
    }
    copy_.emplace(f->id, r);
    return r;
  }

 private:
  std::uint64_t hash(Formula f) {
    auto it = hash_.find(f->id);
    if (it != hash_.end()) return it->second;
    std::uint64_t h = 1469598103934665603ull ^ (static_cast<std::uint64_t>(f->op) * 0x100000001b3ull);
    if (f->op == LtlOp::Atom)
      for (char ch : src_.atomName(f->atom)) h = (h ^ static_cast<unsigned char>(ch)) * 0x100000001b3ull;
    std::vector<std::uint64_t> ks;
    for (Formula k : f->kids) ks.push_back(hash(k));
    if (f->op == LtlOp::And || f->op == LtlOp::Or) std::sort(ks.begin(), ks.end());
    for (auto k : ks) h = (h ^ k) * 0x100000001b3ull + 0x9e3779b97f4a7c15ull;
    hash_.emplace(f->id, h);
    return h;
  }
  const LtlContext& src_;
  LtlContext& dst_;
  std::unordered_map<int, Formula> copy_;
  std::unordered_map<int, std::uint64_t> hash_;
};

}  // namespace

BuchiAutomaton translate(LtlContext& user_ctx, Formula user_f, const TranslateOptions& options, TranslationStats* stats) {
  auto t0 = std::chrono::steady_clock::now();
  std::set<int> user_atoms;
  collectAtoms(user_f, user_atoms);
  if (user_atoms.size() > 64)
    throw std::invalid_argument("formula has " + std::to_string(user_atoms.size()) + " distinct atoms; at most 64 are supported");
  LtlContext ctx;
  {
    std::vector<std::string> names;
    for (int a : user_atoms) names.push_back(user_ctx.atomName(a));
    std::sort(names.begin(), names.end());
    for (const auto& n : names) ctx.atom(n);
  }
  CanonicalCopy copier(user_ctx, ctx);
  Formula f = copier.run(user_f);
  std::set<int> used;
  collectAtoms(f, used);
  std::vector<std::string> atoms;
  std::vector<int> atom_map(static_cast<std::size_t>(ctx.atomCount()), -1);
  for (int a : used) {
    atom_map[static_cast<std::size_t>(a)] = static_cast<int>(atoms.size());
    atoms.push_back(ctx.atomName(a));
  }
  Formula g = toNnf(ctx, f);
  if (options.rewrite) g = simplifyNnf(ctx, g);
  Translator tr(ctx, atom_map, options);
  Gba gba = tr.buildGba(g, stats);
  if (options.simplify)
    for (int i = 0; i < 6 && simplifyGbaOnce(gba); ++i) {
    }
  if (stats) stats->gba_states_simplified = static_cast<int>(gba.out.size());
  BuchiAutomaton ba = degeneralize(gba, atoms, options.max_states);
  if (options.simplify) ba = simplifyBa(ba);
  ba.atoms = atoms;
  ba.formula = toString(ctx, f, LtlSyntax::Spot);
  if (stats) {
    stats->rewritten = toString(ctx, g, LtlSyntax::Spot);
    stats->ba_states = ba.stateCount();
    stats->ba_edges = ba.edgeCount();
    stats->ba_cubes = ba.cubeCount();
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return ba;
}

BuchiAutomaton translateLtl(const std::string& text, const ParseOptions& parse, const TranslateOptions& options,
                            TranslationStats* stats) {
  LtlContext ctx;
  Formula f = parseLtl(ctx, text, parse);
  return translate(ctx, f, options, stats);
}

}  // namespace rimp::symbolic

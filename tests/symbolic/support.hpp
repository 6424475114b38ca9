// Seeded generators shared by the symbolic tests and the benchmark: random formulas (full LTL or
// the task fragment) and random lasso words.
#pragma once

#include "rimp/symbolic/buchi.hpp"
#include "rimp/symbolic/ltl.hpp"

#include <algorithm>
#include <random>
#include <unordered_map>
#include <string>
#include <vector>

namespace rimp::symbolic::test_support {

inline std::vector<std::string> atomNames(int n) {
  std::vector<std::string> v;
  for (int i = 0; i < n; ++i) v.push_back(std::string(1, static_cast<char>('a' + i)));
  return v;
}

/// A random formula with about `size` nodes. Task fragment: no X, no negation, no -> / <->.
inline Formula randomFormula(LtlContext& ctx, std::mt19937_64& rng, int size,
                             const std::vector<std::string>& atoms, bool task) {
  auto pick = [&](int n) { return static_cast<int>(std::uniform_int_distribution<int>(0, n - 1)(rng)); };
  if (size <= 1) {
    int r = pick(20);
    if (r == 0) return ctx.top();
    if (r == 1) return ctx.bottom();
    return ctx.atom(atoms[static_cast<std::size_t>(pick(static_cast<int>(atoms.size())))]);
  }
  if (size == 2 || pick(3) == 0) {
    static const LtlOp full[] = {LtlOp::Not, LtlOp::Next, LtlOp::Finally, LtlOp::Globally};
    static const LtlOp frag[] = {LtlOp::Finally, LtlOp::Globally};
    LtlOp op = task ? frag[pick(2)] : full[pick(4)];
    return ctx.unary(op, randomFormula(ctx, rng, size - 1, atoms, task));
  }
  static const LtlOp full[] = {LtlOp::And, LtlOp::Or, LtlOp::Implies, LtlOp::Equiv, LtlOp::Until,
                               LtlOp::Release, LtlOp::WeakUntil, LtlOp::StrongRelease, LtlOp::And, LtlOp::Or};
  static const LtlOp frag[] = {LtlOp::And, LtlOp::Or, LtlOp::Until, LtlOp::Release, LtlOp::WeakUntil,
                               LtlOp::StrongRelease, LtlOp::And, LtlOp::Or};
  LtlOp op = task ? frag[pick(8)] : full[pick(10)];
  int left = 1 + pick(size - 2);
  Formula a = randomFormula(ctx, rng, left, atoms, task);
  Formula b = randomFormula(ctx, rng, size - 1 - left, atoms, task);
  return ctx.binary(op, a, b);
}

inline LassoWord randomLasso(std::mt19937_64& rng, const std::vector<std::string>& atoms, int max_prefix = 4,
                             int max_cycle = 4) {
  auto letter = [&]() {
    std::vector<std::string> l;
    for (const auto& a : atoms)
      if (rng() & 1u) l.push_back(a);
    return l;
  };
  LassoWord w;
  int p = static_cast<int>(rng() % static_cast<std::uint64_t>(max_prefix + 1));
  int c = 1 + static_cast<int>(rng() % static_cast<std::uint64_t>(max_cycle));
  for (int i = 0; i < p; ++i) w.prefix.push_back(letter());
  for (int i = 0; i < c; ++i) w.cycle.push_back(letter());
  return w;
}

}  // namespace rimp::symbolic::test_support

namespace rimp::symbolic::test_support {

/// Direct LTL semantics on a lasso word (independent of any automaton): for each subformula the
/// truth value at every position of prefix·cycle, with U as a least and R as a greatest fixpoint
/// around the cycle.
class LassoEvaluator {
 public:
  LassoEvaluator(const LtlContext& ctx, const LassoWord& w) : ctx_(ctx), w_(w) {
    P_ = static_cast<int>(w.prefix.size());
    L_ = P_ + static_cast<int>(w.cycle.size());
  }
  bool holds(Formula f) { return values(f)[0]; }

 private:
  const LtlContext& ctx_;
  const LassoWord& w_;
  int P_{0}, L_{0};
  std::unordered_map<int, std::vector<bool>> memo_;

  int succ(int i) const { return i + 1 < L_ ? i + 1 : P_; }
  const std::vector<std::string>& letter(int i) const {
    return i < P_ ? w_.prefix[static_cast<std::size_t>(i)] : w_.cycle[static_cast<std::size_t>(i - P_)];
  }

  const std::vector<bool>& values(Formula f) {
    auto it = memo_.find(f->id);
    if (it != memo_.end()) return it->second;
    std::vector<bool> v(static_cast<std::size_t>(L_));
    auto at = [&](Formula g, int i) { return values(g)[static_cast<std::size_t>(i)]; };
    auto fix = [&](bool init, auto step) {
      std::vector<bool> cur(static_cast<std::size_t>(L_), init);
      for (int round = 0; round <= L_ + 1; ++round)
        for (int i = L_ - 1; i >= 0; --i) cur[static_cast<std::size_t>(i)] = step(i, cur[static_cast<std::size_t>(succ(i))]);
      return cur;
    };
    const auto& k = f->kids;
    switch (f->op) {
      case LtlOp::True: v.assign(v.size(), true); break;
      case LtlOp::False: break;
      case LtlOp::Atom:
        for (int i = 0; i < L_; ++i) {
          const auto& l = letter(i);
          v[static_cast<std::size_t>(i)] = std::find(l.begin(), l.end(), ctx_.atomName(f->atom)) != l.end();
        }
        break;
      case LtlOp::Not: for (int i = 0; i < L_; ++i) v[static_cast<std::size_t>(i)] = !at(k[0], i); break;
      case LtlOp::And:
        for (int i = 0; i < L_; ++i) {
          bool b = true;
          for (Formula x : k) b = b && at(x, i);
          v[static_cast<std::size_t>(i)] = b;
        }
        break;
      case LtlOp::Or:
        for (int i = 0; i < L_; ++i) {
          bool b = false;
          for (Formula x : k) b = b || at(x, i);
          v[static_cast<std::size_t>(i)] = b;
        }
        break;
      case LtlOp::Implies: for (int i = 0; i < L_; ++i) v[static_cast<std::size_t>(i)] = !at(k[0], i) || at(k[1], i); break;
      case LtlOp::Equiv: for (int i = 0; i < L_; ++i) v[static_cast<std::size_t>(i)] = at(k[0], i) == at(k[1], i); break;
      case LtlOp::Next: for (int i = 0; i < L_; ++i) v[static_cast<std::size_t>(i)] = at(k[0], succ(i)); break;
      case LtlOp::Finally: v = fix(false, [&](int i, bool nx) { return at(k[0], i) || nx; }); break;
      case LtlOp::Globally: v = fix(true, [&](int i, bool nx) { return at(k[0], i) && nx; }); break;
      case LtlOp::Until: v = fix(false, [&](int i, bool nx) { return at(k[1], i) || (at(k[0], i) && nx); }); break;
      case LtlOp::Release: v = fix(true, [&](int i, bool nx) { return at(k[1], i) && (at(k[0], i) || nx); }); break;
      case LtlOp::WeakUntil:  // a W b = b R (a | b): greatest fixpoint
        v = fix(true, [&](int i, bool nx) { return at(k[1], i) || (at(k[0], i) && nx); });
        break;
      case LtlOp::StrongRelease:  // a M b = b U (a & b): least fixpoint
        v = fix(false, [&](int i, bool nx) { return at(k[1], i) && (at(k[0], i) || nx); });
        break;
    }
    return memo_.emplace(f->id, std::move(v)).first->second;
  }
};

}  // namespace rimp::symbolic::test_support

// Seeded generators shared by the symbolic tests and the benchmark: random formulas (full LTL or
// the task fragment) and random lasso words.
#pragma once

#include "rimp/symbolic/buchi.hpp"
#include "rimp/symbolic/ltl.hpp"

#include <random>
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

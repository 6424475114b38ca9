#include "rimp/symbolic/rewrite.hpp"

#include <algorithm>
#include <functional>
#include <unordered_map>

namespace rimp::symbolic {

bool isFinallyForm(Formula f) { return f->op == LtlOp::Until && f->kids[0]->op == LtlOp::True; }
bool isGloballyForm(Formula f) { return f->op == LtlOp::Release && f->kids[0]->op == LtlOp::False; }
bool isGfForm(Formula f) { return isGloballyForm(f) && isFinallyForm(f->kids[1]); }
bool isFgForm(Formula f) { return isFinallyForm(f) && isGloballyForm(f->kids[1]); }

namespace {

std::uint64_t pairKey(Formula a, Formula b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a->id)) << 32) |
         static_cast<std::uint32_t>(b->id);
}

class Nnf {
 public:
  explicit Nnf(LtlContext& c) : ctx(c) {}
  LtlContext& ctx;
  std::unordered_map<std::uint64_t, Formula> memo;

  Formula run(Formula f, bool neg) {
    std::uint64_t key = (static_cast<std::uint64_t>(f->id) << 1) | (neg ? 1u : 0u);
    auto it = memo.find(key);
    if (it != memo.end()) return it->second;
    Formula r = compute(f, neg);
    memo.emplace(key, r);
    return r;
  }

 private:
  Formula compute(Formula f, bool neg) {
    const auto& k = f->kids;
    switch (f->op) {
      case LtlOp::True: return neg ? ctx.bottom() : ctx.top();
      case LtlOp::False: return neg ? ctx.top() : ctx.bottom();
      case LtlOp::Atom: return neg ? ctx.negation(f) : f;
      case LtlOp::Not: return run(k[0], !neg);
      case LtlOp::And:
      case LtlOp::Or: {
        std::vector<Formula> kids;
        for (Formula x : k) kids.push_back(run(x, neg));
        bool conj = (f->op == LtlOp::And) != neg;
        return conj ? ctx.conj(std::move(kids)) : ctx.disj(std::move(kids));
      }
      case LtlOp::Implies:
        if (!neg) return ctx.disj({run(k[0], true), run(k[1], false)});
        return ctx.conj({run(k[0], false), run(k[1], true)});
      case LtlOp::Equiv:
        if (!neg)
          return ctx.disj({ctx.conj({run(k[0], false), run(k[1], false)}),
                           ctx.conj({run(k[0], true), run(k[1], true)})});
        return ctx.disj({ctx.conj({run(k[0], false), run(k[1], true)}),
                         ctx.conj({run(k[0], true), run(k[1], false)})});
      case LtlOp::Next: return ctx.unary(LtlOp::Next, run(k[0], neg));
      case LtlOp::Finally:  // F a = true U a; !F a = false R !a
        return neg ? ctx.binary(LtlOp::Release, ctx.bottom(), run(k[0], true))
                   : ctx.binary(LtlOp::Until, ctx.top(), run(k[0], false));
      case LtlOp::Globally:
        return neg ? ctx.binary(LtlOp::Until, ctx.top(), run(k[0], true))
                   : ctx.binary(LtlOp::Release, ctx.bottom(), run(k[0], false));
      case LtlOp::Until:
        return neg ? ctx.binary(LtlOp::Release, run(k[0], true), run(k[1], true))
                   : ctx.binary(LtlOp::Until, run(k[0], false), run(k[1], false));
      case LtlOp::Release:
        return neg ? ctx.binary(LtlOp::Until, run(k[0], true), run(k[1], true))
                   : ctx.binary(LtlOp::Release, run(k[0], false), run(k[1], false));
      case LtlOp::WeakUntil:  // a W b = b R (a | b); !(a W b) = !b U (!a & !b)
        if (!neg) return ctx.binary(LtlOp::Release, run(k[1], false), ctx.disj({run(k[0], false), run(k[1], false)}));
        return ctx.binary(LtlOp::Until, run(k[1], true), ctx.conj({run(k[0], true), run(k[1], true)}));
      case LtlOp::StrongRelease:  // a M b = b U (a & b); !(a M b) = !b R (!a | !b)
        if (!neg) return ctx.binary(LtlOp::Until, run(k[1], false), ctx.conj({run(k[0], false), run(k[1], false)}));
        return ctx.binary(LtlOp::Release, run(k[1], true), ctx.disj({run(k[0], true), run(k[1], true)}));
    }
    return f;
  }
};

class Implication {
 public:
  explicit Implication(LtlContext& c) : ctx(c) {}
  LtlContext& ctx;
  std::unordered_map<std::uint64_t, bool> memo;

  bool implies(Formula a, Formula b) {
    if (a == b || b->op == LtlOp::True || a->op == LtlOp::False) return true;
    std::uint64_t key = pairKey(a, b);
    auto it = memo.find(key);
    if (it != memo.end()) return it->second;
    memo.emplace(key, false);  // cycles cannot occur (operands are smaller), but stay safe
    bool r = compute(a, b);
    memo[key] = r;
    return r;
  }

 private:
  bool compute(Formula a, Formula b) {
    if (a->op == LtlOp::Or)
      return std::all_of(a->kids.begin(), a->kids.end(), [&](Formula k) { return implies(k, b); });
    if (b->op == LtlOp::And)
      return std::all_of(b->kids.begin(), b->kids.end(), [&](Formula k) { return implies(a, k); });
    if (a->op == LtlOp::And &&
        std::any_of(a->kids.begin(), a->kids.end(), [&](Formula k) { return implies(k, b); }))
      return true;
    if (b->op == LtlOp::Or &&
        std::any_of(b->kids.begin(), b->kids.end(), [&](Formula k) { return implies(a, k); }))
      return true;
    if (b->op == LtlOp::Until) {  // a => psi gives a => phi U psi
      if (implies(a, b->kids[1])) return true;
      if (a->op == LtlOp::Until && implies(a->kids[0], b->kids[0]) && implies(a->kids[1], b->kids[1]))
        return true;
    }
    if (a->op == LtlOp::Until && implies(a->kids[0], b) && implies(a->kids[1], b)) return true;
    if (b->op == LtlOp::Release) {  // phi & psi => phi R psi
      if (implies(a, b->kids[0]) && implies(a, b->kids[1])) return true;
      if (a->op == LtlOp::Release && implies(a->kids[0], b->kids[0]) && implies(a->kids[1], b->kids[1]))
        return true;
    }
    if (a->op == LtlOp::Release && implies(a->kids[1], b)) return true;  // phi R psi => psi
    if (a->op == LtlOp::Next && b->op == LtlOp::Next) return implies(a->kids[0], b->kids[0]);
    return false;
  }
};

class Simplifier {
 public:
  Simplifier(LtlContext& c, RewriteStats* s) : ctx(c), stats(s), imp(c), nnf(c) {}

  Formula run(Formula f) {
    auto it = memo.find(f->id);
    if (it != memo.end()) return it->second;
    if (++depth > 400) {  // guards against a non-terminating rule set: stop rewriting, stay correct
      --depth;
      return f;
    }
    Formula r;
    switch (f->op) {
      case LtlOp::And:
      case LtlOp::Or: {
        std::vector<Formula> kids;
        for (Formula k : f->kids) kids.push_back(run(k));
        r = f->op == LtlOp::And ? mkAnd(std::move(kids)) : mkOr(std::move(kids));
        break;
      }
      case LtlOp::Next: r = mkNext(run(f->kids[0])); break;
      case LtlOp::Until: r = mkUntil(run(f->kids[0]), run(f->kids[1])); break;
      case LtlOp::Release: r = mkRelease(run(f->kids[0]), run(f->kids[1])); break;
      default: r = f;
    }
    --depth;
    memo.emplace(f->id, r);
    return r;
  }

 private:
  LtlContext& ctx;
  RewriteStats* stats;
  Implication imp;
  Nnf nnf;
  std::unordered_map<int, Formula> memo;
  int depth{0};

  void fire(const char* rule) {
    if (stats) ++stats->fired[rule];
  }
  Formula neg(Formula f) { return nnf.run(f, true); }
  Formula F(Formula x) { return mkUntil(ctx.top(), x); }
  Formula G(Formula x) { return mkRelease(ctx.bottom(), x); }

  Formula mkNext(Formula x) {
    if (x->op == LtlOp::True || x->op == LtlOp::False) {
      fire("X-constant");
      return x;
    }
    return ctx.unary(LtlOp::Next, x);
  }

  // Common part of the n-ary rules: flatten, units, dedup, complements, syntactic implication.
  // Returns false when the whole operator collapsed to `absorbing`.
  bool boolPrepare(std::vector<Formula>& kids, bool is_and) {
    LtlOp self = is_and ? LtlOp::And : LtlOp::Or;
    LtlOp unit = is_and ? LtlOp::True : LtlOp::False;
    LtlOp absorb = is_and ? LtlOp::False : LtlOp::True;
    std::vector<Formula> flat;
    for (Formula k : kids) {
      if (k->op == self) flat.insert(flat.end(), k->kids.begin(), k->kids.end());
      else flat.push_back(k);
    }
    std::sort(flat.begin(), flat.end(), [](Formula a, Formula b) { return a->id < b->id; });
    flat.erase(std::unique(flat.begin(), flat.end()), flat.end());
    std::vector<Formula> out;
    for (Formula k : flat) {
      if (k->op == absorb) {
        fire("boolean-absorb");
        return false;
      }
      if (k->op == unit) {
        fire("boolean-unit");
        continue;
      }
      out.push_back(k);
    }
    // complements: a & b = false when a => !b; a | b = true when !a => b
    if (out.size() <= 24) {
      for (std::size_t i = 0; i < out.size(); ++i)
        for (std::size_t j = i + 1; j < out.size(); ++j) {
          bool hit = is_and ? imp.implies(out[i], neg(out[j])) : imp.implies(neg(out[i]), out[j]);
          if (hit) {
            fire(is_and ? "and-contradiction" : "or-tautology");
            return false;
          }
        }
    }
    // implication: in a conjunction drop b when another kept a => b; in a disjunction drop a when
    // a => another kept b.
    std::vector<bool> gone(out.size(), false);
    for (std::size_t j = 0; j < out.size(); ++j) {
      for (std::size_t i = 0; i < out.size(); ++i) {
        if (i == j || gone[i]) continue;
        bool hit = is_and ? imp.implies(out[i], out[j]) : imp.implies(out[j], out[i]);
        if (hit) {
          gone[j] = true;
          fire(is_and ? "and-implication" : "or-implication");
          break;
        }
      }
    }
    kids.clear();
    for (std::size_t i = 0; i < out.size(); ++i)
      if (!gone[i]) kids.push_back(out[i]);
    return true;
  }

  // Groups kids by key (nullptr = not groupable); returns true and replaces a group by its merge.
  template <class KeyFn, class MergeFn>
  bool mergeGroups(std::vector<Formula>& kids, KeyFn key, MergeFn merge, const char* rule) {
    for (std::size_t i = 0; i < kids.size(); ++i) {
      Formula ki = key(kids[i]);
      if (!ki) continue;
      std::vector<std::size_t> group{i};
      for (std::size_t j = i + 1; j < kids.size(); ++j)
        if (key(kids[j]) == ki) group.push_back(j);
      if (group.size() < 2) continue;
      std::vector<Formula> members;
      for (std::size_t g : group) members.push_back(kids[g]);
      Formula merged = merge(members);
      std::vector<Formula> rest;
      for (std::size_t j = 0; j < kids.size(); ++j)
        if (std::find(group.begin(), group.end(), j) == group.end()) rest.push_back(kids[j]);
      rest.push_back(merged);
      kids = std::move(rest);
      fire(rule);
      return true;
    }
    return false;
  }

  Formula mkAnd(std::vector<Formula> kids) {
    for (;;) {
      if (!boolPrepare(kids, true)) return ctx.bottom();
      if (kids.size() <= 1) return kids.empty() ? ctx.top() : kids[0];
      // X a & X b = X(a & b)
      if (mergeGroups(kids, [&](Formula f) { return f->op == LtlOp::Next ? ctx.top() : nullptr; },
                      [&](const std::vector<Formula>& m) {
                        std::vector<Formula> in;
                        for (Formula f : m) in.push_back(f->kids[0]);
                        return mkNext(mkAnd(in));
                      },
                      "X-and"))
        continue;
      // (a U c) & (b U c) = (a & b) U c
      if (mergeGroups(kids, [&](Formula f) { return f->op == LtlOp::Until ? f->kids[1] : nullptr; },
                      [&](const std::vector<Formula>& m) {
                        std::vector<Formula> in;
                        for (Formula f : m) in.push_back(f->kids[0]);
                        return mkUntil(mkAnd(in), m[0]->kids[1]);
                      },
                      "U-and-shared-right"))
        continue;
      // (c R a) & (c R b) = c R (a & b); not for G F x, which stays apart so that every
      // recurrence keeps its own acceptance mark (no subset construction over pending F's).
      if (mergeGroups(kids,
                      [&](Formula f) {
                        if (f->op != LtlOp::Release) return Formula(nullptr);
                        if (isGloballyForm(f) && isFinallyForm(f->kids[1])) return Formula(nullptr);
                        return f->kids[0];
                      },
                      [&](const std::vector<Formula>& m) {
                        std::vector<Formula> in;
                        for (Formula f : m) in.push_back(f->kids[1]);
                        return mkRelease(m[0]->kids[0], mkAnd(in));
                      },
                      "R-and-shared-left"))
        continue;
      // FG a & FG b = FG(a & b)
      if (mergeGroups(kids, [&](Formula f) { return isFgForm(f) ? ctx.top() : nullptr; },
                      [&](const std::vector<Formula>& m) {
                        std::vector<Formula> in;
                        for (Formula f : m) in.push_back(f->kids[1]->kids[1]);
                        return F(G(mkAnd(in)));
                      },
                      "FG-and"))
        continue;
      return ctx.conj(kids);
    }
  }

  Formula mkOr(std::vector<Formula> kids) {
    for (;;) {
      if (!boolPrepare(kids, false)) return ctx.top();
      if (kids.size() <= 1) return kids.empty() ? ctx.bottom() : kids[0];
      if (mergeGroups(kids, [&](Formula f) { return f->op == LtlOp::Next ? ctx.top() : nullptr; },
                      [&](const std::vector<Formula>& m) {
                        std::vector<Formula> in;
                        for (Formula f : m) in.push_back(f->kids[0]);
                        return mkNext(mkOr(in));
                      },
                      "X-or"))
        continue;
      // (c U a) | (c U b) = c U (a | b)
      if (mergeGroups(kids, [&](Formula f) { return f->op == LtlOp::Until ? f->kids[0] : nullptr; },
                      [&](const std::vector<Formula>& m) {
                        std::vector<Formula> in;
                        for (Formula f : m) in.push_back(f->kids[1]);
                        return mkUntil(m[0]->kids[0], mkOr(in));
                      },
                      "U-or-shared-left"))
        continue;
      // GF a | GF b = GF(a | b)
      if (mergeGroups(kids, [&](Formula f) { return isGfForm(f) ? ctx.top() : nullptr; },
                      [&](const std::vector<Formula>& m) {
                        std::vector<Formula> in;
                        for (Formula f : m) in.push_back(f->kids[1]->kids[1]);
                        return G(F(mkOr(in)));
                      },
                      "GF-or"))
        continue;
      // (a R c) | (b R c) = (a | b) R c
      if (mergeGroups(kids, [&](Formula f) { return f->op == LtlOp::Release && !isGfForm(f) ? f->kids[1] : nullptr; },
                      [&](const std::vector<Formula>& m) {
                        std::vector<Formula> in;
                        for (Formula f : m) in.push_back(f->kids[0]);
                        return mkRelease(mkOr(in), m[0]->kids[1]);
                      },
                      "R-or-shared-right"))
        continue;
      return ctx.disj(kids);
    }
  }

  Formula mkUntil(Formula a, Formula b) {
    if (b->op == LtlOp::True || b->op == LtlOp::False) {
      fire("U-constant-right");
      return b;
    }
    if (a->op == LtlOp::False) {
      fire("U-false-left");
      return b;
    }
    if (imp.implies(a, b)) {  // a => b: a U b = b
      fire("U-implied");
      return b;
    }
    if (b->op == LtlOp::Until && b->kids[0] == a) {  // a U (a U b) = a U b (FF = F)
      fire("U-idempotent");
      return b;
    }
    if (a->op == LtlOp::True) {
      if (b->op == LtlOp::Until) {  // F(c U x) = F x
        fire("F-of-U");
        return F(b->kids[1]);
      }
      if (isGfForm(b)) {  // FGF x = GF x
        fire("FGF");
        return b;
      }
    }
    return ctx.binary(LtlOp::Until, a, b);
  }

  Formula mkRelease(Formula a, Formula b) {
    if (b->op == LtlOp::True || b->op == LtlOp::False) {
      fire("R-constant-right");
      return b;
    }
    if (a->op == LtlOp::True) {
      fire("R-true-left");
      return b;
    }
    if (imp.implies(b, a)) {  // b => a: a R b = b
      fire("R-implied");
      return b;
    }
    if (b->op == LtlOp::Release && b->kids[0] == a) {  // a R (a R b) = a R b (GG = G)
      fire("R-idempotent");
      return b;
    }
    if (a->op == LtlOp::False) {
      if (b->op == LtlOp::Release) {  // G(c R x) = G x
        fire("G-of-R");
        return G(b->kids[1]);
      }
      if (isFgForm(b)) {  // GFG x = FG x
        fire("GFG");
        return b;
      }
      if (isFinallyForm(b)) {
        Formula body = b->kids[1];
        if (body->op == LtlOp::Next) {  // GF X x = GF x
          fire("GFX");
          return G(F(body->kids[0]));
        }
        if (body->op == LtlOp::And) {
          // GF(a & F b) = GF a & GF b;  GF(a & GF b) = GF a & GF b;  GF(a & FG b) = GF a & FG b
          std::vector<Formula> rest, later;
          for (Formula k : body->kids) {
            if (isFinallyForm(k) || isGfForm(k) || isFgForm(k)) later.push_back(k);
            else rest.push_back(k);
          }
          if (!later.empty()) {
            fire("GF-and-split");
            // the immediate part first: node ids order the acceptance sets (grasp before release)
            std::vector<Formula> parts;
            if (!rest.empty()) parts.push_back(G(F(mkAnd(rest))));
            for (Formula k : later) parts.push_back(isFinallyForm(k) ? G(k) : k);
            return mkAnd(parts);
          }
        }
      }
      if (b->op == LtlOp::And) {  // G(a & F b) = G a & GF b
        std::vector<Formula> rest, parts;
        for (Formula k : b->kids) {
          if (isFinallyForm(k)) parts.push_back(G(k));
          else rest.push_back(k);
        }
        if (!parts.empty()) {
          fire("G-and-split");
          if (!rest.empty()) parts.push_back(G(mkAnd(rest)));
          return mkAnd(parts);
        }
      }
    }
    return ctx.binary(LtlOp::Release, a, b);
  }
};

}  // namespace

Formula toNnf(LtlContext& ctx, Formula f) {
  Nnf n(ctx);
  return n.run(f, false);
}

Formula negateNnf(LtlContext& ctx, Formula nnf) {
  Nnf n(ctx);
  return n.run(nnf, true);
}

Formula simplifyNnf(LtlContext& ctx, Formula nnf, RewriteStats* stats) {
  Simplifier s(ctx, stats);
  Formula cur = nnf;
  for (int i = 0; i < 8; ++i) {  // fixpoint: a rewrite can enable another one higher up
    Formula next = s.run(cur);
    if (next == cur) break;
    cur = next;
  }
  return cur;
}

const std::vector<std::string>& rewriteRuleNames() {
  static const std::vector<std::string> names{
      "X-constant", "boolean-absorb", "boolean-unit", "and-contradiction", "or-tautology",
      "and-implication", "or-implication", "X-and", "U-and-shared-right", "R-and-shared-left",
      "FG-and", "X-or", "U-or-shared-left", "GF-or", "R-or-shared-right", "U-constant-right",
      "U-false-left", "U-implied", "U-idempotent", "F-of-U", "FGF", "R-constant-right",
      "R-true-left", "R-implied", "R-idempotent", "G-of-R", "GFG", "GFX", "GF-and-split",
      "G-and-split"};
  return names;
}

bool syntacticImplies(LtlContext& ctx, Formula a, Formula b) {
  Implication i(ctx);
  return i.implies(a, b);
}

}  // namespace rimp::symbolic

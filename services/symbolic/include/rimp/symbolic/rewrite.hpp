// Formula rewriting before translation (symbolic.md, Section 2, steps 1-2).
#pragma once

#include "rimp/symbolic/ltl.hpp"

#include <map>
#include <string>
#include <vector>

namespace rimp::symbolic {

/// Desugars F, G, W, M, ->, <-> and pushes negations to the atoms. The result uses only
/// True, False, Atom, Not(Atom), And, Or, Next, Until, Release.
Formula toNnf(LtlContext& ctx, Formula f);

/// Negation of a formula already in negation normal form, again in negation normal form.
Formula negateNnf(LtlContext& ctx, Formula nnf);

/// Which rules fired, by name (the test suite checks each rule by product emptiness).
struct RewriteStats {
  std::map<std::string, int> fired;
};

/// Rewrites an NNF formula to a fixpoint: boolean units and complements, syntactic implication,
/// U/R/X sharing, temporal collapse (FF = F, GG = G, GFG = FG, FGF = GF, F(a U b) = F b,
/// G(a R b) = G b, FG a & FG b = FG(a & b), GF a | GF b = GF(a | b)), and the recurrence split
/// GF(a & F b) = GF a & GF b, G(a & F b) = G a & GF b.
Formula simplifyNnf(LtlContext& ctx, Formula nnf, RewriteStats* stats = nullptr);

/// Names of every rule simplifyNnf can fire (as counted in RewriteStats::fired).
const std::vector<std::string>& rewriteRuleNames();

/// Sound, incomplete check that a implies b (Somenzi & Bloem, CAV 2000), on NNF formulas.
bool syntacticImplies(LtlContext& ctx, Formula a, Formula b);

/// Helpers that recognise the derived forms inside NNF.
bool isFinallyForm(Formula f);       ///< true U x
bool isGloballyForm(Formula f);      ///< false R x
bool isGfForm(Formula f);            ///< false R (true U x)
bool isFgForm(Formula f);            ///< true U (false R x)

}  // namespace rimp::symbolic

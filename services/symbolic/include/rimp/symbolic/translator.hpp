// LTL to Büchi automaton translation after Gastin & Oddoux, "Fast LTL to Büchi automata
// translation", CAV 2001 (symbolic.md, Section 2): rewriting, very weak alternating automaton,
// transition-based generalized Büchi automaton built by grouped products, degeneralization.
#pragma once

#include "rimp/symbolic/buchi.hpp"
#include "rimp/symbolic/ltl.hpp"

#include <cstddef>
#include <stdexcept>
#include <string>

namespace rimp::symbolic {

/// Default state limit of a translation. A task over a dozen independent goals (F a1 & ... & F a12,
/// 4096 generalized states) stays under it; F a0 & ... & F a15 (65536 states, each with 65536
/// transitions) is refused in milliseconds instead of exhausting memory after tens of seconds.
inline constexpr int kDefaultMaxStates = 10000;

/// The translation would exceed TranslateOptions::max_states (generalized or Büchi states).
class StateLimitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TranslateOptions {
  bool rewrite{true};       ///< formula rewriting (step 2); off for checking the rules themselves
  bool simplify{true};      ///< automaton simplifications (steps 4-5)
  int max_states{kDefaultMaxStates};  ///< state limit (generalized and Büchi automaton); exceeded -> StateLimitError
};

struct TranslationStats {
  std::string rewritten;     ///< the formula actually translated (Spot syntax)
  int vwaa_states{0};        ///< alternating-automaton states (temporal subformulas)
  int acceptance_sets{0};    ///< generalized acceptance sets (U-states and G F states)
  int gba_states{0};         ///< generalized automaton before simplification
  std::size_t gba_transitions{0};
  int gba_states_simplified{0};
  int ba_states{0};
  std::size_t ba_edges{0};   ///< (source, destination) pairs
  std::size_t ba_cubes{0};   ///< cube-labelled transitions
  double seconds{0.0};
};

/// Translates a formula of `ctx` (any syntax the parser accepts). Atoms of the automaton are the
/// atoms of the formula, in the order of the context. Throws StateLimitError past max_states and
/// std::invalid_argument past 64 atoms or 256 temporal subformulas.
BuchiAutomaton translate(LtlContext& ctx, Formula f, const TranslateOptions& options = {},
                         TranslationStats* stats = nullptr);

/// Parses then translates; throws LtlParseError on bad input.
BuchiAutomaton translateLtl(const std::string& text, const ParseOptions& parse = {},
                            const TranslateOptions& options = {}, TranslationStats* stats = nullptr);

}  // namespace rimp::symbolic

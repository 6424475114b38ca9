// Büchi automata with cube labels, their writers (HOA v1, Spin never claim, DOT), a never-claim
// reader, and the language checks used by the tests (product emptiness, lasso acceptance).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace rimp::symbolic {

/// A conjunction of literals over at most 64 atoms: pos are the atoms that must hold, neg those that
/// must not. The empty cube is `true`.
struct Cube {
  std::uint64_t pos{0};
  std::uint64_t neg{0};
  bool consistent() const { return (pos & neg) == 0; }
  /// every letter satisfying *this satisfies `weaker`
  bool implies(const Cube& weaker) const {
    return (weaker.pos & ~pos) == 0 && (weaker.neg & ~neg) == 0;
  }
  bool satisfiedBy(std::uint64_t letter) const { return (pos & ~letter) == 0 && (neg & letter) == 0; }
  int positives() const { return __builtin_popcountll(pos); }
  Cube operator&(const Cube& o) const { return Cube{pos | o.pos, neg | o.neg}; }
  bool operator==(const Cube& o) const { return pos == o.pos && neg == o.neg; }
  bool operator!=(const Cube& o) const { return !(*this == o); }
  bool operator<(const Cube& o) const { return pos != o.pos ? pos < o.pos : neg < o.neg; }
};

/// An edge with its label: a disjunction of cubes.
struct BuchiEdge {
  int dst{0};
  std::vector<Cube> label;
};

/// State-based Büchi automaton: accepts a word iff some run visits an accepting state infinitely
/// often. Letters are sets of atoms (bit i = atoms[i] holds).
struct BuchiAutomaton {
  std::vector<std::string> atoms;
  int initial{0};
  std::vector<bool> accepting;
  std::vector<std::vector<BuchiEdge>> edges;  ///< per state, sorted by dst
  std::string formula;                        ///< shown in the outputs

  int stateCount() const { return static_cast<int>(accepting.size()); }
  std::size_t edgeCount() const;  ///< (source, destination) pairs
  std::size_t cubeCount() const;  ///< cube-labelled transitions
  /// Throws std::invalid_argument when indices are out of range or a cube mentions a missing atom.
  void validate() const;
};

void writeHoa(const BuchiAutomaton& ba, std::ostream& out);
void writeNeverClaim(const BuchiAutomaton& ba, std::ostream& out);
/// `distance` (optional, one per state, negative = infinite) is printed on the states (d_F).
void writeDot(const BuchiAutomaton& ba, std::ostream& out, const std::vector<int>* distance = nullptr);
std::string cubeToString(const Cube& c, const std::vector<std::string>& atoms, bool spin_style);

/// Reads a Spin never claim (the output of `spin -f`, including its `atomic { g -> assert(!g) }`
/// shortcut to accept_all). Throws std::invalid_argument with the line on a malformed claim.
BuchiAutomaton parseNeverClaim(const std::string& text);

/// Same automaton over another atom list (a superset of ba.atoms, matched by name).
BuchiAutomaton remapAtoms(const BuchiAutomaton& ba, const std::vector<std::string>& atoms);

/// Union of two atom lists in first-seen order.
std::vector<std::string> mergeAtoms(const std::vector<std::string>& a, const std::vector<std::string>& b);

/// L(ba) is empty (no reachable accepting state on a cycle).
bool isEmpty(const BuchiAutomaton& ba);

/// L(a) ∩ L(b) is empty: product over cubes, then an SCC search for a reachable cycle through an
/// accepting state of each (atoms matched by name).
bool intersectionIsEmpty(const BuchiAutomaton& a, const BuchiAutomaton& b);

/// The lasso word prefix · cycle^ω; letters are sets of atom names.
struct LassoWord {
  std::vector<std::vector<std::string>> prefix;
  std::vector<std::vector<std::string>> cycle;  ///< non-empty
};

/// ba accepts the lasso word (product with the lasso, SCC search).
bool acceptsLasso(const BuchiAutomaton& ba, const LassoWord& word);

}  // namespace rimp::symbolic

// LTL formulas of the symbolic controller (symbolic.md, Section 1; paper Section II-B).
//
// A formula is a node of a hash-consed DAG owned by an LtlContext: structurally equal formulas are
// the same pointer, and the operands of the n-ary And/Or are flattened, sorted by node id and
// deduplicated, so "a && b" and "b && a" are one node.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace rimp::symbolic {

enum class LtlOp : std::uint8_t {
  True,
  False,
  Atom,
  Not,
  And,  ///< n-ary, operands sorted by id
  Or,   ///< n-ary, operands sorted by id
  Implies,
  Equiv,
  Next,
  Finally,
  Globally,
  Until,
  Release,
  WeakUntil,
  StrongRelease,
};

struct LtlNode {
  LtlOp op{LtlOp::True};
  int id{0};     ///< creation order inside its context
  int atom{-1};  ///< index into LtlContext::atomName() when op == Atom
  std::vector<const LtlNode*> kids;
  std::size_t size{1};  ///< number of nodes of the formula as a tree
};
using Formula = const LtlNode*;

/// Owns the nodes. Formulas stay valid as long as their context lives.
class LtlContext {
 public:
  LtlContext();
  LtlContext(const LtlContext&) = delete;
  LtlContext& operator=(const LtlContext&) = delete;
  ~LtlContext();

  Formula top();
  Formula bottom();
  Formula atom(const std::string& name);
  Formula negation(Formula f);
  Formula unary(LtlOp op, Formula f);              ///< Not, Next, Finally, Globally
  Formula binary(LtlOp op, Formula a, Formula b);  ///< Implies, Equiv, Until, Release, W, M, And, Or
  Formula conj(std::vector<Formula> kids);         ///< flattens, sorts, dedups; {} -> true
  Formula disj(std::vector<Formula> kids);         ///< flattens, sorts, dedups; {} -> false

  int atomCount() const { return static_cast<int>(atoms_.size()); }
  const std::string& atomName(int index) const { return atoms_.at(static_cast<std::size_t>(index)); }
  std::optional<int> findAtom(const std::string& name) const;
  std::size_t nodeCount() const;

 private:
  Formula intern(LtlOp op, int atom, std::vector<Formula> kids);
  struct Table;
  std::unique_ptr<Table> table_;
  std::vector<std::string> atoms_;
  std::unordered_map<std::string, int> atom_index_;
};

/// Formula syntax accepted by the parser and produced by the printer.
enum class LtlSyntax { Spot, Spin };

/// Full LTL (translation, tests, negated formulas) or the paper's task fragment (no X, no negation).
enum class LtlMode { Full, Task };

/// A manipulation-action predicate: grasp_<i> = GraspObject(M_i), release_<i>_<region> =
/// ReleaseObject(M_i, region).
struct ActionPredicate {
  enum class Kind { Grasp, Release };
  Kind kind{Kind::Grasp};
  int object{0};
  std::string region;  ///< empty for Grasp
  std::string name() const;      ///< grasp_1, release_1_r2
  std::string toString() const;  ///< GraspObject(1), ReleaseObject(1, r2)
  bool operator==(const ActionPredicate& o) const {
    return kind == o.kind && object == o.object && region == o.region;
  }
};

/// Syntactic reading of a predicate name; nullopt when it is neither grasp_<i> nor release_<i>_<r>.
std::optional<ActionPredicate> parseActionPredicate(const std::string& atom_name);

/// The objects and regions that exist (from the scenario); atoms are checked against them.
struct PredicateSet {
  std::vector<int> objects;
  std::vector<std::string> regions;
};

struct ParseOptions {
  LtlMode mode{LtlMode::Full};
  std::optional<PredicateSet> predicates;  ///< when set, every atom must be a known action predicate
  std::string source{"formula"};           ///< shown in error messages ("task:1:5: ...")
};

/// A user error in a formula, with its position. what() is the full message: the source, line and
/// column, the reason and what was expected, the offending line and a caret under the token.
class LtlParseError : public std::runtime_error {
 public:
  LtlParseError(std::string message, int line, int column, std::string reason, std::string expected);
  int line() const { return line_; }      ///< 1-based
  int column() const { return column_; }  ///< 1-based, in characters
  const std::string& reason() const { return reason_; }
  const std::string& expected() const { return expected_; }

 private:
  int line_;
  int column_;
  std::string reason_;
  std::string expected_;
};

/// Parses Spin or Spot syntax (both accepted at once). Throws LtlParseError.
Formula parseLtl(LtlContext& ctx, std::string_view text, const ParseOptions& options = {});

/// Prints with every binary operator parenthesised, so the output means the same to every tool.
/// Spin syntax has no W/M/F/G/R: W and M are expanded, F/G/R become <>/[]/V.
std::string toString(const LtlContext& ctx, Formula f, LtlSyntax syntax = LtlSyntax::Spot);

/// True when the formula uses no X and no negation (the task fragment), after parsing in Full mode.
bool isTaskFragment(Formula f);

}  // namespace rimp::symbolic

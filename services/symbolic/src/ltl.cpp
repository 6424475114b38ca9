#include "rimp/symbolic/ltl.hpp"

#include <algorithm>
#include <cctype>
#include <functional>

namespace rimp::symbolic {

namespace {
struct Key {
  LtlOp op;
  int atom;
  std::vector<int> kids;
  bool operator==(const Key& o) const { return op == o.op && atom == o.atom && kids == o.kids; }
};
struct KeyHash {
  std::size_t operator()(const Key& k) const {
    std::size_t h = static_cast<std::size_t>(k.op) * 1000003u + static_cast<std::size_t>(k.atom + 7);
    for (int id : k.kids) h = h * 1315423911u + static_cast<std::size_t>(id) + 0x9e3779b9u;
    return h;
  }
};
}  // namespace

struct LtlContext::Table {
  std::vector<std::unique_ptr<LtlNode>> nodes;
  std::unordered_map<Key, Formula, KeyHash> map;
};

LtlContext::LtlContext() : table_(std::make_unique<Table>()) {}
LtlContext::~LtlContext() = default;

std::size_t LtlContext::nodeCount() const { return table_->nodes.size(); }

Formula LtlContext::intern(LtlOp op, int atom, std::vector<Formula> kids) {
  Key key{op, atom, {}};
  key.kids.reserve(kids.size());
  for (Formula k : kids) key.kids.push_back(k->id);
  auto it = table_->map.find(key);
  if (it != table_->map.end()) return it->second;
  auto node = std::make_unique<LtlNode>();
  node->op = op;
  node->id = static_cast<int>(table_->nodes.size());
  node->atom = atom;
  node->size = 1;
  for (Formula k : kids) node->size += k->size;
  node->kids = std::move(kids);
  Formula f = node.get();
  table_->nodes.push_back(std::move(node));
  table_->map.emplace(std::move(key), f);
  return f;
}

Formula LtlContext::top() { return intern(LtlOp::True, -1, {}); }
Formula LtlContext::bottom() { return intern(LtlOp::False, -1, {}); }

Formula LtlContext::atom(const std::string& name) {
  auto it = atom_index_.find(name);
  int index;
  if (it == atom_index_.end()) {
    index = static_cast<int>(atoms_.size());
    atoms_.push_back(name);
    atom_index_.emplace(name, index);
  } else {
    index = it->second;
  }
  return intern(LtlOp::Atom, index, {});
}

std::optional<int> LtlContext::findAtom(const std::string& name) const {
  auto it = atom_index_.find(name);
  if (it == atom_index_.end()) return std::nullopt;
  return it->second;
}

Formula LtlContext::negation(Formula f) { return unary(LtlOp::Not, f); }

Formula LtlContext::unary(LtlOp op, Formula f) {
  if (op != LtlOp::Not && op != LtlOp::Next && op != LtlOp::Finally && op != LtlOp::Globally)
    throw std::invalid_argument("LtlContext::unary: not a unary operator");
  return intern(op, -1, {f});
}

Formula LtlContext::binary(LtlOp op, Formula a, Formula b) {
  switch (op) {
    case LtlOp::And: return conj({a, b});
    case LtlOp::Or: return disj({a, b});
    case LtlOp::Implies:
    case LtlOp::Equiv:
    case LtlOp::Until:
    case LtlOp::Release:
    case LtlOp::WeakUntil:
    case LtlOp::StrongRelease: return intern(op, -1, {a, b});
    default: throw std::invalid_argument("LtlContext::binary: not a binary operator");
  }
}

static std::vector<Formula> flatSorted(LtlOp op, std::vector<Formula> kids) {
  std::vector<Formula> flat;
  flat.reserve(kids.size());
  for (Formula k : kids) {
    if (k->op == op)
      flat.insert(flat.end(), k->kids.begin(), k->kids.end());
    else
      flat.push_back(k);
  }
  std::sort(flat.begin(), flat.end(), [](Formula x, Formula y) { return x->id < y->id; });
  flat.erase(std::unique(flat.begin(), flat.end()), flat.end());
  return flat;
}

Formula LtlContext::conj(std::vector<Formula> kids) {
  auto flat = flatSorted(LtlOp::And, std::move(kids));
  if (flat.empty()) return top();
  if (flat.size() == 1) return flat.front();
  return intern(LtlOp::And, -1, std::move(flat));
}

Formula LtlContext::disj(std::vector<Formula> kids) {
  auto flat = flatSorted(LtlOp::Or, std::move(kids));
  if (flat.empty()) return bottom();
  if (flat.size() == 1) return flat.front();
  return intern(LtlOp::Or, -1, std::move(flat));
}

// ---------------------------------------------------------------------------------------------
std::string ActionPredicate::name() const {
  if (kind == Kind::Grasp) return "grasp_" + std::to_string(object);
  return "release_" + std::to_string(object) + "_" + region;
}

std::string ActionPredicate::toString() const {
  if (kind == Kind::Grasp) return "GraspObject(" + std::to_string(object) + ")";
  return "ReleaseObject(" + std::to_string(object) + ", " + region + ")";
}

std::optional<ActionPredicate> parseActionPredicate(const std::string& s) {
  auto readId = [&](std::size_t pos, std::size_t& end) -> std::optional<int> {
    end = pos;
    while (end < s.size() && std::isdigit(static_cast<unsigned char>(s[end]))) ++end;
    if (end == pos || end - pos > 9) return std::nullopt;
    if (s[pos] == '0') return std::nullopt;  // canonical ids only: grasp_01 is not grasp_1
    return std::stoi(s.substr(pos, end - pos));
  };
  ActionPredicate p;
  std::size_t end = 0;
  if (s.rfind("grasp_", 0) == 0) {
    auto id = readId(6, end);
    if (!id || end != s.size()) return std::nullopt;
    p.kind = ActionPredicate::Kind::Grasp;
    p.object = *id;
    return p;
  }
  if (s.rfind("release_", 0) == 0) {
    auto id = readId(8, end);
    if (!id || end + 1 >= s.size() || s[end] != '_') return std::nullopt;
    p.kind = ActionPredicate::Kind::Release;
    p.object = *id;
    p.region = s.substr(end + 1);
    return p;
  }
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
static bool plainAtomName(const std::string& s) {
  if (s.empty()) return false;
  if (!(std::islower(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::islower(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) || c == '_'))
      return false;
  return s != "true" && s != "false";
}

namespace {
struct Printer {
  const LtlContext& ctx;
  LtlSyntax syntax;
  std::string out;

  bool spin() const { return syntax == LtlSyntax::Spin; }

  void atomic(Formula f) {
    const std::string& n = ctx.atomName(f->atom);
    if (plainAtomName(n)) {
      out += n;
    } else if (spin()) {
      throw std::invalid_argument("atom '" + n + "' cannot be written in Spin syntax");
    } else {
      out += '"' + n + '"';
    }
  }

  static bool bare(Formula f) {
    switch (f->op) {
      case LtlOp::True: case LtlOp::False: case LtlOp::Atom: case LtlOp::Not: case LtlOp::Next:
      case LtlOp::Finally: case LtlOp::Globally: return true;
      default: return false;
    }
  }

  void sub(Formula f) {
    if (bare(f)) {
      print(f);
    } else {
      out += '(';
      print(f);
      out += ')';
    }
  }

  void infix(Formula a, const char* op, Formula b) {
    sub(a);
    out += ' ';
    out += op;
    out += ' ';
    sub(b);
  }

  void print(Formula f) {
    switch (f->op) {
      case LtlOp::True: out += "true"; return;
      case LtlOp::False: out += "false"; return;
      case LtlOp::Atom: atomic(f); return;
      case LtlOp::Not: out += '!'; sub(f->kids[0]); return;
      case LtlOp::Next: out += "X "; sub(f->kids[0]); return;
      case LtlOp::Finally: out += spin() ? "<> " : "F "; sub(f->kids[0]); return;
      case LtlOp::Globally: out += spin() ? "[] " : "G "; sub(f->kids[0]); return;
      case LtlOp::And:
      case LtlOp::Or: {
        const char* op = f->op == LtlOp::And ? (spin() ? "&&" : "&") : (spin() ? "||" : "|");
        for (std::size_t i = 0; i < f->kids.size(); ++i) {
          if (i) {
            out += ' ';
            out += op;
            out += ' ';
          }
          sub(f->kids[i]);
        }
        return;
      }
      case LtlOp::Implies: infix(f->kids[0], "->", f->kids[1]); return;
      case LtlOp::Equiv: infix(f->kids[0], "<->", f->kids[1]); return;
      case LtlOp::Until:
        if (f->kids[0]->op == LtlOp::True) {  // true U x is F x
          out += spin() ? "<> " : "F ";
          sub(f->kids[1]);
          return;
        }
        infix(f->kids[0], "U", f->kids[1]);
        return;
      case LtlOp::Release:
        if (f->kids[0]->op == LtlOp::False) {  // false R x is G x
          out += spin() ? "[] " : "G ";
          sub(f->kids[1]);
          return;
        }
        infix(f->kids[0], spin() ? "V" : "R", f->kids[1]);
        return;
      case LtlOp::WeakUntil:
        if (spin()) {  // a W b = (a U b) || [] a
          out += '(';
          infix(f->kids[0], "U", f->kids[1]);
          out += ") || [] ";
          sub(f->kids[0]);
        } else {
          infix(f->kids[0], "W", f->kids[1]);
        }
        return;
      case LtlOp::StrongRelease:
        if (spin()) {  // a M b = b U (a && b)
          sub(f->kids[1]);
          out += " U (";
          sub(f->kids[0]);
          out += " && ";
          sub(f->kids[1]);
          out += ')';
        } else {
          infix(f->kids[0], "M", f->kids[1]);
        }
        return;
    }
  }
};
}  // namespace

std::string toString(const LtlContext& ctx, Formula f, LtlSyntax syntax) {
  Printer p{ctx, syntax, {}};
  p.print(f);
  return p.out;
}

bool isTaskFragment(Formula f) {
  if (f->op == LtlOp::Not || f->op == LtlOp::Next || f->op == LtlOp::Implies || f->op == LtlOp::Equiv)
    return false;
  for (Formula k : f->kids)
    if (!isTaskFragment(k)) return false;
  return true;
}

}  // namespace rimp::symbolic

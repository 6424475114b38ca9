#include "rimp/symbolic/buchi.hpp"

#include "graph.hpp"
#include "rimp/symbolic/ltl.hpp"
#include "rimp/symbolic/rewrite.hpp"

#include <algorithm>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace rimp::symbolic {

std::size_t BuchiAutomaton::edgeCount() const {
  std::size_t n = 0;
  for (const auto& es : edges) n += es.size();
  return n;
}

std::size_t BuchiAutomaton::cubeCount() const {
  std::size_t n = 0;
  for (const auto& es : edges)
    for (const auto& e : es) n += e.label.size();
  return n;
}

void BuchiAutomaton::validate() const {
  if (atoms.size() > 64) throw std::invalid_argument("Büchi automaton: more than 64 atoms");
  if (edges.size() != accepting.size()) throw std::invalid_argument("Büchi automaton: edges/accepting size mismatch");
  if (!accepting.empty() && (initial < 0 || initial >= stateCount()))
    throw std::invalid_argument("Büchi automaton: initial state out of range");
  std::uint64_t mask = atoms.size() == 64 ? ~0ull : ((1ull << atoms.size()) - 1);
  for (const auto& es : edges)
    for (const auto& e : es) {
      if (e.dst < 0 || e.dst >= stateCount()) throw std::invalid_argument("Büchi automaton: edge target out of range");
      for (const auto& c : e.label)
        if ((c.pos | c.neg) & ~mask) throw std::invalid_argument("Büchi automaton: cube mentions a missing atom");
    }
}

std::string cubeToString(const Cube& c, const std::vector<std::string>& atoms, bool spin_style) {
  std::string s;
  const char* conj = spin_style ? " && " : " & ";
  for (std::size_t i = 0; i < atoms.size(); ++i) {
    std::uint64_t bit = 1ull << i;
    if (c.pos & bit) s += (s.empty() ? "" : conj) + atoms[i];
    if (c.neg & bit) s += (s.empty() ? "!" : std::string(conj) + "!") + atoms[i];
  }
  if (s.empty()) s = spin_style ? "1" : "true";
  return s;
}

static std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o;
}

void writeHoa(const BuchiAutomaton& ba, std::ostream& out) {
  out << "HOA: v1\n";
  out << "tool: \"rimp\"\n";
  if (!ba.formula.empty()) out << "name: \"" << escape(ba.formula) << "\"\n";
  out << "States: " << ba.stateCount() << "\n";
  if (ba.stateCount() > 0) out << "Start: " << ba.initial << "\n";
  out << "AP: " << ba.atoms.size();
  for (const auto& a : ba.atoms) out << " \"" << escape(a) << "\"";
  out << "\nacc-name: Buchi\nAcceptance: 1 Inf(0)\n";
  out << "properties: trans-labels explicit-labels state-acc\n--BODY--\n";
  for (int q = 0; q < ba.stateCount(); ++q) {
    out << "State: " << q << (ba.accepting[static_cast<std::size_t>(q)] ? " {0}" : "") << "\n";
    for (const auto& e : ba.edges[static_cast<std::size_t>(q)]) {
      if (e.label.empty()) continue;
      out << "[";
      for (std::size_t i = 0; i < e.label.size(); ++i) {
        if (i) out << " | ";
        const Cube& c = e.label[i];
        std::string s;
        for (std::size_t a = 0; a < ba.atoms.size(); ++a) {
          std::uint64_t bit = 1ull << a;
          if (c.pos & bit) s += (s.empty() ? "" : "&") + std::to_string(a);
          if (c.neg & bit) s += (s.empty() ? "!" : "&!") + std::to_string(a);
        }
        out << (s.empty() ? "t" : s);
      }
      out << "] " << e.dst << "\n";
    }
  }
  out << "--END--\n";
}

static std::string neverName(const BuchiAutomaton& ba, int q) {
  bool acc = ba.accepting[static_cast<std::size_t>(q)];
  if (q == ba.initial) return acc ? "accept_init" : "T0_init";
  return (acc ? "accept_S" : "T0_S") + std::to_string(q);
}

void writeNeverClaim(const BuchiAutomaton& ba, std::ostream& out) {
  std::string comment = ba.formula;
  for (std::size_t p; (p = comment.find("*/")) != std::string::npos;) comment.replace(p, 2, "* /");
  out << "never { /* " << comment << " */\n";
  if (ba.stateCount() == 0) {
    out << "T0_init:\n\tfalse;\n}\n";
    return;
  }
  std::vector<int> order{ba.initial};
  for (int q = 0; q < ba.stateCount(); ++q)
    if (q != ba.initial) order.push_back(q);
  for (int q : order) {
    out << neverName(ba, q) << ":\n";
    const auto& es = ba.edges[static_cast<std::size_t>(q)];
    bool any = false;
    for (const auto& e : es) any = any || !e.label.empty();
    if (!any) {
      out << "\tfalse;\n";
      continue;
    }
    out << "\tif\n";
    for (const auto& e : es) {
      if (e.label.empty()) continue;
      out << "\t:: (";
      for (std::size_t i = 0; i < e.label.size(); ++i) {
        if (i) out << " || ";
        out << "(" << cubeToString(e.label[i], ba.atoms, true) << ")";
      }
      out << ") -> goto " << neverName(ba, e.dst) << "\n";
    }
    out << "\tfi;\n";
  }
  out << "}\n";
}

void writeDot(const BuchiAutomaton& ba, std::ostream& out, const std::vector<int>* distance) {
  out << "digraph buchi {\n  rankdir=LR;\n  node [shape=circle, fontname=\"Helvetica\"];\n";
  out << "  label=\"" << escape(ba.formula) << "\";\n";
  if (ba.stateCount() > 0) out << "  start [shape=point, label=\"\"];\n  start -> " << ba.initial << ";\n";
  for (int q = 0; q < ba.stateCount(); ++q) {
    out << "  " << q << " [label=\"" << q;
    if (distance && static_cast<std::size_t>(q) < distance->size()) {
      int d = (*distance)[static_cast<std::size_t>(q)];
      out << "\\nd=" << (d < 0 ? std::string("inf") : std::to_string(d));
    }
    out << "\"" << (ba.accepting[static_cast<std::size_t>(q)] ? ", shape=doublecircle" : "") << "];\n";
  }
  for (int q = 0; q < ba.stateCount(); ++q)
    for (const auto& e : ba.edges[static_cast<std::size_t>(q)]) {
      if (e.label.empty()) continue;
      std::string l;
      for (std::size_t i = 0; i < e.label.size(); ++i)
        l += (i ? " | " : "") + cubeToString(e.label[i], ba.atoms, false);
      out << "  " << q << " -> " << e.dst << " [label=\"" << escape(l) << "\"];\n";
    }
  out << "}\n";
}

// ---------------------------------------------------------------------------------------------
std::vector<std::string> mergeAtoms(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  std::vector<std::string> out = a;
  for (const auto& x : b)
    if (std::find(out.begin(), out.end(), x) == out.end()) out.push_back(x);
  return out;
}

BuchiAutomaton remapAtoms(const BuchiAutomaton& ba, const std::vector<std::string>& atoms) {
  if (atoms.size() > 64) throw std::invalid_argument("remapAtoms: more than 64 atoms");
  std::vector<int> to(ba.atoms.size());
  for (std::size_t i = 0; i < ba.atoms.size(); ++i) {
    auto it = std::find(atoms.begin(), atoms.end(), ba.atoms[i]);
    if (it == atoms.end()) throw std::invalid_argument("remapAtoms: atom '" + ba.atoms[i] + "' missing");
    to[i] = static_cast<int>(it - atoms.begin());
  }
  auto map = [&](std::uint64_t m) {
    std::uint64_t r = 0;
    for (std::size_t i = 0; i < to.size(); ++i)
      if (m & (1ull << i)) r |= 1ull << to[i];
    return r;
  };
  BuchiAutomaton out = ba;
  out.atoms = atoms;
  for (auto& es : out.edges)
    for (auto& e : es)
      for (auto& c : e.label) c = Cube{map(c.pos), map(c.neg)};
  return out;
}

bool isEmpty(const BuchiAutomaton& ba) {
  if (ba.stateCount() == 0) return true;
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(ba.stateCount()));
  for (int q = 0; q < ba.stateCount(); ++q)
    for (const auto& e : ba.edges[static_cast<std::size_t>(q)]) {
      bool live = false;
      for (const auto& c : e.label) live = live || c.consistent();
      if (live) adj[static_cast<std::size_t>(q)].push_back(e.dst);
    }
  auto reach = detail::reachable(adj, ba.initial);
  auto scc = detail::stronglyConnected(adj);
  for (int q = 0; q < ba.stateCount(); ++q)
    if (reach[static_cast<std::size_t>(q)] && ba.accepting[static_cast<std::size_t>(q)] &&
        detail::onCycle(adj, scc, q))
      return false;
  return true;
}

// Generic "reachable cycle through both kinds of accepting states" over an explicit product.
static bool productNonEmpty(const std::vector<std::vector<int>>& adj, const std::vector<char>& acc_a,
                            const std::vector<char>& acc_b) {
  if (adj.empty()) return false;
  auto scc = detail::stronglyConnected(adj);
  std::size_t ncomp = 0;
  for (int c : scc.comp) ncomp = std::max<std::size_t>(ncomp, static_cast<std::size_t>(c) + 1);
  std::vector<char> has_a(ncomp, 0), has_b(ncomp, 0), nontrivial(ncomp, 0);
  for (std::size_t v = 0; v < adj.size(); ++v) {
    auto c = static_cast<std::size_t>(scc.comp[v]);
    if (acc_a[v]) has_a[c] = 1;
    if (acc_b[v]) has_b[c] = 1;
    for (int w : adj[v])
      if (scc.comp[static_cast<std::size_t>(w)] == scc.comp[v]) nontrivial[c] = 1;
  }
  for (std::size_t c = 0; c < ncomp; ++c)
    if (has_a[c] && has_b[c] && nontrivial[c]) return true;
  return false;
}

bool intersectionIsEmpty(const BuchiAutomaton& a0, const BuchiAutomaton& b0) {
  if (a0.stateCount() == 0 || b0.stateCount() == 0) return true;
  auto atoms = mergeAtoms(a0.atoms, b0.atoms);
  BuchiAutomaton a = remapAtoms(a0, atoms), b = remapAtoms(b0, atoms);
  std::unordered_map<std::uint64_t, int> index;
  std::vector<std::pair<int, int>> states;
  std::vector<std::vector<int>> adj;
  auto id = [&](int p, int q) {
    std::uint64_t key = (static_cast<std::uint64_t>(p) << 32) | static_cast<std::uint32_t>(q);
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    int n = static_cast<int>(states.size());
    index.emplace(key, n);
    states.emplace_back(p, q);
    adj.emplace_back();
    return n;
  };
  id(a.initial, b.initial);
  for (std::size_t i = 0; i < states.size(); ++i) {
    auto [p, q] = states[i];
    for (const auto& ea : a.edges[static_cast<std::size_t>(p)])
      for (const auto& eb : b.edges[static_cast<std::size_t>(q)]) {
        bool ok = false;
        for (const auto& ca : ea.label) {
          for (const auto& cb : eb.label)
            if ((ca & cb).consistent()) {
              ok = true;
              break;
            }
          if (ok) break;
        }
        if (ok) {
          int t = id(ea.dst, eb.dst);
          adj[i].push_back(t);
        }
      }
  }
  std::vector<char> acc_a(states.size()), acc_b(states.size());
  for (std::size_t i = 0; i < states.size(); ++i) {
    acc_a[i] = a.accepting[static_cast<std::size_t>(states[i].first)];
    acc_b[i] = b.accepting[static_cast<std::size_t>(states[i].second)];
  }
  return !productNonEmpty(adj, acc_a, acc_b);
}

bool acceptsLasso(const BuchiAutomaton& ba, const LassoWord& word) {
  if (word.cycle.empty()) throw std::invalid_argument("acceptsLasso: the cycle of a lasso word is empty");
  if (ba.stateCount() == 0) return false;
  std::vector<std::uint64_t> letters;
  auto encode = [&](const std::vector<std::string>& l) {
    std::uint64_t m = 0;
    for (const auto& name : l) {
      auto it = std::find(ba.atoms.begin(), ba.atoms.end(), name);
      if (it != ba.atoms.end()) m |= 1ull << (it - ba.atoms.begin());
    }
    return m;
  };
  for (const auto& l : word.prefix) letters.push_back(encode(l));
  for (const auto& l : word.cycle) letters.push_back(encode(l));
  const int P = static_cast<int>(word.prefix.size());
  const int L = static_cast<int>(letters.size());
  const int N = ba.stateCount() * L;
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(N));
  for (int q = 0; q < ba.stateCount(); ++q)
    for (int i = 0; i < L; ++i) {
      int ni = i + 1 < L ? i + 1 : P;
      for (const auto& e : ba.edges[static_cast<std::size_t>(q)]) {
        bool ok = false;
        for (const auto& c : e.label) ok = ok || c.satisfiedBy(letters[static_cast<std::size_t>(i)]);
        if (ok) adj[static_cast<std::size_t>(q * L + i)].push_back(e.dst * L + ni);
      }
    }
  auto reach = detail::reachable(adj, ba.initial * L);
  std::vector<char> acc(static_cast<std::size_t>(N), 0), all(static_cast<std::size_t>(N), 1);
  for (int v = 0; v < N; ++v) {
    if (!reach[static_cast<std::size_t>(v)]) {
      adj[static_cast<std::size_t>(v)].clear();
      all[static_cast<std::size_t>(v)] = 0;
    }
    acc[static_cast<std::size_t>(v)] = reach[static_cast<std::size_t>(v)] && ba.accepting[static_cast<std::size_t>(v / L)];
  }
  return productNonEmpty(adj, acc, all);
}

// ---------------------------------------------------------------------------------------------
// Never claims
namespace {
std::string trim(const std::string& s) {
  std::size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  std::size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

bool isLabel(const std::string& t) {
  if (t.size() < 2 || t.back() != ':' || t.find("::") != std::string::npos) return false;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    char c = t[i];
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return true;
}

void dnf(Formula f, std::vector<Cube>& out, const std::vector<int>& atom_map) {
  switch (f->op) {
    case LtlOp::True: out.push_back(Cube{}); return;
    case LtlOp::False: return;
    case LtlOp::Atom: out.push_back(Cube{1ull << atom_map[static_cast<std::size_t>(f->atom)], 0}); return;
    case LtlOp::Not: out.push_back(Cube{0, 1ull << atom_map[static_cast<std::size_t>(f->kids[0]->atom)]}); return;
    case LtlOp::Or:
      for (Formula k : f->kids) dnf(k, out, atom_map);
      return;
    case LtlOp::And: {
      std::vector<Cube> acc{Cube{}};
      for (Formula k : f->kids) {
        std::vector<Cube> part, next;
        dnf(k, part, atom_map);
        for (const auto& a : acc)
          for (const auto& b : part)
            if ((a & b).consistent()) next.push_back(a & b);
        acc = std::move(next);
      }
      out.insert(out.end(), acc.begin(), acc.end());
      return;
    }
    default: throw std::invalid_argument("never claim guard is not propositional");
  }
}
}  // namespace

BuchiAutomaton parseNeverClaim(const std::string& text_in) {
  std::string text;
  for (std::size_t i = 0; i < text_in.size(); ++i) {  // drop /* comments */
    if (text_in.compare(i, 2, "/*") == 0) {
      std::size_t e = text_in.find("*/", i + 2);
      if (e == std::string::npos) throw std::invalid_argument("never claim: unterminated comment");
      i = e + 1;
      continue;
    }
    text += text_in[i];
  }
  struct Opt {
    std::string guard, target;
    int line;
  };
  std::vector<std::vector<std::string>> labels;  // per state
  std::vector<std::vector<Opt>> options;
  std::vector<char> skip;
  std::istringstream in(text);
  std::string raw;
  int lineno = 0;
  bool last_was_label = false, seen_never = false;
  auto err = [&](const std::string& why) {
    throw std::invalid_argument("never claim line " + std::to_string(lineno) + ": " + why + ": '" + trim(raw) + "'");
  };
  while (std::getline(in, raw)) {
    ++lineno;
    std::string t = trim(raw);
    if (t.empty()) continue;
    if (t.rfind("never", 0) == 0) {
      seen_never = true;
      continue;
    }
    if (!seen_never) err("text before 'never'");
    if (t == "}") break;
    if (isLabel(t)) {
      std::string name = t.substr(0, t.size() - 1);
      if (!last_was_label) {
        labels.emplace_back();
        options.emplace_back();
        skip.push_back(0);
      }
      labels.back().push_back(name);
      last_was_label = true;
      continue;
    }
    last_was_label = false;
    if (labels.empty()) err("statement before the first state label");
    if (t == "do" || t == "if" || t == "od;" || t == "fi;" || t == "od" || t == "fi" || t == "false;") continue;
    if (t == "skip") {
      skip.back() = 1;
      continue;
    }
    if (t.rfind("::", 0) == 0) {
      std::string body = trim(t.substr(2));
      if (body.rfind("atomic", 0) == 0) {
        std::size_t b = body.find('{');
        std::size_t a = body.find("-> assert");
        if (b == std::string::npos || a == std::string::npos) err("unknown atomic option");
        options.back().push_back(Opt{trim(body.substr(b + 1, a - b - 1)), "accept_all", lineno});
        continue;
      }
      std::size_t g = body.rfind("-> goto");
      if (g == std::string::npos) err("option without '-> goto'");
      options.back().push_back(Opt{trim(body.substr(0, g)), trim(body.substr(g + 7)), lineno});
      continue;
    }
    err("unknown statement");
  }
  std::map<std::string, int> state_of;
  for (std::size_t s = 0; s < labels.size(); ++s)
    for (const auto& l : labels[s]) state_of[l] = static_cast<int>(s);
  BuchiAutomaton ba;
  ba.accepting.assign(labels.size(), false);
  ba.edges.assign(labels.size(), {});
  bool need_accept_all = false;
  for (auto& os : options)
    for (auto& o : os)
      if (o.target == "accept_all" && !state_of.count("accept_all")) need_accept_all = true;
  if (need_accept_all) {  // spin prints it, but be tolerant
    state_of["accept_all"] = static_cast<int>(labels.size());
    labels.push_back({"accept_all"});
    options.emplace_back();
    skip.push_back(1);
    ba.accepting.push_back(true);
    ba.edges.emplace_back();
  }
  LtlContext ctx;
  std::vector<int> atom_map;
  for (std::size_t s = 0; s < labels.size(); ++s) {
    for (const auto& l : labels[s]) {
      if (l.rfind("accept", 0) == 0) ba.accepting[s] = true;
      if (l == "T0_init" || l == "accept_init") ba.initial = static_cast<int>(s);
    }
    std::map<int, std::vector<Cube>> by_target;
    for (const auto& o : options[s]) {
      auto it = state_of.find(o.target);
      if (it == state_of.end())
        throw std::invalid_argument("never claim line " + std::to_string(o.line) + ": unknown label '" + o.target + "'");
      Formula g = toNnf(ctx, parseLtl(ctx, o.guard));
      while (atom_map.size() < static_cast<std::size_t>(ctx.atomCount())) {
        const std::string& name = ctx.atomName(static_cast<int>(atom_map.size()));
        auto pos = std::find(ba.atoms.begin(), ba.atoms.end(), name);
        if (pos == ba.atoms.end()) {
          ba.atoms.push_back(name);
          pos = ba.atoms.end() - 1;
        }
        atom_map.push_back(static_cast<int>(pos - ba.atoms.begin()));
      }
      if (ba.atoms.size() > 64) throw std::invalid_argument("never claim: more than 64 atoms");
      dnf(g, by_target[it->second], atom_map);
    }
    if (skip[s]) by_target[static_cast<int>(s)].push_back(Cube{});
    for (auto& [dst, cubes] : by_target)
      if (!cubes.empty()) ba.edges[s].push_back(BuchiEdge{dst, cubes});
  }
  if (labels.empty()) {  // an empty claim accepts nothing
    ba.accepting = {false};
    ba.edges = {{}};
  }
  return ba;
}

}  // namespace rimp::symbolic

#include "rimp/symbolic/families.hpp"

namespace rimp::symbolic::families {

namespace {
std::string p(int i) { return "p" + std::to_string(i); }
std::string joinAnd(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? " && " : "") + v[i];
  return s;
}
}  // namespace

std::string sequencing(int n, const std::string& prefix) {
  std::string s = "F " + prefix + std::to_string(n);
  for (int i = n - 1; i >= 1; --i) s = "F(" + prefix + std::to_string(i) + " && " + s + ")";
  return s;
}

std::string graspReleaseChain(int m) {
  std::vector<std::string> preds;
  for (int i = 1; i <= m; ++i) {
    preds.push_back("grasp_" + std::to_string(i));
    preds.push_back("release_" + std::to_string(i) + "_r1");
  }
  std::string s = "F " + preds.back();
  for (int i = static_cast<int>(preds.size()) - 2; i >= 0; --i) s = "F(" + preds[static_cast<std::size_t>(i)] + " && " + s + ")";
  return s;
}

std::string fConjunction(int n) {
  std::vector<std::string> v;
  for (int i = 1; i <= n; ++i) v.push_back("F " + p(i));
  return joinAnd(v);
}

std::string gfConjunction(int n) {
  std::vector<std::string> v;
  for (int i = 1; i <= n; ++i) v.push_back("G F " + p(i));
  return joinAnd(v);
}

std::string rearrangement(int k) {
  std::vector<std::string> v;
  for (int i = 1; i <= k; ++i)
    v.push_back("F(grasp_" + std::to_string(i) + " && F release_" + std::to_string(i) + "_r" +
                std::to_string(i % k + 1) + ")");
  return joinAnd(v);
}

std::string fairResponse(int n) {
  std::vector<std::string> v;
  for (int i = 1; i <= n; ++i) v.push_back("G F " + p(i));
  return "!((" + joinAnd(v) + ") -> G(q -> F r))";
}

std::string gfSequence(int n) {
  std::string s = "F " + p(n);
  for (int i = n - 1; i >= 1; --i) s = "(" + p(i) + " && F(" + s + "))";
  return "G F" + (n == 1 ? "(" + s.substr(2) + ")" : s);
}

std::string uLeftChain(int n) {
  std::string s = p(1);
  for (int i = 2; i <= n; ++i) s = "(" + s + " U " + p(i) + ")";
  return s;
}

std::string uRightChain(int n) {
  std::string s = p(n);
  for (int i = n - 1; i >= 1; --i) s = "(" + p(i) + " U " + s + ")";
  return s;
}

const std::vector<std::string>& somenziBloemEtessamiHolzmann() {
  static const std::vector<std::string> v{
      // Somenzi & Bloem
      "p U q", "p U (q U r)", "!(p U (q U r))", "G F p -> G F q", "F p U G q", "G p U q",
      "!(F F p <-> F p)", "!(G p -> F p)", "!(G F p -> F G p)", "(G F p -> G F q) && (G F q -> G F p)",
      "p R (p || q)", "(X p U X q) || !X(p U q)", "(X p U q) || !X(p U (p && q))",
      "G(p -> F q) && ((X p U q) || !X(p U (p && q)))", "G(p -> F q) && ((X p U X q) || !X(p U q))",
      "G(p -> F q)", "!G(p -> X(q R r))", "!(G F p || F G q)", "G(F p && F q)", "F p && F !p",
      "(X(q) && r) R X(((s U p) R r) U (s R r))",
      // Etessami & Holzmann
      "p U (q && X(r && (F(s && X(F(t && X(F(u && X F v))))))))", "F(p && X G q)",
      "F(p && X(q && X(F r)))", "F(q && X(p U r))", "(G F p || F G q) && (G F r || F G s)",
      "G F(p || q) && G F(q || r)"};
  return v;
}

const std::vector<std::string>& dwyerPatterns() {
  static const std::vector<std::string> v{
      // absence
      "G !p", "F r -> (!p U r)", "G(q -> G !p)", "G((q && !r && F r) -> (!p U r))",
      "G((q && !r) -> (!p W r))",
      // existence
      "F p", "G !r || (!r U (p && !r))", "G !q || F(q && F p)", "G((q && !r) -> (!r W (p && !r)))",
      "G((q && !r) -> (!r U (p && !r)))",
      // universality
      "G p", "F r -> (p U r)", "G(q -> G p)", "G((q && !r && F r) -> (p U r))", "G((q && !r) -> (p W r))",
      // precedence
      "!p W s", "F r -> (!p U (s || r))", "G !q || F(q && (!p W s))", "G((q && !r && F r) -> (!p U (s || r)))",
      "G((q && !r) -> (!p W (s || r)))",
      // response
      "G(p -> F s)", "F r -> (p -> (!r U (s && !r))) U r", "G(q -> G(p -> F s))",
      "G((q && !r && F r) -> (p -> (!r U (s && !r))) U r)", "G((q && !r) -> ((p -> (!r U (s && !r))) W r))",
      // recurrence and stability over intervals of the robot tasks
      "G F p", "F G p", "G(q -> F(p && F s))"};
  return v;
}

}  // namespace rimp::symbolic::families

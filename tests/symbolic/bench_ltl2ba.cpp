// bench_ltl2ba: sizes and translation times of the formula families, with `spin -f` side by side
// where it is cheap, and the controller's next-action selection time on a 10,000-state automaton.
// Targets (symbolic issue): sequencing n=20 < 5 ms; GF n=10 < 50 ms; rearrangement k=5 < 0.3 s;
// selection < 1 ms.
#include "rimp/symbolic/buchi.hpp"
#include "rimp/symbolic/controller.hpp"
#include "rimp/symbolic/families.hpp"
#include "rimp/symbolic/translator.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <random>
#include <sys/stat.h>

using namespace rimp::symbolic;
using Clock = std::chrono::steady_clock;

namespace {
double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

struct SpinResult {
  bool ok{false};
  int states{0};
  std::size_t edges{0};
  double ms{0};
};

SpinResult runSpin(const std::string& formula) {
  SpinResult r;
  struct stat st {};
  if (stat("/usr/bin/spin", &st) != 0) return r;
  LtlContext c;
  std::string spin_text = toString(c, parseLtl(c, formula), LtlSyntax::Spin);
  std::string cmd = "cd /tmp && timeout 20 /usr/bin/spin -f '" + spin_text + "' 2>&1";
  auto t0 = Clock::now();
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::string out;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  int rc = pclose(p);
  r.ms = ms(Clock::now() - t0);
  if (rc != 0 || out.find("never") == std::string::npos) return r;
  BuchiAutomaton ba = parseNeverClaim(out);
  r.ok = true;
  r.states = ba.stateCount();
  r.edges = ba.cubeCount();
  return r;
}

void family(const std::string& name, int from, int to, const std::function<std::string(int)>& gen, int spin_upto) {
  for (int n = from; n <= to; ++n) {
    std::string f = gen(n);
    TranslationStats st;
    // best of three runs for small cases: the machine is shared
    double best = 1e300;
    int runs = 0;
    auto start = Clock::now();
    do {
      translateLtl(f, {}, {}, &st);
      best = std::min(best, st.seconds * 1e3);
      ++runs;
    } while (runs < 3 && ms(Clock::now() - start) < 2000);
    std::cout << std::left << std::setw(16) << name << std::right << std::setw(4) << n << std::setw(8) << st.ba_states
              << std::setw(9) << st.ba_cubes << std::setw(12) << std::fixed << std::setprecision(3) << best;
    if (n <= spin_upto) {
      SpinResult s = runSpin(f);
      if (s.ok)
        std::cout << std::setw(10) << s.states << std::setw(9) << s.edges << std::setw(12) << std::setprecision(1) << s.ms;
      else
        std::cout << std::setw(10) << "timeout" << std::setw(9) << "-" << std::setw(12) << std::setprecision(1) << s.ms;
    }
    std::cout << "\n";
  }
}

// A synthetic 10,000-state automaton: a long chain with shortcut edges over 20 atoms.
BuchiAutomaton bigAutomaton(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  BuchiAutomaton ba;
  for (int i = 0; i < 20; ++i) ba.atoms.push_back("a" + std::to_string(i));
  ba.accepting.assign(static_cast<std::size_t>(n), false);
  ba.accepting.back() = true;
  ba.edges.assign(static_cast<std::size_t>(n), {});
  for (int q = 0; q < n; ++q) {
    std::map<int, std::vector<Cube>> out;
    out[q].push_back(Cube{});
    if (q + 1 < n) {
      out[q + 1].push_back(Cube{1ull << (q % 20), 0});
      for (int k = 0; k < 3; ++k) {
        int d = std::min(n - 1, q + 1 + static_cast<int>(rng() % 50));
        out[d].push_back(Cube{1ull << (rng() % 20), 0});
      }
    }
    for (auto& [d, cubes] : out) ba.edges[static_cast<std::size_t>(q)].push_back(BuchiEdge{d, cubes});
  }
  return ba;
}
}  // namespace

int main() {
  std::cout << "family             n  states    edges  rimp [ms]  spin st. spin ed.  spin [ms]\n";
  family("sequencing", 1, 20, [](int n) { return families::sequencing(n); }, 9);
  family("grasp-release", 1, 10, families::graspReleaseChain, 4);
  family("F-conjunction", 2, 10, families::fConjunction, 4);
  family("GF-conjunction", 2, 12, families::gfConjunction, 4);
  family("rearrangement", 1, 6, families::rearrangement, 2);
  family("fair-response", 1, 10, families::fairResponse, 2);

  for (int size : {729, 10000}) {
    BuchiAutomaton ba = size == 729 ? translateLtl(families::rearrangement(6)) : bigAutomaton(size, 7);
    auto t0 = Clock::now();
    SymbolicController c(ba);
    double build = ms(Clock::now() - t0);
    std::mt19937_64 rng(3);
    ActionCost cost = [&](const CandidateAction&) { return static_cast<double>(rng() % 1000); };
    int calls = 0;
    double total = 0, worst = 0;
    for (int i = 0; i < 2000; ++i) {
      auto s = Clock::now();
      Decision d = c.next(cost);
      double t = ms(Clock::now() - s);
      total += t;
      worst = std::max(worst, t);
      ++calls;
      if (d.kind != DecisionKind::Command) {
        c.restore(ControllerState{ba.initial, 0, {}});
        continue;
      }
      c.onSuccess();
    }
    std::cout << "selection on " << ba.stateCount() << " states (" << ba.edgeCount() << " edges): controller build "
              << std::setprecision(2) << build << " ms, next() mean " << std::setprecision(4) << total / calls
              << " ms, worst " << worst << " ms over " << calls << " calls\n";
  }
  return 0;
}

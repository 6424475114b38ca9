// Small graph helpers shared by the translator, the language checks and the controller.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace rimp::symbolic::detail {

struct Scc {
  std::vector<int> comp;  ///< component per vertex; components numbered in reverse topological order
  int count{0};
};

/// Tarjan's algorithm, iterative (automata can have 10^5 states; no recursion depth limit).
inline Scc stronglyConnected(const std::vector<std::vector<int>>& adj) {
  const int n = static_cast<int>(adj.size());
  Scc r;
  r.comp.assign(static_cast<std::size_t>(n), -1);
  std::vector<int> index(static_cast<std::size_t>(n), -1), low(static_cast<std::size_t>(n), 0), stack;
  std::vector<char> on(static_cast<std::size_t>(n), 0);
  std::vector<std::pair<int, std::size_t>> call;
  int counter = 0;
  for (int s = 0; s < n; ++s) {
    if (index[static_cast<std::size_t>(s)] >= 0) continue;
    call.emplace_back(s, 0);
    while (!call.empty()) {
      auto& [v, i] = call.back();
      auto uv = static_cast<std::size_t>(v);
      if (i == 0 && index[uv] < 0) {
        index[uv] = low[uv] = counter++;
        stack.push_back(v);
        on[uv] = 1;
      }
      if (i < adj[uv].size()) {
        int w = adj[uv][i++];
        auto uw = static_cast<std::size_t>(w);
        if (index[uw] < 0) {
          call.emplace_back(w, 0);
        } else if (on[uw]) {
          low[uv] = std::min(low[uv], index[uw]);
        }
        continue;
      }
      if (low[uv] == index[uv]) {
        for (;;) {
          int w = stack.back();
          stack.pop_back();
          on[static_cast<std::size_t>(w)] = 0;
          r.comp[static_cast<std::size_t>(w)] = r.count;
          if (w == v) break;
        }
        ++r.count;
      }
      int done = v;
      call.pop_back();
      if (!call.empty()) {
        auto up = static_cast<std::size_t>(call.back().first);
        low[up] = std::min(low[up], low[static_cast<std::size_t>(done)]);
      }
    }
  }
  return r;
}

inline std::vector<char> reachable(const std::vector<std::vector<int>>& adj, int from) {
  std::vector<char> seen(adj.size(), 0);
  if (from < 0 || static_cast<std::size_t>(from) >= adj.size()) return seen;
  std::vector<int> todo{from};
  seen[static_cast<std::size_t>(from)] = 1;
  while (!todo.empty()) {
    int v = todo.back();
    todo.pop_back();
    for (int w : adj[static_cast<std::size_t>(v)])
      if (!seen[static_cast<std::size_t>(w)]) {
        seen[static_cast<std::size_t>(w)] = 1;
        todo.push_back(w);
      }
  }
  return seen;
}

/// v lies on a cycle: a self-loop, or an SCC with another vertex.
inline bool onCycle(const std::vector<std::vector<int>>& adj, const Scc& scc, int v) {
  for (int w : adj[static_cast<std::size_t>(v)])
    if (scc.comp[static_cast<std::size_t>(w)] == scc.comp[static_cast<std::size_t>(v)]) return true;
  return false;
}

}  // namespace rimp::symbolic::detail

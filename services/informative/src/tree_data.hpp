// What the two trees (InformationTree, RigTree) hand OMPL the same way: the path from the root
// to a node, and the tree as PlannerData. Private to the library.
#pragma once

#include <ompl/base/PlannerData.h>
#include <ompl/base/SpaceInformation.h>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace rimp::informative::detail {

/// The ids from the root to node `last` (empty when last < 0); a Node has `parent` (-1: root).
template <class Node>
std::vector<int> pathTo(const std::vector<Node>& nodes, int last) {
  std::vector<int> path;
  for (int id = last; id >= 0; id = nodes[id].parent) path.push_back(id);
  std::reverse(path.begin(), path.end());
  return path;
}

/// Every node as a vertex (PlannerData identifies vertices by state, so one state each, kept in
/// `states`, which grows to the number of nodes and belongs to the planner), every edge to its
/// parent weighted by the child's det Sigma, `best` as the goal. place(id, state) writes node
/// id's position into state; solution(id) says whether to tag it as a solution.
template <class Node, class Place, class Solution>
void addTree(ompl::base::PlannerData& data, const ompl::base::SpaceInformation& si, const std::vector<Node>& nodes,
             int best, std::vector<ompl::base::State*>& states, Place place, Solution solution) {
  while (states.size() < nodes.size()) states.push_back(si.allocState());
  for (std::size_t id = 0; id < nodes.size(); ++id) {
    place(id, states[id]);
    const ompl::base::PlannerDataVertex vertex(states[id], static_cast<int>(id));
    if (nodes[id].parent < 0) {
      data.addStartVertex(vertex);
    } else {
      const ompl::base::PlannerDataVertex parent(states[nodes[id].parent], nodes[id].parent);
      data.addEdge(parent, vertex, ompl::base::PlannerDataEdge(), ompl::base::Cost(nodes[id].det));
    }
    if (solution(id)) data.tagState(states[id], static_cast<int>(id));
  }
  if (best >= 0) data.markGoalState(states[best]);
}

}  // namespace rimp::informative::detail

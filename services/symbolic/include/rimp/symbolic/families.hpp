// Formula families of the size bounds and benchmarks (symbolic.md, Section 4), as text.
#pragma once

#include <string>
#include <vector>

namespace rimp::symbolic::families {

/// F(p1 && F(p2 && ... F pn)); best size n+1.
std::string sequencing(int n, const std::string& prefix = "p");
/// F(grasp_1 && F(release_1_r1 && F(grasp_2 && ... F release_m_r1))); a sequencing of 2m.
std::string graspReleaseChain(int m);
/// F p1 && ... && F pn; best size 2^n.
std::string fConjunction(int n);
/// GF p1 && ... && GF pn; best size n+1.
std::string gfConjunction(int n);
/// ∧_{i<=k} F(grasp_i && F release_i_r<(i mod k)+1>); best size 3^k.
std::string rearrangement(int k);
/// !((GF p1 && ... && GF pn) -> G(q -> F r))
std::string fairResponse(int n);
/// GF(p1 && F(p2 && ... F pn)) = GF p1 && ... && GF pn
std::string gfSequence(int n);
/// (((p1 U p2) U p3) ... U pn)
std::string uLeftChain(int n);
/// p1 U (p2 U (... U pn))
std::string uRightChain(int n);
/// Somenzi & Bloem (CAV 2000) and Etessami & Holzmann (CONCUR 2000) benchmark formulas.
const std::vector<std::string>& somenziBloemEtessamiHolzmann();
/// Dwyer, Avrunin & Corbett specification patterns (the LTL mappings over p, q, r, s).
const std::vector<std::string>& dwyerPatterns();

}  // namespace rimp::symbolic::families

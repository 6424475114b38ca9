#include "rimp/reactive/diffeomorphism.hpp"

#include "rimp/reactive/autodiff.hpp"
#include "rimp/reactive/convex_decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace rimp::reactive {

using geometry::Vec2;

namespace {

Vec2 leftNormal(const Vec2& d) { return Vec2(-d.y(), d.x()).normalized(); }

std::vector<DiffeoMap::Edge> edgesOf(const Polygon& poly) {
  std::vector<DiffeoMap::Edge> edges;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 d = poly[(i + 1) % poly.size()] - poly[i];
    if (d.norm() <= 1e-12) continue;
    edges.push_back({poly[i], leftNormal(d)});
  }
  return edges;
}

// (|a|^p + |b|^p)^(1/p), written as M (1 + (m/M)^p)^(1/p) so it neither overflows nor
// underflows; at a = b = 0 (a vertex) it is 0 with a zero derivative instead of NaN.
template <class S>
S pNorm(const S& a, const S& b, int p, double inv_p) {
  S A = ad::absolute(a);
  S B = ad::absolute(b);
  if (ad::value(A) < ad::value(B)) std::swap(A, B);
  if (ad::value(A) <= 0.0) return S(0.0);
  return A * ad::powr(1.0 + ad::pown(B / A, p), inv_p);
}

// R-function conjunction folded over the edges: ∧_i ℓ_i with ℓ_i(x) = (x - a_i)·n_i,
// a ∧ b = a + b - (a^p + b^p)^(1/p) (reactive.md §2, implicit functions).
template <class S>
S rConjunction(const std::vector<DiffeoMap::Edge>& edges, const S& x, const S& y, int p,
               double inv_p) {
  S acc = (x - edges[0].a.x()) * edges[0].n.x() + (y - edges[0].a.y()) * edges[0].n.y();
  for (std::size_t i = 1; i < edges.size(); ++i) {
    const S l = (x - edges[i].a.x()) * edges[i].n.x() + (y - edges[i].a.y()) * edges[i].n.y();
    acc = acc + l - pNorm(acc, l, p, inv_p);
  }
  return acc;
}

Polygon fromIndices(const Polygon& poly, const std::vector<int>& idx) {
  Polygon out;
  for (int i : idx) out.push_back(poly[i]);
  return out;
}

// Largest t with m + t d inside every half-plane {q : (q - a)·n >= 0}.
double exitDistance(const Vec2& m, const Vec2& d, const std::vector<DiffeoMap::Edge>& region) {
  double t = std::numeric_limits<double>::infinity();
  for (const auto& h : region) {
    const double dn = d.dot(h.n);
    if (dn < -1e-15) t = std::min(t, (m - h.a).dot(h.n) / -dn);
  }
  return std::max(0.0, t);
}

// A half-plane {q : (q - a)·n >= 0} containing `keep` and excluding the interior of `other`
// (both convex, disjoint interiors), as far from `keep` as possible.
DiffeoMap::Edge separatingHalfPlane(const Polygon& keep, const Polygon& other) {
  const double tol = 1e-9;
  bool found = false;
  DiffeoMap::Edge best{};
  double best_gap = -std::numeric_limits<double>::infinity();
  for (const auto& e : edgesOf(other)) {
    const Vec2 out = -e.n;  // outward normal of `other`
    double gap = std::numeric_limits<double>::infinity();
    for (const Vec2& v : keep) gap = std::min(gap, (v - e.a).dot(out));
    if (gap >= -tol && gap > best_gap) {
      best_gap = gap;
      best = {e.a, out};
      found = true;
    }
  }
  if (found) return best;
  for (const auto& e : edgesOf(keep)) {
    double sep = -std::numeric_limits<double>::infinity();
    for (const Vec2& v : other) sep = std::max(sep, (v - e.a).dot(e.n));
    if (sep <= tol && -sep > best_gap) {
      best_gap = -sep;
      best = {e.a + 0.5 * sep * e.n, e.n};  // halfway between the two
      found = true;
    }
  }
  if (!found) throw std::logic_error("DiffeoMap: two convex pieces overlap (decomposition bug)");
  return best;
}

bool boxesOverlap(const Polygon& a, const Polygon& b) {
  const auto [alo, ahi] = geometry::boundingBox(a);
  const auto [blo, bhi] = geometry::boundingBox(b);
  return alo.x() <= bhi.x() && blo.x() <= ahi.x() && alo.y() <= bhi.y() && blo.y() <= ahi.y();
}

Polygon cleanConvex(const Polygon& p) { return geometry::removeCollinearVertices(p, {1e-10, 1e-10}); }

}  // namespace

// ---------------------------------------------------------------------------------------------
DiffeoParams DiffeoParams::fromController(const scenario::ControllerParams& c) {
  DiffeoParams d;
  d.epsilon = c.epsilon;
  d.varepsilon = c.varepsilon;
  d.mu1 = c.mu1;
  d.mu2 = c.mu2;
  d.p = static_cast<int>(std::lround(c.p));
  if (std::abs(c.p - d.p) > 1e-12) {
    throw std::invalid_argument("DiffeoParams: controller p = " + std::to_string(c.p) +
                                " must be an even integer (R-functions use x^p of signed values)");
  }
  return d;
}

void DiffeoParams::validate() const {
  auto bad = [](const std::string& what) { throw std::invalid_argument("DiffeoParams: " + what); };
  if (!(epsilon > 0.0)) bad("epsilon (switch width) must be > 0");
  if (!(varepsilon > 0.0)) bad("varepsilon (collar dilation) must be > 0");
  if (!(mu1 > 0.0) || !(mu2 > 0.0)) bad("mu1 and mu2 must be > 0");
  if (p < 2 || p % 2 != 0) bad("p must be an even integer >= 2, got " + std::to_string(p));
  if (collar_points_per_circle < 64) bad("collar_points_per_circle must be >= 64");
  if (!(disk_radius_fraction > 0.0 && disk_radius_fraction < 1.0)) {
    bad("disk_radius_fraction must be in (0, 1)");
  }
}

Disk PolygonTree::modelDisk() const {
  for (const auto& piece : pieces) {
    if (piece.role == PieceRole::kRoot) return Disk{piece.center, piece.disk_radius};
  }
  return Disk{};
}

// ---------------------------------------------------------------------------------------------
PolygonTree buildPolygonTree(const MappedObstacle& obstacle, const Polygon& workspace,
                             double varepsilon, const DiffeoParams& params) {
  const Polygon& poly = obstacle.polygon;
  const int n = static_cast<int>(poly.size());
  const auto index_pieces = hertelMehlhorn(poly);
  const int np = static_cast<int>(index_pieces.size());
  std::vector<Polygon> pieces;
  std::vector<double> areas;
  for (const auto& idx : index_pieces) {
    pieces.push_back(fromIndices(poly, idx));
    areas.push_back(geometry::signedArea(pieces.back()));
  }
  // Shared edges: piece a has consecutive indices (i, j), piece b has (j, i).
  auto sharedEdge = [&](int a, int b, int& i_out, int& j_out) {
    const auto& A = index_pieces[a];
    const auto& B = index_pieces[b];
    for (std::size_t s = 0; s < A.size(); ++s) {
      const int i = A[s], j = A[(s + 1) % A.size()];
      for (std::size_t t = 0; t < B.size(); ++t) {
        if (B[t] == j && B[(t + 1) % B.size()] == i) {
          i_out = i;
          j_out = j;
          return true;
        }
      }
    }
    return false;
  };

  // Root: the piece with the longest edge on the workspace boundary, else the largest.
  int root = -1;
  int root_i = -1;
  if (obstacle.touches_boundary) {
    double best = 0.0;
    for (int a = 0; a < np; ++a) {
      const auto& A = index_pieces[a];
      for (std::size_t s = 0; s < A.size(); ++s) {
        const int i = A[s], j = A[(s + 1) % A.size()];
        if ((j - i + n) % n != 1) continue;  // a diagonal, not a polygon edge
        const Vec2 m = 0.5 * (poly[i] + poly[j]);
        if (geometry::distanceToBoundary(workspace, poly[i]) > 1e-7 ||
            geometry::distanceToBoundary(workspace, poly[j]) > 1e-7 ||
            geometry::distanceToBoundary(workspace, m) > 1e-7) {
          continue;
        }
        const double len = (poly[j] - poly[i]).norm();
        if (len > best) { best = len; root = a; root_i = i; }
      }
    }
  }
  const bool purged = root >= 0;
  if (!purged) root = static_cast<int>(std::max_element(areas.begin(), areas.end()) - areas.begin());

  // BFS over shared edges.
  std::vector<int> parent(np, -2), depth(np, 0), order;
  std::vector<std::pair<int, int>> edge(np, {-1, -1});
  std::deque<int> queue{root};
  parent[root] = -1;
  while (!queue.empty()) {
    const int a = queue.front();
    queue.pop_front();
    order.push_back(a);
    for (int b = 0; b < np; ++b) {
      int i, j;
      if (parent[b] != -2 || !sharedEdge(b, a, i, j)) continue;
      parent[b] = a;
      depth[b] = depth[a] + 1;
      edge[b] = {i, j};  // CCW in the child b
      queue.push_back(b);
    }
  }
  if (static_cast<int>(order.size()) != np) {
    throw std::logic_error("DiffeoMap: convex pieces are not connected by shared edges");
  }
  // Application order: decreasing depth, root last.
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return depth[a] > depth[b]; });
  std::vector<int> position(np);
  for (int k = 0; k < np; ++k) position[order[k]] = k;

  PolygonTree tree;
  tree.polygon = poly;
  tree.touches_boundary = purged;
  tree.varepsilon = varepsilon;
  for (int k = 0; k < np; ++k) {
    const int a = order[k];
    ConvexPiece piece;
    piece.depth = depth[a];
    piece.parent = parent[a] < 0 ? -1 : position[parent[a]];
    const bool is_root = a == root;
    if (is_root && !purged) {
      piece.role = PieceRole::kRoot;
      piece.vertices = pieces[a];
      Vec2 c = Vec2::Zero();
      for (const Vec2& v : piece.vertices) c += v;
      piece.center = c / static_cast<double>(piece.vertices.size());
      piece.disk_radius =
          params.disk_radius_fraction * geometry::distanceToBoundary(piece.vertices, piece.center);
      piece.collar = cleanConvex(clipByConvex(
          dilatePolygon(piece.vertices, varepsilon, DilationJoin::kRound, params.collar_points_per_circle),
          workspace));
      tree.pieces.push_back(std::move(piece));
      continue;
    }
    piece.role = is_root ? PieceRole::kPurgedRoot : PieceRole::kChild;
    const int i0 = is_root ? root_i : edge[a].first;
    // Rotate so that the shared edge comes first.
    const auto& idx = index_pieces[a];
    const auto it = std::find(idx.begin(), idx.end(), i0);
    std::vector<int> rotated(it, idx.end());
    rotated.insert(rotated.end(), idx.begin(), it);
    piece.vertices = fromIndices(poly, rotated);
    const Polygon& P = piece.vertices;
    const int m = static_cast<int>(P.size());
    const Vec2 v0 = P[0], v1 = P[1];
    const Vec2 mid = 0.5 * (v0 + v1);
    const Vec2 n_in = leftNormal(v1 - v0);  // into P
    // Region keeping P ∪ triangle(v0, c, v1) convex: beyond e, inside the lines of the two
    // edges adjacent to e, and inside the parent (or, for a purge, within |e|/2 of the wall).
    std::vector<DiffeoMap::Edge> region{{P[m - 1], leftNormal(v0 - P[m - 1])},
                                        {v1, leftNormal(P[2 % m] - v1)},
                                        {v0, -n_in}};
    Vec2 dir;
    if (is_root) {
      dir = -n_in;
      region.push_back({v0 - 0.5 * (v1 - v0).norm() * n_in, n_in});
    } else {
      for (const auto& e : edgesOf(pieces[parent[a]])) region.push_back(e);
      Vec2 far = P[2 % m];
      for (const Vec2& v : P) {
        if ((v - v0).dot(n_in) > (far - v0).dot(n_in)) far = v;
      }
      dir = (mid - far).normalized();
    }
    double t = exitDistance(mid, dir, region);
    if (!std::isfinite(t)) t = (v1 - v0).norm();
    piece.center = mid + 0.5 * t * dir;
    const Vec2 c = piece.center;
    Polygon hat{v0, c};
    hat.insert(hat.end(), P.begin() + 1, P.end());
    Polygon collar = dilatePolygon(hat, varepsilon, DilationJoin::kRound, params.collar_points_per_circle);
    collar = geometry::clipHalfPlane(collar, v0, leftNormal(c - v0));
    collar = geometry::clipHalfPlane(collar, c, leftNormal(v1 - c));
    // Minus every later piece except the parent (by a separating half-plane, which keeps
    // the collar convex), inside the workspace.
    for (int l = k + 1; l < np; ++l) {
      const int b = order[l];
      if (b == parent[a] || !boxesOverlap(collar, pieces[b])) continue;
      const auto h = separatingHalfPlane(hat, pieces[b]);
      collar = geometry::clipHalfPlane(collar, h.a, h.n);
    }
    piece.collar = cleanConvex(clipByConvex(collar, workspace));
    tree.pieces.push_back(std::move(piece));
  }
  return tree;
}

// ---------------------------------------------------------------------------------------------
std::shared_ptr<const DiffeoMap> DiffeoMap::build(const Polygon& workspace,
                                                  const std::vector<Polygon>& familiar,
                                                  double body_radius,
                                                  const DiffeoParams& params) {
  params.validate();
  const Polygon ws = geometry::counterClockwise(workspace);
  const auto obstacles = preprocessFamiliarPolygons(ws, familiar, body_radius, params.preprocess);
  std::vector<PolygonTree> trees;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    // Halve ϵ while the collar could reach another obstacle's collar or (for an obstacle not
    // purged into the wall) the workspace boundary.
    double gap = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < obstacles.size(); ++j) {
      if (j != i) gap = std::min(gap, 0.5 * polygonDistance(obstacles[i].polygon, obstacles[j].polygon));
    }
    if (!obstacles[i].touches_boundary) {
      for (const Vec2& v : obstacles[i].polygon) gap = std::min(gap, geometry::distanceToBoundary(ws, v));
    }
    if (!(gap > 0.0)) {
      std::ostringstream why;
      why << "DiffeoMap: familiar obstacle " << i << " near " << geometry::toString(obstacles[i].polygon.front())
          << " touches another obstacle or the wall only at a point after dilation by " << body_radius
          << "; no collar fits";
      throw std::invalid_argument(why.str());
    }
    double ve = params.varepsilon;
    while (ve >= gap) ve *= 0.5;
    trees.push_back(buildPolygonTree(obstacles[i], ws, ve, params));
  }
  return fromTrees(ws, std::move(trees), body_radius, params);
}

std::shared_ptr<const DiffeoMap> DiffeoMap::fromTrees(const Polygon& workspace,
                                                      std::vector<PolygonTree> trees,
                                                      double body_radius,
                                                      const DiffeoParams& params) {
  params.validate();
  std::shared_ptr<DiffeoMap> map(new DiffeoMap());
  map->workspace_ = geometry::counterClockwise(workspace);
  map->body_radius_ = body_radius;
  map->params_ = params;
  for (std::size_t t = 0; t < trees.size(); ++t) {
    for (std::size_t k = 0; k < trees[t].pieces.size(); ++k) {
      const ConvexPiece& piece = trees[t].pieces[k];
      auto fail = [&](const std::string& why) {
        std::ostringstream s;
        s << "DiffeoMap: tree " << t << ", piece " << k << ": " << why;
        throw std::invalid_argument(s.str());
      };
      if (!isConvexCcw(piece.vertices, 1e-9)) fail("vertices are not convex counter-clockwise");
      if (!isConvexCcw(piece.collar, 1e-9)) fail("collar is not convex counter-clockwise");
      CompiledPiece cp;
      cp.center = piece.center;
      cp.is_root = piece.role == PieceRole::kRoot;
      if (cp.is_root) {
        if (!(piece.disk_radius > 0.0)) fail("root disk radius must be > 0");
        cp.rho = piece.disk_radius;
        cp.augmented = edgesOf(piece.vertices);
      } else {
        const Vec2 v0 = piece.vertices[0], v1 = piece.vertices[1];
        cp.ne = leftNormal(v1 - v0);
        cp.nu_numerator = (v0 - piece.center).dot(cp.ne);
        if (!(std::abs(cp.nu_numerator) > 1e-12)) fail("centre lies on the shared edge's line");
        Polygon hat{v0, piece.center};
        hat.insert(hat.end(), piece.vertices.begin() + 1, piece.vertices.end());
        if (!isConvexCcw(hat, 1e-9)) fail("augmented polygon P̂ is not convex (bad centre)");
        cp.augmented = edgesOf(hat);
      }
      cp.collar = edgesOf(piece.collar);
      const auto [lo, hi] = geometry::boundingBox(piece.collar);
      cp.box_lo = lo;
      cp.box_hi = hi;
      map->compiled_.push_back(std::move(cp));
    }
  }
  for (const auto& tree : trees) map->tree_boxes_.push_back(geometry::boundingBox(tree.polygon));
  map->trees_ = std::move(trees);
  return map;
}

// ---------------------------------------------------------------------------------------------
// One elementary map h_P (reactive.md §2): h_P(x) = x + σ(x)(ν(x) - 1)(x - c), applied over
// every piece in order. S is double or a dual number; the chain rule comes with it.
template <class S>
bool DiffeoMap::apply(S& x, S& y) const {
  const double eps = params_.epsilon, mu1 = params_.mu1, mu2 = params_.mu2;
  const int p = params_.p;
  const double inv_p = 1.0 / p;
  bool valid = true;
  for (const CompiledPiece& cp : compiled_) {
    const double xv = ad::value(x), yv = ad::value(y);
    if (xv <= cp.box_lo.x() || xv >= cp.box_hi.x() || yv <= cp.box_lo.y() || yv >= cp.box_hi.y()) continue;
    // Outside the collar (some ℓ_i <= 0) σ_γ = 0 and h_P is the identity, with all derivatives.
    bool inside_collar = true;
    for (const Edge& e : cp.collar) {
      if ((xv - e.a.x()) * e.n.x() + (yv - e.a.y()) * e.n.y() <= 0.0) { inside_collar = false; break; }
    }
    if (!inside_collar) continue;
    const S beta = -rConjunction(cp.augmented, x, y, p, inv_p);
    if (ad::value(beta) >= eps) continue;  // σ_β = 0
    const S gamma = rConjunction(cp.collar, x, y, p, inv_p);
    const S dx = x - cp.center.x();
    const S dy = y - cp.center.y();
    const S dist = ad::sqrt(dx * dx + dy * dy);
    if (ad::value(dist) <= 1e-12) return false;  // at the centre: inside the obstacle
    S nu;
    if (cp.is_root) {
      nu = cp.rho / dist;
    } else {
      const S proj = dx * cp.ne.x() + dy * cp.ne.y();
      if (std::abs(ad::value(proj)) <= 1e-12) return false;
      nu = cp.nu_numerator / proj;  // central projection from c onto e's line
    }
    S sigma;
    if (ad::value(beta) <= 0.0 || ad::value(gamma) <= 0.0) {
      valid = ad::value(beta) > 0.0 && valid;
      sigma = S(ad::value(gamma) <= 0.0 && ad::value(beta) > 0.0 ? 0.0 : 1.0);
    } else {
      // σ_β = exp(-μ1/(ε - β)) / exp(-μ1/ε); σ_γ = exp(-μ2/α), α = γ/‖x - c‖;
      // σ = σ_γ σ_β / (σ_γ σ_β + 1 - σ_β).
      const S sb = ad::exp(mu1 / eps - mu1 / (eps - beta));
      const S sg = ad::exp(-mu2 * dist / gamma);
      const S num = sg * sb;
      sigma = num / (num + 1.0 - sb);
    }
    const S f = sigma * (nu - 1.0);
    x = x + f * dx;
    y = y + f * dy;
  }
  return valid;
}

Vec2 DiffeoMap::map(const Vec2& x) const {
  double a = x.x(), b = x.y();
  apply(a, b);
  return Vec2(a, b);
}

DiffeoEvaluation DiffeoMap::evaluate(const Vec2& x, int order) const {
  DiffeoEvaluation out;
  if (order <= 0) {
    double a = x.x(), b = x.y();
    out.valid = apply(a, b);
    out.h = Vec2(a, b);
  } else if (order == 1) {
    using D = ad::Dual<double>;
    D a(x.x(), 1.0, 0.0), b(x.y(), 0.0, 1.0);
    out.valid = apply(a, b);
    out.h = Vec2(a.v, b.v);
    out.Dh << a.d[0], a.d[1], b.d[0], b.d[1];
  } else {
    using D1 = ad::Dual<double>;
    using D2 = ad::Dual<D1>;
    D2 a(D1(x.x(), 1.0, 0.0), D1(1.0), D1(0.0));
    D2 b(D1(x.y(), 0.0, 1.0), D1(0.0), D1(1.0));
    out.valid = apply(a, b);
    out.h = Vec2(a.v.v, b.v.v);
    out.Dh << a.v.d[0], a.v.d[1], b.v.d[0], b.v.d[1];
    out.D2h[0] << a.d[0].d[0], a.d[0].d[1], a.d[1].d[0], a.d[1].d[1];
    out.D2h[1] << b.d[0].d[0], b.d[0].d[1], b.d[1].d[0], b.d[1].d[1];
  }
  return out;
}

bool DiffeoMap::insideObstacle(const Vec2& p) const {
  for (std::size_t t = 0; t < trees_.size(); ++t) {
    const auto& [lo, hi] = tree_boxes_[t];
    if (p.x() < lo.x() || p.x() > hi.x() || p.y() < lo.y() || p.y() > hi.y()) continue;
    if (geometry::contains(trees_[t].polygon, p)) return true;
  }
  return false;
}

std::vector<Disk> DiffeoMap::modelDisks() const {
  std::vector<Disk> disks;
  for (const auto& tree : trees_) {
    if (!tree.touches_boundary) disks.push_back(tree.modelDisk());
  }
  return disks;
}

}  // namespace rimp::reactive

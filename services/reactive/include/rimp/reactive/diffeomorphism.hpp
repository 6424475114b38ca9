// The change of coordinates h from the mapped space (workspace minus the dilated familiar
// polygons) to the model space (each familiar polygon a disk, or purged into the wall),
// Vasilopoulos et al. RA-L 2020 / reactive.md §2. Built once per set of familiar polygons;
// a built DiffeoMap is immutable and shared (std::shared_ptr<const DiffeoMap>) so a controller
// can swap in a new one atomically while a step is running on the old one.
#pragma once

#include "rimp/geometry/polygon.hpp"
#include "rimp/reactive/polygon_preprocessing.hpp"
#include "rimp/scenario/scenario.hpp"

#include <Eigen/Core>
#include <Eigen/LU>

#include <array>
#include <memory>
#include <vector>

namespace rimp::reactive {

using geometry::Disk;

struct DiffeoParams {
  double epsilon{1.0};     ///< ε: width of the switch σ_β (β < ε)
  double varepsilon{1.0};  ///< ϵ: collar dilation (halved per obstacle while too close to another)
  double mu1{2.0};         ///< σ_β steepness
  double mu2{0.05};        ///< σ_γ steepness
  int p{20};               ///< R-function exponent (an even integer)
  PreprocessParams preprocess;     ///< dilation by the body radius, union, simplification
  int collar_points_per_circle{64};  ///< round joins of the collar dilation (>= 64)
  /// Root disk radius as a fraction of the distance from the centre to the root's boundary.
  double disk_radius_fraction{0.8};

  static DiffeoParams fromController(const scenario::ControllerParams& c);
  /// Throws std::invalid_argument naming the offending parameter.
  void validate() const;
};

enum class PieceRole {
  kRoot,        ///< mapped onto the model disk (centre, radius)
  kChild,       ///< purged into its parent across the shared edge
  kPurgedRoot,  ///< root touching the boundary: purged into the wall (parent = the outside)
};

/// One convex piece of a familiar polygon's tree (reactive.md §2 steps 2-4).
struct ConvexPiece {
  PieceRole role{PieceRole::kChild};
  /// Counter-clockwise. For kChild and kPurgedRoot the shared edge e = [v0, v1] comes first:
  /// vertices[0] = v0, vertices[1] = v1.
  Polygon vertices;
  geometry::Vec2 center{0.0, 0.0};
  int parent{-1};           ///< index into PolygonTree::pieces; -1 for the root
  int depth{0};
  double disk_radius{0.0};  ///< kRoot only: ρ
  Polygon collar;           ///< P̃: convex, counter-clockwise
};

/// The tree of one mapped-space obstacle; pieces in application order (leaves first, root last).
struct PolygonTree {
  Polygon polygon;               ///< the dilated, merged, clipped obstacle
  bool touches_boundary{false};
  double varepsilon{0.0};        ///< collar dilation actually used
  std::vector<ConvexPiece> pieces;

  /// The model-space disk of a root not touching the boundary (radius 0 when purged).
  Disk modelDisk() const;
};

/// h(x), Dh(x) and, for order 2, the Hessians D2h[m] = ∇²h_m.
struct DiffeoEvaluation {
  geometry::Vec2 h{0.0, 0.0};
  Eigen::Matrix2d Dh{Eigen::Matrix2d::Identity()};
  std::array<Eigen::Matrix2d, 2> D2h{Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Zero()};
  /// False when x lies inside an augmented piece P̂ (inside an obstacle): h is then only a
  /// clamped extension (σ = 1) and must not be used for control.
  bool valid{true};
};

class DiffeoMap {
 public:
  /// The full construction: preprocessing, convex decomposition, trees, centres, collars.
  static std::shared_ptr<const DiffeoMap> build(const Polygon& workspace,
                                                const std::vector<Polygon>& familiar,
                                                double body_radius, const DiffeoParams& params);
  /// From explicit trees (pieces, centres, radii, collars), e.g. a reference decomposition.
  /// Checks convexity and orientation and throws std::invalid_argument on bad input.
  static std::shared_ptr<const DiffeoMap> fromTrees(const Polygon& workspace,
                                                    std::vector<PolygonTree> trees,
                                                    double body_radius, const DiffeoParams& params);

  /// h(x) only.
  geometry::Vec2 map(const geometry::Vec2& x) const;
  /// order 0: h; 1: h, Dh; 2: h, Dh, D²h (forward-mode automatic differentiation).
  DiffeoEvaluation evaluate(const geometry::Vec2& x, int order) const;

  /// True when p lies inside a mapped-space (dilated) familiar obstacle.
  bool insideObstacle(const geometry::Vec2& p) const;
  /// Model disks of the obstacles not touching the boundary.
  std::vector<Disk> modelDisks() const;
  const std::vector<PolygonTree>& trees() const { return trees_; }
  const Polygon& workspace() const { return workspace_; }
  double bodyRadius() const { return body_radius_; }
  const DiffeoParams& params() const { return params_; }

  struct Edge {
    geometry::Vec2 a;  ///< a point of the edge's line
    geometry::Vec2 n;  ///< unit inward normal
  };
  struct CompiledPiece {
    std::vector<Edge> augmented;  ///< edges of P̂
    std::vector<Edge> collar;     ///< edges of P̃
    geometry::Vec2 center;
    bool is_root{false};
    double rho{0.0};
    geometry::Vec2 ne{0.0, 0.0};  ///< unit normal of the shared edge
    double nu_numerator{0.0};     ///< (v0 - c)·n_e
    geometry::Vec2 box_lo, box_hi;  ///< collar bounding box (cheap rejection)
  };

 private:
  DiffeoMap() = default;
  template <class S>
  bool apply(S& x, S& y) const;

  Polygon workspace_;
  std::vector<PolygonTree> trees_;
  std::vector<CompiledPiece> compiled_;  ///< every piece of every tree, in application order
  std::vector<std::pair<geometry::Vec2, geometry::Vec2>> tree_boxes_;  ///< obstacle bounding boxes
  double body_radius_{0.0};
  DiffeoParams params_;
};

/// The tree of one obstacle (convex decomposition, root, BFS, centres, collars) with collar
/// dilation `varepsilon`. Exposed for tests.
PolygonTree buildPolygonTree(const MappedObstacle& obstacle, const Polygon& workspace,
                             double varepsilon, const DiffeoParams& params);

}  // namespace rimp::reactive

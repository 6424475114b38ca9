// Scenario loader: YAML text -> Knowledge (+ Truth), with every problem collected.
//
// Schema (also in deploy/scenarios/README.md; keep the two in step). Sequence indices in key
// paths are 0-based (objects[1] is the second entry). "R" marks a required key; every other key
// takes the default of its struct field in scenario.hpp.
//
//   name: string                       scenario name (default: the file stem)
//   description: string                what the scenario shows (default: "")
//   robot:                             R (the section)
//     radius: > 0                      R  robot disk radius r [m]
//     v_max: > 0                          fore-aft speed limit [m/s]
//     omega_max: > 0                      turn-rate limit [rad/s]
//     initial_pose: [x, y, psi]        R  start position [m] and heading [rad]
//   sensor:
//     range: > 0                          sensing range of scanner and camera [m]
//     fov: (0, 2 pi]                      field of view centred on the heading [rad]
//     rays: integer 1..10000              range-scanner rays
//     noise_fraction: >= 0                camera noise std / distance (paper: 0.05)
//     noise_floor: > 0                    camera noise std floor [m] (keeps R positive definite)
//     scan_noise_std: >= 0                range-scanner noise std [m]
//     per_axis_noise: bool                R = (0.05 ⊙ p)^2 per axis instead of isotropic
//   workspace:                         R (the section)
//     boundary: [[x, y], ...]          R  outer boundary, simple polygon (any orientation)
//     known: [{name, vertices}]           known polygonal obstacles; may touch the boundary
//   regions: [{name, polygon}]            task regions; name a lowercase identifier
//                                         ([a-z][a-z0-9_]*), used in release_<i>_<name>
//   objects:                           R  list of movable objects, ids exactly 1..N
//     - id: integer                    R
//       radius: > 0                    R  rho_i [m]
//       prior:                         R
//         mean: [x, y]                 R  mu_i(0), inside the workspace
//         covariance: [[a, b], [c, d]] R  Sigma_i(0), symmetric positive definite
//   task: string                       R  LTL formula over grasp_<i>, release_<i>_<region>
//   thresholds: {eps, eps_sigma, eps_mu}            all > 0
//   planner: {step > 0, min_step > 0, feasible_mean_sigmas > 0, p_v in (0,1), p_u in (0,1), group_cap >= 0, allow_stay, check_segments,
//             time_budget > 0, max_iterations >= 1, first_solution, seed >= 0}
//   controller: {k_v, k_omega, epsilon, varepsilon, mu1, mu2, p, goal_tolerance,
//                waypoint_tolerance, stall_time (all > 0), max_fix_episodes >= 0}
//   executor: {...}                       the action executor's tuning, one key per field of
//                                         ExecutorSettings (executor_settings.hpp: unit, default
//                                         and lower bound of each; deploy/scenarios/README.md)
//   sim: {dt, time_limit, lockstep_timeout, grasp_tolerance (all > 0), grasp_facing in (0, pi],
//         seed >= 0}; dt >= 1e-4, time_limit / dt <= 1e7
//   truth:                             R  what only the simulator reads
//     objects: [{id, position: [x, y]}]   R  one entry per object
//     unknown_obstacles:                     strictly convex polygons or disks
//       - {name, polygon: [[x, y], ...]}
//       - {name, disk: {center: [x, y], radius: > 0}}
//     recognizable: [{name, vertices}]       simple polygons, identified once seen
//
// Beyond the types and ranges above the whole file is checked for consistency: polygons simple
// and non-degenerate (normalized to counter-clockwise), unknown polygons strictly convex, the
// robot's start disk and every object's true disk inside the boundary and clear of every obstacle
// and of each other, prior means inside the workspace, regions inside the workspace with their
// centroid (the release target) inside them and outside every known obstacle, no obstacle
// entirely outside the workspace, unique names and ids, truth ids matching the object ids.
//
// Every count and size has an upper bound (scenario.hpp, limits; the README's "Limits"), and
// every string must be valid UTF-8.
//
// Every problem becomes one Diagnostic (file, 1-based line and column from YAML::Mark, dotted key
// path, reason); nothing stops at the first problem, so a user fixes a file in one pass.
#include "rimp/scenario/scenario.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

namespace rimp::scenario {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Tolerance for "touching is not colliding": metre-scale scenes written with a few decimals.
constexpr double kContactTolerance = 1e-9;

struct Where {
  int line{0};
  int column{0};
  std::string path;
};

Where whereOf(const YAML::Node& node, std::string path) {
  Where where;
  where.path = std::move(path);
  if (node.IsDefined()) {
    const YAML::Mark mark = node.Mark();
    if (!mark.is_null()) {
      where.line = mark.line + 1;
      where.column = mark.column + 1;
    }
  }
  return where;
}

std::string join(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string indexed(const std::string& parent, std::size_t i) {
  return parent + "[" + std::to_string(i) + "]";
}

std::string quoted(const std::string& text) { return "\"" + text + "\""; }

std::string number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "no value (null)";
    case YAML::NodeType::Scalar:
      return (node.Tag() == "!" ? "the quoted string " : "") + quoted(node.Scalar());
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "nothing";
  }
}

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string listOf(const std::vector<std::string>& names) {
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i) text += (i ? ", " : "") + names[i];
  return text;
}

class Report {
 public:
  explicit Report(std::string file) : file_(std::move(file)) {}

  void add(const Where& where, std::string reason) {
    diagnostics_.push_back({file_, where.line, where.column, where.path, std::move(reason)});
  }
  void add(const YAML::Node& node, const std::string& path, std::string reason) {
    add(whereOf(node, path), std::move(reason));
  }
  bool empty() const { return diagnostics_.empty(); }
  std::size_t size() const { return diagnostics_.size(); }

  std::vector<Diagnostic> take() {
    // File order, like a compiler; problems without a position (line 0) last.
    std::stable_sort(diagnostics_.begin(), diagnostics_.end(),
                     [](const Diagnostic& a, const Diagnostic& b) {
                       const int la = a.line > 0 ? a.line : std::numeric_limits<int>::max();
                       const int lb = b.line > 0 ? b.line : std::numeric_limits<int>::max();
                       if (la != lb) return la < lb;
                       return a.column < b.column;
                     });
    return std::move(diagnostics_);
  }

 private:
  std::string file_;
  std::vector<Diagnostic> diagnostics_;
};

// A YAML mapping checked against the keys it may hold: unknown keys (with the nearest known
// one suggested) and duplicate keys are reported once, here.
class MapView {
 public:
  MapView(Report& report, const YAML::Node& node, std::string path,
          std::vector<std::string> keys)
      : report_(report), node_(node), path_(std::move(path)), keys_(std::move(keys)) {
    if (!node.IsMap()) {
      ok_ = false;
      report_.add(node, path_.empty() ? std::string{} : path_,
                  "expected a mapping with keys {" + listOf(keys_) + "}, got " + describe(node));
      return;
    }
    for (auto it = node.begin(); it != node.end(); ++it) {
      // Copies: the iterator's pair is a temporary, references into it would dangle.
      const YAML::Node key_node = it->first;
      const YAML::Node value_node = it->second;
      if (!key_node.IsScalar()) {
        report_.add(key_node, path_, "a key must be a plain name, got " + describe(key_node));
        continue;
      }
      const std::string key = key_node.Scalar();
      if (std::find(keys_.begin(), keys_.end(), key) == keys_.end()) {
        report_.add(key_node, join(path_, key), "unknown key" + suggestion(key));
        continue;
      }
      const auto found = entries_.find(key);
      if (found != entries_.end()) {
        report_.add(key_node, join(path_, key),
                    "duplicate key (first given at line " +
                        std::to_string(whereOf(found->second.first, "").line) + ")");
        continue;
      }
      entries_.emplace(key, std::make_pair(key_node, value_node));
    }
  }

  bool ok() const { return ok_; }
  const std::string& path() const { return path_; }
  std::string path(const std::string& key) const { return join(path_, key); }
  const YAML::Node& node() const { return node_; }

  const YAML::Node* get(const std::string& key) const {
    const auto found = entries_.find(key);
    return found == entries_.end() ? nullptr : &found->second.second;
  }

  const YAML::Node* require(const std::string& key) const {
    const YAML::Node* value = get(key);
    if (!value && ok_) report_.add(node_, path(key), "missing required key '" + key + "'");
    return value;
  }

 private:
  std::string suggestion(const std::string& key) const {
    std::string best;
    std::size_t best_distance = std::numeric_limits<std::size_t>::max();
    for (const auto& known : keys_) {
      const std::size_t d = editDistance(key, known);
      if (d < best_distance) {
        best_distance = d;
        best = known;
      }
    }
    if (!best.empty() && best_distance <= std::max<std::size_t>(2, key.size() / 3))
      return "; did you mean '" + best + "'?";
    return "; known keys here: " + listOf(keys_);
  }

  Report& report_;
  YAML::Node node_;
  std::string path_;
  std::vector<std::string> keys_;
  std::map<std::string, std::pair<YAML::Node, YAML::Node>> entries_;
  bool ok_{true};
};

// ----- scalar readers: each reports its own problem and returns false on one -----

enum class Range { Any, Positive, NonNegative, OpenUnit };

bool readDouble(Report& report, const YAML::Node& node, const std::string& path, double& out) {
  if (!node.IsScalar() || node.Tag() == "!") {
    report.add(node, path, "expected a number, got " + describe(node));
    return false;
  }
  double value = 0.0;
  try {
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    report.add(node, path, "expected a number, got " + describe(node));
    return false;
  }
  if (std::isnan(value)) {
    report.add(node, path, "is NaN; expected a finite number");
    return false;
  }
  if (std::isinf(value)) {
    report.add(node, path, "is infinite; expected a finite number");
    return false;
  }
  out = value;
  return true;
}

bool readReal(Report& report, const YAML::Node& node, const std::string& path, double& out,
              Range range) {
  double value = 0.0;
  if (!readDouble(report, node, path, value)) return false;
  switch (range) {
    case Range::Any:
      break;
    case Range::Positive:
      if (!(value > 0.0)) {
        report.add(node, path, "must be positive (> 0), got " + number(value));
        return false;
      }
      break;
    case Range::NonNegative:
      if (value < 0.0) {
        report.add(node, path, "must not be negative, got " + number(value));
        return false;
      }
      break;
    case Range::OpenUnit:
      if (!(value > 0.0 && value < 1.0)) {
        report.add(node, path,
                   "is a probability and must lie in the open interval (0, 1), got " +
                       number(value));
        return false;
      }
      break;
  }
  out = value;
  return true;
}

bool plainInteger(const std::string& text, bool allow_sign) {
  std::size_t i = 0;
  if (allow_sign && !text.empty() && (text[0] == '-' || text[0] == '+')) i = 1;
  if (i >= text.size()) return false;
  for (; i < text.size(); ++i)
    if (text[i] < '0' || text[i] > '9') return false;
  return true;
}

bool readInt(Report& report, const YAML::Node& node, const std::string& path, int& out,
             int minimum) {
  if (!node.IsScalar() || node.Tag() == "!" || !plainInteger(node.Scalar(), true)) {
    report.add(node, path, "expected an integer, got " + describe(node));
    return false;
  }
  errno = 0;
  const long long value = std::strtoll(node.Scalar().c_str(), nullptr, 10);
  if (errno == ERANGE || value > std::numeric_limits<int>::max() ||
      value < std::numeric_limits<int>::min()) {
    report.add(node, path, "is out of the integer range");
    return false;
  }
  if (value < minimum) {
    report.add(node, path,
               "must be at least " + std::to_string(minimum) + ", got " + std::to_string(value));
    return false;
  }
  out = static_cast<int>(value);
  return true;
}

// The documented upper bounds (scenario.hpp, limits; deploy/scenarios/README.md, "Limits").
std::string limitReason(const std::string& what, std::size_t limit) {
  return "has " + what + "; the limit is " + std::to_string(limit) +
         " (see \"Limits\" in deploy/scenarios/README.md)";
}

bool atMost(Report& report, const YAML::Node& node, const std::string& path, int value, int limit) {
  if (value <= limit) return true;
  report.add(node, path,
             "is " + std::to_string(value) + "; the limit is " + std::to_string(limit) +
                 " (see \"Limits\" in deploy/scenarios/README.md)");
  return false;
}

// A list with more entries than its limit is reported once, at the list, and not read further.
bool listWithin(Report& report, const YAML::Node& node, const std::string& path, std::size_t limit,
                const char* entries) {
  if (!node.IsSequence() || node.size() <= limit) return true;
  report.add(node, path, limitReason(std::to_string(node.size()) + " " + entries, limit));
  return false;
}

bool readSeed(Report& report, const YAML::Node& node, const std::string& path,
              std::uint64_t& out) {
  if (!node.IsScalar() || node.Tag() == "!" || !plainInteger(node.Scalar(), false)) {
    report.add(node, path, "expected a non-negative integer seed, got " + describe(node));
    return false;
  }
  errno = 0;
  const unsigned long long value = std::strtoull(node.Scalar().c_str(), nullptr, 10);
  if (errno == ERANGE) {
    report.add(node, path, "does not fit in 64 bits");
    return false;
  }
  out = static_cast<std::uint64_t>(value);
  return true;
}

bool readBool(Report& report, const YAML::Node& node, const std::string& path, bool& out) {
  if (node.IsScalar() && node.Tag() != "!") {
    try {
      out = node.as<bool>();
      return true;
    } catch (const YAML::Exception&) {
    }
  }
  report.add(node, path, "expected true or false, got " + describe(node));
  return false;
}

// Offset of the first byte that is not part of valid UTF-8 (YAML text is Unicode; names end
// up in logs, DDS strings and JSON summaries), or nothing.
std::optional<std::size_t> invalidUtf8(const std::string& s) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  for (std::size_t i = 0; i < s.size();) {
    const unsigned c = p[i];
    std::size_t len = c < 0x80 ? 1 : (c >= 0xC2 && c <= 0xDF) ? 2 : (c >= 0xE0 && c <= 0xEF) ? 3
                                                           : (c >= 0xF0 && c <= 0xF4) ? 4 : 0;
    if (len == 0 || i + len > s.size()) return i;
    unsigned code = len == 1 ? c : c & (0x7Fu >> len);
    for (std::size_t k = 1; k < len; ++k) {
      if ((p[i + k] & 0xC0u) != 0x80u) return i;
      code = (code << 6) | (p[i + k] & 0x3Fu);
    }
    if ((len == 3 && code < 0x800) || (len == 4 && (code < 0x10000 || code > 0x10FFFF)) ||
        (code >= 0xD800 && code <= 0xDFFF))
      return i;
    i += len;
  }
  return std::nullopt;
}

bool readString(Report& report, const YAML::Node& node, const std::string& path,
                std::string& out, bool allow_empty) {
  if (!node.IsScalar()) {
    report.add(node, path, "expected a string, got " + describe(node));
    return false;
  }
  if (const auto bad = invalidUtf8(node.Scalar())) {
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned char>(node.Scalar()[*bad]));
    report.add(node, path, std::string("is not valid UTF-8 (byte ") + byte + " at offset " +
                               std::to_string(*bad) + "); save the file as UTF-8");
    return false;
  }
  if (!allow_empty && node.Scalar().find_first_not_of(" \t\r\n") == std::string::npos) {
    report.add(node, path, "must not be empty");
    return false;
  }
  out = node.Scalar();
  return true;
}

bool readNumbers(Report& report, const YAML::Node& node, const std::string& path,
                 std::size_t count, const char* shape, std::vector<double>& out) {
  if (!node.IsSequence()) {
    report.add(node, path, std::string("expected ") + shape + ", got " + describe(node));
    return false;
  }
  if (node.size() != count) {
    report.add(node, path,
               std::string("expected ") + shape + " (" + std::to_string(count) + " numbers), got " +
                   std::to_string(node.size()));
    return false;
  }
  out.assign(count, 0.0);
  bool ok = true;
  for (std::size_t i = 0; i < count; ++i)
    ok = readDouble(report, node[i], indexed(path, i), out[i]) && ok;
  return ok;
}

bool readVec2(Report& report, const YAML::Node& node, const std::string& path, Vec2& out) {
  std::vector<double> values;
  if (!readNumbers(report, node, path, 2, "a point [x, y]", values)) return false;
  out = Vec2(values[0], values[1]);
  return true;
}

// Why a polygon is unusable, or nothing. Indices are 0-based, as in key paths.
std::optional<std::string> polygonProblem(const Polygon& polygon) {
  const std::size_t n = polygon.size();
  if (n < 3)
    return "has " + std::to_string(n) + " vertices; a polygon needs at least 3";
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    if ((polygon[i] - polygon[j]).norm() < 1e-12)
      return "is degenerate: vertices " + std::to_string(i) + " and " + std::to_string(j) +
             " coincide";
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through the closing edge
      if (geometry::segmentsIntersect(polygon[i], polygon[(i + 1) % n], polygon[j],
                                      polygon[(j + 1) % n]))
        return "is self-intersecting: edge " + std::to_string(i) + "-" +
               std::to_string((i + 1) % n) + " meets edge " + std::to_string(j) + "-" +
               std::to_string((j + 1) % n);
    }
  }
  if (std::abs(geometry::signedArea(polygon)) < 1e-9)
    return "is degenerate: its area is zero (all vertices on one line)";
  if (!geometry::isSimple(polygon))
    return "is degenerate: it folds back on itself (an edge doubles back along its neighbour)";
  return std::nullopt;
}

bool readPolygon(Report& report, const YAML::Node& node, const std::string& path,
                 Polygon& out) {
  if (!node.IsSequence()) {
    report.add(node, path, "expected a polygon [[x, y], ...], got " + describe(node));
    return false;
  }
  if (!listWithin(report, node, path, limits::kVertices, "vertices")) return false;
  Polygon polygon;
  bool ok = true;
  for (std::size_t i = 0; i < node.size(); ++i) {
    Vec2 vertex;
    if (readVec2(report, node[i], indexed(path, i), vertex))
      polygon.push_back(vertex);
    else
      ok = false;
  }
  if (!ok) return false;
  if (const auto problem = polygonProblem(polygon)) {
    report.add(node, path, "polygon " + *problem);
    return false;
  }
  out = geometry::counterClockwise(std::move(polygon));
  return true;
}

bool readCovariance(Report& report, const YAML::Node& node, const std::string& path,
                    Eigen::Matrix2d& out) {
  const char* shape = "a 2x2 matrix [[a, b], [c, d]]";
  if (!node.IsSequence() || node.size() != 2) {
    report.add(node, path, std::string("expected ") + shape + ", got " + describe(node) +
                               (node.IsSequence() ? " of " + std::to_string(node.size()) + " rows"
                                                  : std::string{}));
    return false;
  }
  Eigen::Matrix2d matrix;
  bool ok = true;
  for (std::size_t r = 0; r < 2; ++r) {
    std::vector<double> row;
    if (readNumbers(report, node[r], indexed(path, r), 2, "a matrix row [a, b]", row)) {
      matrix(static_cast<Eigen::Index>(r), 0) = row[0];
      matrix(static_cast<Eigen::Index>(r), 1) = row[1];
    } else {
      ok = false;
    }
  }
  if (!ok) return false;
  const double scale = std::max({1.0, std::abs(matrix(0, 0)), std::abs(matrix(1, 1))});
  if (std::abs(matrix(0, 1) - matrix(1, 0)) > 1e-9 * scale) {
    report.add(node, path,
               "covariance is not symmetric: [0][1] = " + number(matrix(0, 1)) +
                   " but [1][0] = " + number(matrix(1, 0)));
    return false;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(matrix);
  if (!(eigen.eigenvalues()(0) > 0.0)) {
    report.add(node, path,
               "covariance is not positive definite (eigenvalues " +
                   number(eigen.eigenvalues()(0)) + ", " + number(eigen.eigenvalues()(1)) + ")");
    return false;
  }
  out = matrix;
  return true;
}

bool isLowercaseIdentifier(const std::string& name) {
  if (name.empty() || name[0] < 'a' || name[0] > 'z') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

// ----- what the parse keeps for the consistency checks -----

struct Shape {  // an obstacle of any kind, as far as collisions go
  std::string kind;  // "known obstacle", "unknown obstacle", "recognizable obstacle"
  std::string name;
  bool is_disk{false};
  Disk disk;
  Polygon polygon;
  Where where;  // the shape's node
};

struct ObjectEntry {
  ObjectPrior prior;
  bool id_ok{false};
  bool radius_ok{false};
  bool mean_ok{false};
  Where id_where;
  Where mean_where;
};

struct TruthObjectEntry {
  int id{0};
  Vec2 position{0.0, 0.0};
  bool id_ok{false};
  bool position_ok{false};
  Where id_where;
  Where position_where;
};

struct NameEntry {
  std::string name;
  Where where;
};

struct Parse {
  ScenarioWithTruth scenario;
  bool boundary_ok{false};
  bool robot_radius_ok{false};
  bool start_ok{false};
  Where start_where;
  std::vector<ObjectEntry> objects;
  std::vector<TruthObjectEntry> truth_objects;
  bool truth_objects_given{false};
  Where truth_objects_where;
  std::vector<Shape> obstacles;         // every valid obstacle, for collision checks
  std::vector<NameEntry> obstacle_names;  // every named obstacle, for duplicate checks
  std::vector<NameEntry> region_names;
  std::vector<std::pair<Region, Where>> regions;  // valid regions, for the workspace check
};

// Counts documents without building them. yaml-cpp 0.7's LoadAll() never ends on some malformed
// streams (it yields empty documents forever; found by fuzzing), so stop at the second.
class DocumentCounter : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

std::optional<YAML::Mark> secondDocument(const std::string& text) {
  std::istringstream stream(text);
  YAML::Parser parser(stream);
  DocumentCounter counter;
  for (int documents = 0; documents < 2; ++documents)
    if (!parser.HandleNextDocument(counter)) return std::nullopt;
  if (counter.starts.size() < 2) return YAML::Mark::null_mark();
  return counter.starts[1];
}

class Loader {
 public:
  explicit Loader(const std::string& file) : report_(file), file_(file) {}

  std::vector<Diagnostic> run(const std::string& text, ScenarioWithTruth* out) {
    if (text.size() > limits::kFileBytes) {
      // Not parsed at all: a file this size is not a scenario someone wrote.
      report_.add(Where{1, 1, ""}, "the file is " + std::to_string(text.size()) +
                                       " bytes; the limit is " + std::to_string(limits::kFileBytes) +
                                       " bytes (see \"Limits\" in deploy/scenarios/README.md)");
      return report_.take();
    }
    YAML::Node root;
    std::optional<YAML::Mark> second_document;
    try {
      root = YAML::Load(text);
      second_document = secondDocument(text);
    } catch (const YAML::Exception& error) {
      Where where;
      if (!error.mark.is_null()) {
        where.line = error.mark.line + 1;
        where.column = error.mark.column + 1;
      }
      report_.add(where, "YAML syntax error: " + error.msg);
      return report_.take();
    }
    if (!root.IsDefined() || root.IsNull()) {
      report_.add(Where{}, "the file is empty; expected a scenario mapping");
      return report_.take();
    }
    if (second_document) {
      report_.add(Where{second_document->line + 1, second_document->column + 1, ""},
                  "the file holds more than one YAML document; a scenario is exactly one");
    }
    parseTop(root);
    checkConsistency();
    if (report_.empty()) convexifyBoundary();
    if (out && report_.empty()) *out = std::move(parse_.scenario);
    return report_.take();
  }

 private:
  Knowledge& knowledge() { return parse_.scenario.knowledge; }
  Truth& truth() { return parse_.scenario.truth; }

  // The reactive controller's workspace is convex (reactive.md §2: walls that bend it are
  // familiar polygons). A non-convex boundary becomes its convex hull, and each pocket of the
  // hull outside it a known polygon named boundary_notch_<k> touching the boundary: the same
  // free space for every process, in the form they all take. Done after the checks, so their
  // messages speak of the boundary as written.
  void convexifyBoundary() {
    Workspace& w = knowledge().workspace;
    w.outline = w.boundary;
    const auto pockets = geometry::hullPockets(w.boundary);
    if (pockets.empty()) return;
    w.boundary = geometry::convexHull(std::vector<Vec2>(w.boundary.begin(), w.boundary.end()));
    int k = 0;
    for (const auto& pocket : pockets) {
      std::string name;
      do {
        name = "boundary_notch_" + std::to_string(++k);
      } while (std::any_of(w.known.begin(), w.known.end(), [&](const NamedPolygon& p) { return p.name == name; }));
      w.known.push_back({name, pocket, true});
    }
  }

  void parseTop(const YAML::Node& root) {
    MapView top(report_, root, "",
                {"name", "description", "robot", "sensor", "workspace", "regions", "objects",
                 "task", "thresholds", "planner", "controller", "executor", "sim", "truth"});
    if (!top.ok()) return;

    knowledge().name = std::filesystem::path(file_).stem().string();
    if (const auto* n = top.get("name")) readString(report_, *n, "name", knowledge().name, false);
    if (const auto* n = top.get("description"))
      readString(report_, *n, "description", knowledge().description, true);

    if (const auto* n = top.require("robot")) parseRobot(*n);
    if (const auto* n = top.get("sensor")) parseSensor(*n);
    if (const auto* n = top.require("workspace")) parseWorkspace(*n);
    if (const auto* n = top.get("regions")) parseRegions(*n);
    if (const auto* n = top.require("objects")) parseObjects(*n);
    if (const auto* n = top.require("task")) readString(report_, *n, "task", knowledge().task, false);
    if (const auto* n = top.get("thresholds")) parseThresholds(*n);
    if (const auto* n = top.get("planner")) parsePlanner(*n);
    if (const auto* n = top.get("controller")) parseController(*n);
    if (const auto* n = top.get("executor")) parseExecutor(*n);
    if (const auto* n = top.get("sim")) parseSim(*n);
    if (const auto* n = top.require("truth")) parseTruth(*n);
  }

  // Optional real-valued key: absent keeps the struct default.
  bool real(const MapView& map, const char* key, double& out, Range range) {
    if (const auto* n = map.get(key)) return readReal(report_, *n, map.path(key), out, range);
    return true;
  }

  void parseRobot(const YAML::Node& node) {
    MapView map(report_, node, "robot", {"radius", "v_max", "omega_max", "initial_pose"});
    if (!map.ok()) return;
    RobotSpec& robot = knowledge().robot;
    if (const auto* n = map.require("radius"))
      parse_.robot_radius_ok = readReal(report_, *n, map.path("radius"), robot.radius,
                                        Range::Positive);
    real(map, "v_max", robot.v_max, Range::Positive);
    real(map, "omega_max", robot.omega_max, Range::Positive);
    if (const auto* n = map.require("initial_pose")) {
      std::vector<double> pose;
      parse_.start_where = whereOf(*n, map.path("initial_pose"));
      if (readNumbers(report_, *n, map.path("initial_pose"), 3, "a pose [x, y, psi]", pose)) {
        robot.initial_pose.position = Vec2(pose[0], pose[1]);
        robot.initial_pose.psi = pose[2];
        parse_.start_ok = true;
      }
    }
  }

  void parseSensor(const YAML::Node& node) {
    MapView map(report_, node, "sensor",
                {"range", "fov", "rays", "noise_fraction", "noise_floor", "scan_noise_std",
                 "per_axis_noise"});
    if (!map.ok()) return;
    SensorSpec& sensor = knowledge().sensor;
    real(map, "range", sensor.range, Range::Positive);
    if (const auto* n = map.get("fov")) {
      double fov = 0.0;
      if (readReal(report_, *n, map.path("fov"), fov, Range::Positive)) {
        if (fov > 2.0 * kPi + 1e-9)
          report_.add(*n, map.path("fov"),
                      "must not exceed 2 pi (a full turn), got " + number(fov));
        else
          sensor.fov = fov;
      }
    }
    if (const auto* n = map.get("rays")) {
      int rays = sensor.rays;
      if (readInt(report_, *n, map.path("rays"), rays, 1) &&
          atMost(report_, *n, map.path("rays"), rays, limits::kRays))
        sensor.rays = rays;
    }
    real(map, "noise_fraction", sensor.noise_fraction, Range::NonNegative);
    real(map, "noise_floor", sensor.noise_floor, Range::Positive);
    real(map, "scan_noise_std", sensor.scan_noise_std, Range::NonNegative);
    if (const auto* n = map.get("per_axis_noise"))
      readBool(report_, *n, map.path("per_axis_noise"), sensor.per_axis_noise);
  }

  // {name, <polygon_key>} entries of workspace.known, regions and truth.recognizable.
  template <class OnEntry>
  void parseNamedPolygons(const YAML::Node& node, const std::string& path,
                          const std::string& polygon_key, OnEntry&& on_entry) {
    if (!node.IsSequence()) {
      report_.add(node, path,
                  "expected a list of {name, " + polygon_key + "} entries, got " + describe(node));
      return;
    }
    if (!listWithin(report_, node, path, limits::kPolygons, "entries")) return;
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string entry_path = indexed(path, i);
      MapView map(report_, node[i], entry_path, {"name", polygon_key});
      if (!map.ok()) continue;
      std::string name;
      bool name_ok = false;
      Where name_where;
      if (const auto* n = map.require("name")) {
        name_where = whereOf(*n, map.path("name"));
        name_ok = readString(report_, *n, map.path("name"), name, false);
      }
      Polygon polygon;
      bool polygon_ok = false;
      Where polygon_where;
      if (const auto* n = map.require(polygon_key)) {
        polygon_where = whereOf(*n, map.path(polygon_key));
        polygon_ok = readPolygon(report_, *n, map.path(polygon_key), polygon);
      }
      on_entry(name, name_ok, name_where, polygon, polygon_ok, polygon_where);
    }
  }

  void parseWorkspace(const YAML::Node& node) {
    MapView map(report_, node, "workspace", {"boundary", "known"});
    if (!map.ok()) return;
    if (const auto* n = map.require("boundary"))
      parse_.boundary_ok =
          readPolygon(report_, *n, map.path("boundary"), knowledge().workspace.boundary);
    if (const auto* n = map.get("known")) {
      parseNamedPolygons(*n, map.path("known"), "vertices",
                         [&](const std::string& name, bool name_ok, const Where& name_where,
                             const Polygon& polygon, bool polygon_ok, const Where& where) {
                           if (name_ok) parse_.obstacle_names.push_back({name, name_where});
                           if (name_ok && polygon_ok) {
                             knowledge().workspace.known.push_back({name, polygon});
                             parse_.obstacles.push_back(
                                 {"known obstacle", name, false, {}, polygon, where});
                           }
                         });
    }
  }

  void parseRegions(const YAML::Node& node) {
    parseNamedPolygons(
        node, "regions", "polygon",
        [&](const std::string& name, bool name_ok, const Where& name_where,
            const Polygon& polygon, bool polygon_ok, const Where& polygon_where) {
          if (name_ok) {
            if (!isLowercaseIdentifier(name)) {
              report_.add(name_where,
                          "region name " + quoted(name) +
                              " is not a lowercase identifier ([a-z][a-z0-9_]*); it appears in "
                              "task predicates such as release_1_" + name);
              name_ok = false;
            } else {
              parse_.region_names.push_back({name, name_where});
            }
          }
          if (name_ok && polygon_ok) {
            Region region{name, polygon};
            knowledge().regions.push_back(region);
            parse_.regions.emplace_back(region, polygon_where);
          }
        });
  }

  void parseObjects(const YAML::Node& node) {
    if (!node.IsSequence() || node.size() == 0) {
      report_.add(node, "objects",
                  node.IsSequence() ? "must list at least one object"
                                    : "expected a list of {id, radius, prior} entries, got " +
                                          describe(node));
      return;
    }
    if (!listWithin(report_, node, "objects", limits::kObjects, "objects")) return;
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string path = indexed("objects", i);
      MapView map(report_, node[i], path, {"id", "radius", "prior"});
      if (!map.ok()) continue;
      ObjectEntry entry;
      if (const auto* n = map.require("id")) {
        entry.id_where = whereOf(*n, map.path("id"));
        entry.id_ok = readInt(report_, *n, map.path("id"), entry.prior.id,
                              std::numeric_limits<int>::min());
      }
      if (const auto* n = map.require("radius"))
        entry.radius_ok =
            readReal(report_, *n, map.path("radius"), entry.prior.radius, Range::Positive);
      if (const auto* n = map.require("prior")) {
        MapView prior(report_, *n, map.path("prior"), {"mean", "covariance"});
        if (prior.ok()) {
          if (const auto* m = prior.require("mean")) {
            entry.mean_where = whereOf(*m, prior.path("mean"));
            entry.mean_ok = readVec2(report_, *m, prior.path("mean"), entry.prior.mean);
          }
          if (const auto* c = prior.require("covariance"))
            readCovariance(report_, *c, prior.path("covariance"), entry.prior.covariance);
        }
      }
      parse_.objects.push_back(entry);
    }
  }

  void parseThresholds(const YAML::Node& node) {
    MapView map(report_, node, "thresholds", {"eps", "eps_sigma", "eps_mu"});
    if (!map.ok()) return;
    Thresholds& t = knowledge().thresholds;
    real(map, "eps", t.eps, Range::Positive);
    real(map, "eps_sigma", t.eps_sigma, Range::Positive);
    real(map, "eps_mu", t.eps_mu, Range::Positive);
  }

  void parsePlanner(const YAML::Node& node) {
    MapView map(report_, node, "planner",
                {"step", "min_step", "feasible_mean_sigmas", "p_v", "p_u", "group_cap", "allow_stay", "check_segments",
                 "time_budget", "max_iterations", "first_solution", "seed"});
    if (!map.ok()) return;
    PlannerParams& p = knowledge().planner;
    real(map, "step", p.step, Range::Positive);
    real(map, "min_step", p.min_step, Range::Positive);
    real(map, "feasible_mean_sigmas", p.feasible_mean_sigmas, Range::Positive);
    real(map, "p_v", p.p_v, Range::OpenUnit);
    real(map, "p_u", p.p_u, Range::OpenUnit);
    if (const auto* n = map.get("group_cap")) {
      int cap = p.group_cap;
      if (readInt(report_, *n, map.path("group_cap"), cap, 0) &&
          atMost(report_, *n, map.path("group_cap"), cap, limits::kGroupCap))
        p.group_cap = cap;
    }
    if (const auto* n = map.get("allow_stay"))
      readBool(report_, *n, map.path("allow_stay"), p.allow_stay);
    if (const auto* n = map.get("check_segments"))
      readBool(report_, *n, map.path("check_segments"), p.check_segments);
    real(map, "time_budget", p.time_budget, Range::Positive);
    if (const auto* n = map.get("max_iterations")) {
      int iterations = p.max_iterations;
      if (readInt(report_, *n, map.path("max_iterations"), iterations, 1) &&
          atMost(report_, *n, map.path("max_iterations"), iterations, limits::kMaxIterations))
        p.max_iterations = iterations;
    }
    if (const auto* n = map.get("first_solution"))
      readBool(report_, *n, map.path("first_solution"), p.first_solution);
    if (const auto* n = map.get("seed")) readSeed(report_, *n, map.path("seed"), p.seed);
  }

  void parseController(const YAML::Node& node) {
    MapView map(report_, node, "controller",
                {"k_v", "k_omega", "epsilon", "varepsilon", "mu1", "mu2", "p", "goal_tolerance",
                 "waypoint_tolerance", "max_fix_episodes", "stall_time"});
    if (!map.ok()) return;
    ControllerParams& c = knowledge().controller;
    real(map, "k_v", c.k_v, Range::Positive);
    real(map, "k_omega", c.k_omega, Range::Positive);
    real(map, "epsilon", c.epsilon, Range::Positive);
    real(map, "varepsilon", c.varepsilon, Range::Positive);
    real(map, "mu1", c.mu1, Range::Positive);
    real(map, "mu2", c.mu2, Range::Positive);
    real(map, "p", c.p, Range::Positive);
    real(map, "goal_tolerance", c.goal_tolerance, Range::Positive);
    real(map, "waypoint_tolerance", c.waypoint_tolerance, Range::Positive);
    if (const auto* n = map.get("max_fix_episodes")) {
      int episodes = c.max_fix_episodes;
      if (readInt(report_, *n, map.path("max_fix_episodes"), episodes, 0) &&
          atMost(report_, *n, map.path("max_fix_episodes"), episodes, limits::kFixEpisodes))
        c.max_fix_episodes = episodes;
    }
    real(map, "stall_time", c.stall_time, Range::Positive);
  }

  // The action executor's tuning: one key per row of executorParameters(), each checked against
  // its kind and lower bound there; then the checks between keys, reported at the section.
  void parseExecutor(const YAML::Node& node) {
    std::vector<std::string> keys;
    for (const auto& q : executorParameters()) keys.emplace_back(q.name);
    MapView map(report_, node, "executor", keys);
    if (!map.ok()) return;
    ExecutorSettings& e = knowledge().executor;
    using K = ExecutorParameter::Kind;
    for (const auto& q : executorParameters()) {
      const auto* n = map.get(q.name);
      if (n == nullptr) continue;
      const std::string path = map.path(q.name);
      switch (q.kind) {
        case K::Real: {
          double v = 0.0;
          if (!readDouble(report_, *n, path, v)) break;
          if (q.min_open ? !(v > q.min) : !(v >= q.min)) {
            report_.add(*n, path, std::string("must be ") + (q.min_open ? "> " : ">= ") + number(q.min) +
                                      (*q.unit ? std::string(" ") + q.unit : std::string()) + ", got " + number(v));
            break;
          }
          e.*(q.real) = v;
          break;
        }
        case K::Integer: readInt(report_, *n, path, e.*(q.integer), static_cast<int>(q.min)); break;
        case K::Boolean: readBool(report_, *n, path, e.*(q.boolean)); break;
        case K::Choice: {
          std::string v;
          if (!readString(report_, *n, path, v, false)) break;
          if (std::find(q.choices.begin(), q.choices.end(), v) == q.choices.end()) {
            report_.add(*n, path, "must be one of {" + listOf(q.choices) + "}, got '" + v + "'");
            break;
          }
          e.*(q.text) = v;
          break;
        }
      }
    }
    for (const auto& problem : crossCheck(e)) {
      const auto colon = problem.find(':');
      const std::string key = problem.substr(0, colon);
      const auto* n = map.get(key.c_str());
      report_.add(n != nullptr ? *n : node, map.path(key.c_str()), problem.substr(colon + 2));
    }
  }

  void parseSim(const YAML::Node& node) {
    MapView map(report_, node, "sim",
                {"dt", "time_limit", "lockstep_timeout", "grasp_tolerance", "grasp_facing",
                 "seed"});
    if (!map.ok()) return;
    SimParams& s = knowledge().sim;
    bool dt_ok = real(map, "dt", s.dt, Range::Positive);
    if (const auto* n = map.get("dt"); n && dt_ok && s.dt < limits::kMinDt) {
      report_.add(*n, map.path("dt"),
                  "is " + number(s.dt) + " s; the smallest step is " + number(limits::kMinDt) +
                      " s (see \"Limits\" in deploy/scenarios/README.md)");
      dt_ok = false;
    }
    const bool limit_ok = real(map, "time_limit", s.time_limit, Range::Positive);
    if (dt_ok && limit_ok && s.time_limit / s.dt > limits::kSteps) {
      const auto* n = map.get("time_limit") ? map.get("time_limit") : map.get("dt");
      report_.add(*n, map.path(map.get("time_limit") ? "time_limit" : "dt"),
                  "time_limit / dt is " + number(s.time_limit / s.dt) + " steps; the limit is " +
                      number(limits::kSteps) + " (see \"Limits\" in deploy/scenarios/README.md)");
    }
    real(map, "lockstep_timeout", s.lockstep_timeout, Range::Positive);
    real(map, "grasp_tolerance", s.grasp_tolerance, Range::Positive);
    if (const auto* n = map.get("grasp_facing")) {
      double facing = 0.0;
      if (readReal(report_, *n, map.path("grasp_facing"), facing, Range::Positive)) {
        if (facing > kPi + 1e-9)
          report_.add(*n, map.path("grasp_facing"),
                      "is a bearing and must not exceed pi, got " + number(facing));
        else
          s.grasp_facing = facing;
      }
    }
    if (const auto* n = map.get("seed")) readSeed(report_, *n, map.path("seed"), s.seed);
  }

  void parseTruth(const YAML::Node& node) {
    MapView map(report_, node, "truth", {"objects", "unknown_obstacles", "recognizable"});
    if (!map.ok()) return;
    if (const auto* n = map.require("objects")) parseTruthObjects(*n);
    if (const auto* n = map.get("unknown_obstacles")) parseUnknownObstacles(*n);
    if (const auto* n = map.get("recognizable")) {
      parseNamedPolygons(*n, map.path("recognizable"), "vertices",
                         [&](const std::string& name, bool name_ok, const Where& name_where,
                             const Polygon& polygon, bool polygon_ok, const Where& where) {
                           if (name_ok) parse_.obstacle_names.push_back({name, name_where});
                           if (name_ok && polygon_ok) {
                             truth().recognizable.push_back({name, polygon});
                             parse_.obstacles.push_back(
                                 {"recognizable obstacle", name, false, {}, polygon, where});
                           }
                         });
    }
  }

  void parseTruthObjects(const YAML::Node& node) {
    parse_.truth_objects_where = whereOf(node, "truth.objects");
    if (!node.IsSequence()) {
      report_.add(node, "truth.objects",
                  "expected a list of {id, position} entries, got " + describe(node));
      return;
    }
    if (!listWithin(report_, node, "truth.objects", limits::kObjects, "entries")) return;
    parse_.truth_objects_given = true;
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string path = indexed("truth.objects", i);
      MapView map(report_, node[i], path, {"id", "position"});
      if (!map.ok()) continue;
      TruthObjectEntry entry;
      if (const auto* n = map.require("id")) {
        entry.id_where = whereOf(*n, map.path("id"));
        entry.id_ok =
            readInt(report_, *n, map.path("id"), entry.id, std::numeric_limits<int>::min());
      }
      if (const auto* n = map.require("position")) {
        entry.position_where = whereOf(*n, map.path("position"));
        entry.position_ok = readVec2(report_, *n, map.path("position"), entry.position);
      }
      parse_.truth_objects.push_back(entry);
    }
  }

  void parseUnknownObstacles(const YAML::Node& node) {
    const std::string path = "truth.unknown_obstacles";
    if (!node.IsSequence()) {
      report_.add(node, path,
                  "expected a list of {name, polygon} or {name, disk} entries, got " +
                      describe(node));
      return;
    }
    if (!listWithin(report_, node, path, limits::kPolygons, "entries")) return;
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string entry_path = indexed(path, i);
      MapView map(report_, node[i], entry_path, {"name", "polygon", "disk"});
      if (!map.ok()) continue;
      UnknownObstacle obstacle;
      bool ok = false;
      if (const auto* n = map.require("name")) {
        const Where name_where = whereOf(*n, map.path("name"));
        ok = readString(report_, *n, map.path("name"), obstacle.name, false);
        if (ok) parse_.obstacle_names.push_back({obstacle.name, name_where});
      }
      const auto* polygon = map.get("polygon");
      const auto* disk = map.get("disk");
      if (polygon && disk) {
        report_.add(*disk, map.path("disk"),
                    "an unknown obstacle is either a polygon or a disk, not both");
        continue;
      }
      if (!polygon && !disk) {
        report_.add(node[i], entry_path,
                    "missing its shape: give either 'polygon' or 'disk'");
        continue;
      }
      if (polygon) {
        const std::string polygon_path = map.path("polygon");
        if (!readPolygon(report_, *polygon, polygon_path, obstacle.polygon)) continue;
        // The paper's unknown obstacles are strongly convex (its Section II); a polygon with a
        // reflex or collinear vertex breaks the convexity the reactive controller relies on.
        if (!geometry::isStrictlyConvex(obstacle.polygon)) {
          report_.add(*polygon, polygon_path,
                      "unknown obstacles must be convex, but this polygon is not strictly convex "
                      "(it has a reflex or collinear vertex)");
          continue;
        }
      } else {
        obstacle.is_disk = true;
        MapView disk_map(report_, *disk, map.path("disk"), {"center", "radius"});
        if (!disk_map.ok()) continue;
        bool disk_ok = true;
        if (const auto* c = disk_map.require("center"))
          disk_ok = readVec2(report_, *c, disk_map.path("center"), obstacle.disk.center) && disk_ok;
        else
          disk_ok = false;
        if (const auto* r = disk_map.require("radius"))
          disk_ok = readReal(report_, *r, disk_map.path("radius"), obstacle.disk.radius,
                             Range::Positive) &&
                    disk_ok;
        else
          disk_ok = false;
        if (!disk_ok) continue;
      }
      if (!ok) continue;
      truth().unknown_obstacles.push_back(obstacle);
      parse_.obstacles.push_back(
          {"unknown obstacle", obstacle.name, obstacle.is_disk, obstacle.disk, obstacle.polygon,
           whereOf(polygon ? *polygon : *disk, map.path(polygon ? "polygon" : "disk"))});
    }
  }

  // ----- consistency across sections -----

  void checkDuplicates(const std::vector<NameEntry>& names, const std::string& what) {
    std::map<std::string, const NameEntry*> first;
    for (const auto& entry : names) {
      const auto [it, inserted] = first.emplace(entry.name, &entry);
      if (!inserted)
        report_.add(entry.where, "duplicate " + what + " " + quoted(entry.name) +
                                     " (first given at " + it->second->where.path + ", line " +
                                     std::to_string(it->second->where.line) + ")");
    }
  }

  static bool diskHitsPolygon(const Vec2& center, double radius, const Polygon& polygon) {
    return geometry::contains(polygon, center) ||
           geometry::distanceToBoundary(polygon, center) < radius - kContactTolerance;
  }

  static bool diskHitsShape(const Vec2& center, double radius, const Shape& shape) {
    if (shape.is_disk)
      return (center - shape.disk.center).norm() < radius + shape.disk.radius - kContactTolerance;
    return diskHitsPolygon(center, radius, shape.polygon);
  }

  // A disk must lie inside the boundary; the reason why not, or nothing.
  std::optional<std::string> outsideWorkspace(const Vec2& center, double radius) {
    const Polygon& boundary = knowledge().workspace.boundary;
    if (!geometry::contains(boundary, center))
      return geometry::toString(center) + " is outside the workspace boundary";
    const double clearance = geometry::distanceToBoundary(boundary, center);
    if (clearance < radius - kContactTolerance)
      return "the disk of radius " + number(radius) + " at " + geometry::toString(center) +
             " crosses the workspace boundary (clearance " + number(clearance) + " m)";
    return std::nullopt;
  }

  bool entirelyOutsideWorkspace(const Shape& shape) {
    const Polygon& boundary = knowledge().workspace.boundary;
    if (shape.is_disk)
      return !geometry::contains(boundary, shape.disk.center) &&
             geometry::distanceToBoundary(boundary, shape.disk.center) >= shape.disk.radius;
    // Outside when no vertex is inside, no boundary vertex is inside it, and no edges cross.
    for (const auto& v : shape.polygon)
      if (geometry::contains(boundary, v)) return false;
    for (const auto& v : boundary)
      if (geometry::contains(shape.polygon, v)) return false;
    const std::size_t n = shape.polygon.size();
    const std::size_t m = boundary.size();
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < m; ++j)
        if (geometry::segmentsIntersect(shape.polygon[i], shape.polygon[(i + 1) % n], boundary[j],
                                        boundary[(j + 1) % m]))
          return false;
    return true;
  }

  // The release target of a region is its centroid (reactive.md, section 4): it must lie in the
  // region, or a release there would not be "in" it, and not inside a known obstacle, or no
  // release could ever reach it. Unknown obstacles may cover it (that tests the fallbacks).
  void checkReleaseTargets() {
    for (const auto& [region, where] : parse_.regions) {
      const Vec2 target = region.centroid();
      if (!geometry::contains(region.polygon, target)) {
        report_.add(where, "the centroid " + geometry::toString(target) + " of region " +
                               quoted(region.name) +
                               " (its release target) lies outside the region; use a region "
                               "that contains its centroid");
        continue;
      }
      for (const auto& shape : parse_.obstacles) {
        if (shape.kind == "known obstacle" && geometry::contains(shape.polygon, target))
          report_.add(where, "the centroid " + geometry::toString(target) + " of region " +
                                 quoted(region.name) + " (its release target) lies inside " +
                                 shape.kind + " " + quoted(shape.name));
      }
    }
  }

  void checkConsistency() {
    checkDuplicates(parse_.region_names, "region name");
    checkDuplicates(parse_.obstacle_names, "obstacle name");
    const std::map<int, std::size_t> object_index = checkObjectIds();
    checkTruthObjects(object_index);

    if (parse_.boundary_ok) {
      for (const auto& entry : parse_.objects) {
        if (entry.mean_ok && !geometry::contains(knowledge().workspace.boundary, entry.prior.mean))
          report_.add(entry.mean_where, "prior mean " + geometry::toString(entry.prior.mean) +
                                            " is outside the workspace boundary");
      }
      for (const auto& [region, where] : parse_.regions) {
        for (const auto& vertex : region.polygon) {
          if (!geometry::contains(knowledge().workspace.boundary, vertex)) {
            report_.add(where, "region " + quoted(region.name) + " has vertex " +
                                   geometry::toString(vertex) + " outside the workspace boundary");
            break;
          }
        }
      }
      for (const auto& shape : parse_.obstacles) {
        if (entirelyOutsideWorkspace(shape))
          report_.add(shape.where, shape.kind + " " + quoted(shape.name) +
                                       " lies entirely outside the workspace boundary");
      }
    }
    checkReleaseTargets();
    checkStartPose();
    checkObjectPlacements();

    if (!report_.empty()) return;
    std::sort(knowledge().objects.begin(), knowledge().objects.end(),
              [](const ObjectPrior& a, const ObjectPrior& b) { return a.id < b.id; });
    std::sort(truth().object_positions.begin(), truth().object_positions.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
  }

  // Ids unique and exactly 1..N; returns id -> index into parse_.objects for the valid ones.
  std::map<int, std::size_t> checkObjectIds() {
    std::map<int, std::size_t> index;
    const int count = static_cast<int>(parse_.objects.size());
    for (std::size_t i = 0; i < parse_.objects.size(); ++i) {
      const ObjectEntry& entry = parse_.objects[i];
      if (!entry.id_ok) continue;
      const int id = entry.prior.id;
      if (index.count(id)) {
        const ObjectEntry& first = parse_.objects[index[id]];
        report_.add(entry.id_where, "duplicate object id " + std::to_string(id) +
                                        " (first given at " + first.id_where.path + ", line " +
                                        std::to_string(first.id_where.line) + ")");
        continue;
      }
      if (id < 1 || id > count) {
        report_.add(entry.id_where, "object id " + std::to_string(id) + " is not in 1.." +
                                        std::to_string(count) +
                                        " (the ids of N objects are exactly 1..N)");
        continue;
      }
      index[id] = i;
    }
    for (const auto& [id, i] : index) {
      const ObjectEntry& entry = parse_.objects[i];
      (void)id;
      knowledge().objects.push_back(entry.prior);
    }
    return index;
  }

  void checkTruthObjects(const std::map<int, std::size_t>& object_index) {
    if (!parse_.truth_objects_given) return;
    std::map<int, const TruthObjectEntry*> seen;
    for (const auto& entry : parse_.truth_objects) {
      if (!entry.id_ok) continue;
      if (seen.count(entry.id)) {
        report_.add(entry.id_where, "duplicate true position for object " +
                                        std::to_string(entry.id) + " (first given at " +
                                        seen[entry.id]->id_where.path + ")");
        continue;
      }
      seen[entry.id] = &entry;
      const bool declared = std::any_of(parse_.objects.begin(), parse_.objects.end(),
                                        [&](const ObjectEntry& o) {
                                          return o.id_ok && o.prior.id == entry.id;
                                        });
      if (!declared) {
        report_.add(entry.id_where, "no object with id " + std::to_string(entry.id) +
                                        " in objects; truth.objects must match objects");
        continue;
      }
      if (entry.position_ok) truth().object_positions.emplace_back(entry.id, entry.position);
    }
    for (const auto& [id, i] : object_index) {
      (void)i;
      if (!seen.count(id))
        report_.add(parse_.truth_objects_where,
                    "no true position for object " + std::to_string(id) +
                        "; truth.objects needs one entry per object");
    }
  }

  // The true placement of every object with a valid id, radius and position.
  struct Placed {
    int id;
    double radius;
    Vec2 position;
    Where where;
  };
  std::vector<Placed> placedObjects() {
    std::vector<Placed> placed;
    std::set<int> done;
    for (const auto& entry : parse_.truth_objects) {
      if (!entry.id_ok || !entry.position_ok || done.count(entry.id)) continue;
      // Match by id even when the id itself is out of 1..N (already reported), so a misplaced
      // object is still reported in the same pass.
      const auto found = std::find_if(parse_.objects.begin(), parse_.objects.end(),
                                      [&](const ObjectEntry& o) {
                                        return o.id_ok && o.prior.id == entry.id;
                                      });
      if (found == parse_.objects.end() || !found->radius_ok) continue;
      const ObjectEntry& object = *found;
      done.insert(entry.id);
      placed.push_back({entry.id, object.prior.radius, entry.position, entry.position_where});
    }
    return placed;
  }

  void checkStartPose() {
    if (!parse_.start_ok || !parse_.robot_radius_ok) return;
    const Vec2 start = knowledge().robot.initial_pose.position;
    const double r = knowledge().robot.radius;
    const Where& where = parse_.start_where;
    const std::string robot = "start pose in collision: the robot disk (radius " + number(r) +
                              ") at " + geometry::toString(start);
    if (parse_.boundary_ok) {
      if (const auto problem = outsideWorkspace(start, r))
        report_.add(where, "start pose in collision: " + *problem);
    }
    for (const auto& shape : parse_.obstacles) {
      if (diskHitsShape(start, r, shape))
        report_.add(where, robot + " overlaps " + shape.kind + " " + quoted(shape.name));
    }
    for (const auto& object : placedObjects()) {
      if ((start - object.position).norm() < r + object.radius - kContactTolerance)
        report_.add(where, robot + " overlaps object " + std::to_string(object.id) +
                               " at its true position " + geometry::toString(object.position));
    }
  }

  void checkObjectPlacements() {
    const std::vector<Placed> placed = placedObjects();
    for (std::size_t i = 0; i < placed.size(); ++i) {
      const Placed& object = placed[i];
      const std::string label = "object " + std::to_string(object.id) + " (radius " +
                                number(object.radius) + ") at its true position " +
                                geometry::toString(object.position);
      if (parse_.boundary_ok) {
        if (const auto problem = outsideWorkspace(object.position, object.radius))
          report_.add(object.where, "object " + std::to_string(object.id) + ": " + *problem);
      }
      for (const auto& shape : parse_.obstacles) {
        if (diskHitsShape(object.position, object.radius, shape))
          report_.add(object.where, label + " overlaps " + shape.kind + " " + quoted(shape.name));
      }
      for (std::size_t j = 0; j < i; ++j) {
        const Placed& other = placed[j];
        const double distance = (object.position - other.position).norm();
        if (distance < object.radius + other.radius - kContactTolerance)
          report_.add(object.where, label + " overlaps object " + std::to_string(other.id) +
                                        " (centres " + number(distance) + " m apart, radii sum " +
                                        number(object.radius + other.radius) + " m)");
      }
    }
  }

  Report report_;
  std::string file_;
  Parse parse_;
};

std::string readFile(const std::string& path, std::vector<Diagnostic>& diagnostics) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    diagnostics.push_back(
        {path, 0, 0, "", std::string("cannot open the scenario file: ") + std::strerror(errno)});
    return {};
  }
  // Never more than the limit plus one byte in memory: a pipe or /dev/zero has no size.
  const auto tooLarge = [&](const std::string& size) {
    diagnostics.push_back({path, 1, 1, "",
                           "the file is " + size + " bytes; the limit is " +
                               std::to_string(limits::kFileBytes) +
                               " bytes (see \"Limits\" in deploy/scenarios/README.md)"});
    return std::string{};
  };
  std::error_code error;
  const auto size = std::filesystem::file_size(path, error);
  if (!error && size > limits::kFileBytes) return tooLarge(std::to_string(size));
  std::string text;
  char buffer[65536];
  while (text.size() <= limits::kFileBytes && in.read(buffer, sizeof buffer).gcount() > 0)
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
  if (text.size() > limits::kFileBytes) return tooLarge("more than " + std::to_string(limits::kFileBytes));
  return text;
}

ScenarioWithTruth loadOrThrow(const std::string& text, const std::string& file_name) {
  ScenarioWithTruth scenario;
  std::vector<Diagnostic> diagnostics = Loader(file_name).run(text, &scenario);
  if (!diagnostics.empty()) throw ScenarioError(std::move(diagnostics));
  return scenario;
}

std::string readOrThrow(const std::string& path) {
  std::vector<Diagnostic> diagnostics;
  std::string text = readFile(path, diagnostics);
  if (!diagnostics.empty()) throw ScenarioError(std::move(diagnostics));
  return text;
}

}  // namespace

Knowledge parseKnowledge(const std::string& yaml_text, const std::string& file_name) {
  return loadOrThrow(yaml_text, file_name).knowledge;
}

ScenarioWithTruth parseScenarioWithTruth(const std::string& yaml_text,
                                         const std::string& file_name) {
  return loadOrThrow(yaml_text, file_name);
}

Knowledge loadKnowledge(const std::string& path) {
  return parseKnowledge(readOrThrow(path), path);
}

ScenarioWithTruth loadScenarioWithTruth(const std::string& path) {
  return parseScenarioWithTruth(readOrThrow(path), path);
}

std::vector<Diagnostic> validateText(const std::string& yaml_text, const std::string& file_name) {
  return Loader(file_name).run(yaml_text, nullptr);
}

std::vector<Diagnostic> validateFile(const std::string& path) {
  std::vector<Diagnostic> diagnostics;
  const std::string text = readFile(path, diagnostics);
  if (!diagnostics.empty()) return diagnostics;
  return validateText(text, path);
}

}  // namespace rimp::scenario

// Scenario loader: the shipped files load, defaults apply, and every class of user error is
// reported with its key, its position in the file and why.
#include "rimp/scenario/scenario.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <type_traits>

#include <unistd.h>

namespace rimp::scenario {
namespace {

namespace fs = std::filesystem;

// A valid scenario; each error test breaks one thing in it.
const std::string kBase = R"(name: base
robot:
  radius: 0.25
  initial_pose: [1.0, 1.0, 0.0]
sensor:
  range: 3.0
workspace:
  boundary: [[0, 0], [10, 0], [10, 10], [0, 10]]
  known:
    - name: wall
      vertices: [[4, 0], [4.4, 0], [4.4, 4], [4, 4]]
regions:
  - name: r1
    polygon: [[7.5, 1], [9, 1], [9, 2.5], [7.5, 2.5]]
  - name: r2
    polygon: [[7.5, 7.5], [9, 7.5], [9, 9], [7.5, 9]]
objects:
  - id: 1
    radius: 0.25
    prior:
      mean: [2.0, 7.0]
      covariance: [[0.5, 0.1], [0.1, 0.4]]
  - id: 2
    radius: 0.2
    prior:
      mean: [6.0, 6.0]
      covariance: [[0.3, 0.0], [0.0, 0.3]]
task: F(grasp_1 && F release_1_r1)
truth:
  objects:
    - id: 1
      position: [2.5, 7.5]
    - id: 2
      position: [6.0, 6.5]
  unknown_obstacles:
    - name: rock
      polygon: [[2, 3], [3, 3], [3, 4], [2, 4]]
    - name: pillar
      disk: {center: [5.5, 3.0], radius: 0.4}
  recognizable:
    - name: crate
      vertices: [[7, 5], [8, 5], [8, 5.5], [7.5, 5.5], [7.5, 6], [7, 6]]
)";

// Replaces the only occurrence of `from` (the test fails if there is not exactly one).
std::string replaced(const std::string& text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "not in the base text: " << from;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << "ambiguous: " << from;
  if (at == std::string::npos) return text;
  std::string out = text;
  out.replace(at, from.size(), to);
  return out;
}

struct Position {
  int line{0};
  int column{0};
};

// 1-based line and column of the first occurrence of `needle` at or after `after`.
Position positionOf(const std::string& text, const std::string& needle,
                    const std::string& after = "") {
  const auto start = after.empty() ? 0 : text.find(after);
  const auto at = text.find(needle, start == std::string::npos ? 0 : start);
  EXPECT_NE(at, std::string::npos) << needle;
  Position p{1, 1};
  for (std::size_t i = 0; i < at && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++p.line;
      p.column = 1;
    } else {
      ++p.column;
    }
  }
  return p;
}

std::string dump(const std::vector<Diagnostic>& diagnostics) {
  std::string text;
  for (const auto& d : diagnostics) text += d.format() + "\n";
  return text;
}

// The diagnostic for `key` whose reason contains `phrase`; fails the test when there is none.
Diagnostic expectDiagnostic(const std::vector<Diagnostic>& diagnostics, const std::string& key,
                            const std::string& phrase) {
  for (const auto& d : diagnostics)
    if (d.key == key && d.reason.find(phrase) != std::string::npos) return d;
  ADD_FAILURE() << "no diagnostic for key '" << key << "' containing '" << phrase << "' in:\n"
                << dump(diagnostics);
  return {};
}

void expectAt(const Diagnostic& d, const Position& p) {
  EXPECT_EQ(d.line, p.line) << d.format();
  EXPECT_EQ(d.column, p.column) << d.format();
}

std::vector<Diagnostic> check(const std::string& text) { return validateText(text, "t.yaml"); }

// ----- shipped scenarios -----

std::vector<fs::path> shippedScenarios() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(fs::path(RIMP_SOURCE_DIR) / "deploy/scenarios"))
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

ScenarioWithTruth shipped(const std::string& stem) {
  return loadScenarioWithTruth(
      (fs::path(RIMP_SOURCE_DIR) / "deploy/scenarios" / (stem + ".yaml")).string());
}

Vec2 truePosition(const Truth& truth, int id) {
  for (const auto& [object_id, position] : truth.object_positions)
    if (object_id == id) return position;
  ADD_FAILURE() << "no true position for object " << id;
  return Vec2::Zero();
}

TEST(ShippedScenarios, EveryFileLoadsWithoutDiagnostics) {
  const auto files = shippedScenarios();
  std::set<std::string> stems;
  for (const auto& file : files) {
    stems.insert(file.stem().string());
    const auto diagnostics = validateFile(file.string());
    EXPECT_TRUE(diagnostics.empty()) << dump(diagnostics);
    const ScenarioWithTruth s = loadScenarioWithTruth(file.string());
    EXPECT_EQ(s.knowledge.name, file.stem().string());
    EXPECT_FALSE(s.knowledge.description.empty()) << file;
    // The paper's parameters (Section VI).
    EXPECT_DOUBLE_EQ(s.knowledge.sensor.noise_fraction, 0.05) << file;
    EXPECT_DOUBLE_EQ(s.knowledge.thresholds.eps, 1e-3) << file;
    EXPECT_DOUBLE_EQ(s.knowledge.thresholds.eps_sigma, 1e-3) << file;
    EXPECT_DOUBLE_EQ(s.knowledge.thresholds.eps_mu, 0.3) << file;
    EXPECT_DOUBLE_EQ(s.knowledge.robot.radius, 0.25) << file;
    EXPECT_EQ(s.truth.object_positions.size(), s.knowledge.objects.size()) << file;
    EXPECT_GT(geometry::signedArea(s.knowledge.workspace.boundary), 0.0) << file;
    for (const auto& region : s.knowledge.regions)
      EXPECT_GT(geometry::signedArea(region.polygon), 0.0) << file;
  }
  for (const char* stem : {"single_object", "rotation", "replan_hidden", "replan_mean",
                           "replan_waypoint", "failure_small_range", "failure_large_range"})
    EXPECT_TRUE(stems.count(stem)) << "missing deploy/scenarios/" << stem << ".yaml";
}

TEST(ShippedScenarios, RotationStartsEachObjectOnTheReleaseTargetOfAnother) {
  const ScenarioWithTruth s = shipped("rotation");
  ASSERT_EQ(s.knowledge.objects.size(), 3u);
  // Object i starts in r_i; the release target of r_i (its centroid) is occupied by object i,
  // so releasing i-1 there needs Fix mode first.
  for (int id = 1; id <= 3; ++id) {
    const Region* region = s.knowledge.region("r" + std::to_string(id));
    ASSERT_NE(region, nullptr);
    const Vec2 p = truePosition(s.truth, id);
    EXPECT_TRUE(geometry::contains(region->polygon, p)) << "object " << id;
    EXPECT_LT((p - region->centroid()).norm(),
              s.knowledge.object(id)->radius + s.knowledge.robot.radius)
        << "object " << id << " does not block the centroid of r" << id;
  }
}

TEST(ShippedScenarios, ReplanScenariosPlaceThePriorMeanAsTheirConditionNeeds) {
  // (ii) needs the mean beyond eps_mu from the truth; (i) and (iii) keep it inside.
  for (const auto& [stem, far] : std::vector<std::pair<std::string, bool>>{
           {"replan_mean", true}, {"replan_hidden", false}, {"replan_waypoint", false}}) {
    const ScenarioWithTruth s = shipped(stem);
    const double offset = (s.knowledge.object(1)->mean - truePosition(s.truth, 1)).norm();
    EXPECT_EQ(offset > s.knowledge.thresholds.eps_mu, far) << stem << ": offset " << offset;
    EXPECT_LT(offset, s.knowledge.sensor.range) << stem;
  }
}

TEST(ShippedScenarios, ReplanHiddenObstacleBlocksTheLineOfSightFromTheStartSide) {
  const ScenarioWithTruth s = shipped("replan_hidden");
  ASSERT_EQ(s.truth.unknown_obstacles.size(), 1u);
  const Polygon& slab = s.truth.unknown_obstacles[0].polygon;
  const Vec2 object = truePosition(s.truth, 1);
  const Vec2 toward_start = (s.knowledge.robot.initial_pose.position - object).normalized();
  // A viewpoint 2.5 m from the object on the start's side cannot see it.
  EXPECT_EQ(geometry::segmentPolygonDistance(object, object + 2.5 * toward_start, slab), 0.0);
}

TEST(ShippedScenarios, ReplanWaypointObstacleIsUnsensedAtStartAndCoversTheStraightPath) {
  const ScenarioWithTruth s = shipped("replan_waypoint");
  ASSERT_EQ(s.truth.unknown_obstacles.size(), 1u);
  const Polygon& octagon = s.truth.unknown_obstacles[0].polygon;
  const Vec2 start = s.knowledge.robot.initial_pose.position;
  EXPECT_GT(geometry::distanceToBoundary(octagon, start), s.knowledge.sensor.range);
  // The lattice points on the way to the sensing region along y = start.y fall inside it.
  int inside = 0;
  for (double x = start.x(); x < s.knowledge.object(1)->mean.x(); x += s.knowledge.planner.step)
    inside += geometry::contains(octagon, Vec2(x, start.y())) ? 1 : 0;
  EXPECT_GE(inside, 3);
}

TEST(ShippedScenarios, FailureSmallRangeNeverComesWithinRangeOnTheDirectRoute) {
  const ScenarioWithTruth s = shipped("failure_small_range");
  const Vec2 truth = truePosition(s.truth, 1);
  const Vec2 mean = s.knowledge.object(1)->mean;
  const double range = s.knowledge.sensor.range;
  EXPECT_GT(geometry::distanceToSegment(s.knowledge.robot.initial_pose.position, mean, truth),
            range);
  // Nor from anywhere within range of the prior mean (where the viewpoints go).
  EXPECT_GT((truth - mean).norm() - range, range);
}

TEST(ShippedScenarios, FailurePairDiffersOnlyInSensingRange) {
  const ScenarioWithTruth small = shipped("failure_small_range");
  const ScenarioWithTruth large = shipped("failure_large_range");
  EXPECT_LT(small.knowledge.sensor.range, large.knowledge.sensor.range);
  const double offset = (small.knowledge.object(1)->mean - truePosition(small.truth, 1)).norm();
  EXPECT_GT(offset, small.knowledge.sensor.range);
  EXPECT_LT(offset, large.knowledge.sensor.range);
  EXPECT_EQ(small.knowledge.robot.initial_pose.position, large.knowledge.robot.initial_pose.position);
  EXPECT_EQ(small.knowledge.object(1)->mean, large.knowledge.object(1)->mean);
  EXPECT_EQ(small.knowledge.object(1)->covariance, large.knowledge.object(1)->covariance);
  EXPECT_EQ(truePosition(small.truth, 1), truePosition(large.truth, 1));
  EXPECT_EQ(small.knowledge.task, large.knowledge.task);
  EXPECT_EQ(small.knowledge.workspace.known.size(), large.knowledge.workspace.known.size());
  EXPECT_EQ(small.truth.unknown_obstacles.size(), large.truth.unknown_obstacles.size());
}

// ----- what a valid file gives -----

TEST(Loading, OptionalSectionsTakeTheStructDefaults) {
  const ScenarioWithTruth s = parseScenarioWithTruth(kBase, "base.yaml");
  const Knowledge& k = s.knowledge;
  EXPECT_EQ(k.thresholds.eps, Thresholds{}.eps);
  EXPECT_EQ(k.thresholds.eps_mu, Thresholds{}.eps_mu);
  EXPECT_EQ(k.planner.step, PlannerParams{}.step);
  EXPECT_EQ(k.planner.seed, PlannerParams{}.seed);
  EXPECT_EQ(k.controller.p, ControllerParams{}.p);
  EXPECT_EQ(k.controller.max_fix_episodes, ControllerParams{}.max_fix_episodes);
  EXPECT_EQ(k.sim.dt, SimParams{}.dt);
  EXPECT_EQ(k.sensor.fov, SensorSpec{}.fov);
  EXPECT_EQ(k.sensor.rays, SensorSpec{}.rays);
  EXPECT_EQ(k.robot.v_max, RobotSpec{}.v_max);
  EXPECT_EQ(k.sensor.range, 3.0);  // given
  EXPECT_TRUE(k.description.empty());
}

TEST(Loading, GivenValuesOverrideDefaults) {
  const std::string text =
      kBase + "planner: {step: 0.25, p_v: 0.6, seed: 42, allow_stay: true}\n"
              "controller: {k_v: 0.8, max_fix_episodes: 5}\nsim: {dt: 0.1, seed: 7}\n"
              "thresholds: {eps: 2.0e-3, eps_sigma: 1e-4}\n";
  const Knowledge k = parseKnowledge(text, "t.yaml");
  EXPECT_EQ(k.planner.step, 0.25);
  EXPECT_EQ(k.planner.p_v, 0.6);
  EXPECT_EQ(k.planner.seed, 42u);
  EXPECT_TRUE(k.planner.allow_stay);
  EXPECT_EQ(k.controller.k_v, 0.8);
  EXPECT_EQ(k.controller.max_fix_episodes, 5);
  EXPECT_EQ(k.sim.dt, 0.1);
  EXPECT_EQ(k.sim.seed, 7u);
  EXPECT_EQ(k.thresholds.eps, 2.0e-3);
  EXPECT_EQ(k.thresholds.eps_sigma, 1e-4);
  EXPECT_EQ(k.thresholds.eps_mu, Thresholds{}.eps_mu);
}

TEST(Loading, NameDefaultsToTheFileStem) {
  const Knowledge k = parseKnowledge(replaced(kBase, "name: base\n", ""), "dir/my_run.yaml");
  EXPECT_EQ(k.name, "my_run");
}

TEST(Loading, ClockwisePolygonsAreNormalizedToCounterClockwise) {
  const std::string text = replaced(kBase, "[[0, 0], [10, 0], [10, 10], [0, 10]]",
                                    "[[0, 0], [0, 10], [10, 10], [10, 0]]");
  const ScenarioWithTruth s = parseScenarioWithTruth(
      replaced(text, "[[2, 3], [3, 3], [3, 4], [2, 4]]", "[[2, 3], [2, 4], [3, 4], [3, 3]]"),
      "t.yaml");
  EXPECT_GT(geometry::signedArea(s.knowledge.workspace.boundary), 0.0);
  EXPECT_GT(geometry::signedArea(s.truth.unknown_obstacles[0].polygon), 0.0);
}

TEST(Loading, NonConvexBoundaryBecomesItsHullWithTheNotchAsAKnownPolygon) {
  // An L-shaped room: the top-right 4 x 4 corner is not part of it. Every process works with a
  // convex workspace (reactive.md §2), so the hull (the corner cut along x + y = 16) is the
  // workspace and the triangle between the cut and the room a known polygon touching it.
  const std::string text = replaced(kBase, "[[0, 0], [10, 0], [10, 10], [0, 10]]",
                                    "[[0, 0], [10, 0], [10, 6], [6, 6], [6, 10], [0, 10]]");
  const std::string room = replaced(replaced(text, "[[7.5, 7.5], [9, 7.5], [9, 9], [7.5, 9]]",
                                             "[[1, 7.5], [2.5, 7.5], [2.5, 9], [1, 9]]"),
                                    "[6.0, 6.0]", "[5.0, 5.0]");
  const Knowledge k = parseKnowledge(replaced(room, "position: [6.0, 6.5]", "position: [5.0, 5.5]"), "t.yaml");
  EXPECT_TRUE(geometry::isStrictlyConvex(k.workspace.boundary));
  EXPECT_NEAR(geometry::signedArea(k.workspace.boundary), 92.0, 1e-9);
  ASSERT_EQ(k.workspace.known.size(), 2u);
  EXPECT_EQ(k.workspace.known[0].name, "wall");
  EXPECT_EQ(k.workspace.known[1].name, "boundary_notch_1");
  EXPECT_TRUE(k.workspace.known[1].notch);
  EXPECT_FALSE(k.workspace.known[0].notch);
  EXPECT_EQ(k.workspace.outline.size(), 6u);  // the room as written, for pictures
  EXPECT_NEAR(geometry::signedArea(k.workspace.outline), 84.0, 1e-9);
  EXPECT_NEAR(geometry::signedArea(k.workspace.known[1].vertices), 8.0, 1e-9);
  EXPECT_TRUE(geometry::contains(k.workspace.known[1].vertices, Vec2(7, 7)));
  EXPECT_FALSE(geometry::contains(k.workspace.known[1].vertices, Vec2(5, 5)));
  // An object in the corner is outside the room as written, and the message says so.
  const std::string in_corner = replaced(room, "position: [6.0, 6.5]", "position: [7.0, 7.0]");
  expectDiagnostic(check(in_corner), "truth.objects[1].position", "outside the workspace boundary");
}

TEST(Loading, ObjectsAreSortedByIdAndLookupsFindThem) {
  // Swap the ids of the two objects and of their truths.
  std::string text = replaced(kBase, "  - id: 1\n    radius: 0.25", "  - id: 2\n    radius: 0.25");
  text = replaced(text, "  - id: 2\n    radius: 0.2\n", "  - id: 1\n    radius: 0.2\n");
  text = replaced(text, "- id: 1\n      position: [2.5, 7.5]", "- id: 2\n      position: [2.5, 7.5]");
  text = replaced(text, "- id: 2\n      position: [6.0, 6.5]", "- id: 1\n      position: [6.0, 6.5]");
  const ScenarioWithTruth s = parseScenarioWithTruth(text, "t.yaml");
  ASSERT_EQ(s.knowledge.objects.size(), 2u);
  EXPECT_EQ(s.knowledge.objects[0].id, 1);
  EXPECT_EQ(s.knowledge.objects[0].radius, 0.2);
  ASSERT_NE(s.knowledge.object(2), nullptr);
  EXPECT_EQ(s.knowledge.object(2)->mean, Vec2(2.0, 7.0));
  EXPECT_EQ(s.knowledge.object(3), nullptr);
  ASSERT_NE(s.knowledge.region("r2"), nullptr);
  EXPECT_EQ(s.knowledge.region("r2")->centroid(), Vec2(8.25, 8.25));
  EXPECT_EQ(s.knowledge.region("r3"), nullptr);
  EXPECT_EQ(s.truth.object_positions[0], std::make_pair(1, Vec2(6.0, 6.5)));
  EXPECT_EQ(s.truth.unknown_obstacles[1].disk.radius, 0.4);
  EXPECT_TRUE(s.truth.unknown_obstacles[1].is_disk);
}

// Compile-time: what the robot may know cannot carry the truth.
template <class T, class = void>
struct HasTruthMember : std::false_type {};
template <class T>
struct HasTruthMember<T, std::void_t<decltype(std::declval<T>().truth)>> : std::true_type {};
static_assert(!HasTruthMember<Knowledge>::value, "Knowledge must not hold the truth");
static_assert(HasTruthMember<ScenarioWithTruth>::value, "the detector must see a truth member");

TEST(Loading, LoadKnowledgeRejectsAFileWhoseTruthIsMalformed) {
  const fs::path file = fs::temp_directory_path() / ("rimp_scenario_truth_" +
                                                     std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream out(file);
    out << replaced(kBase, "position: [6.0, 6.5]", "position: [6.0]");
  }
  try {
    loadKnowledge(file.string());
    ADD_FAILURE() << "loadKnowledge accepted a file with a malformed truth section";
  } catch (const ScenarioError& error) {
    const Diagnostic d = expectDiagnostic(error.diagnostics(), "truth.objects[1].position",
                                          "expected a point [x, y]");
    EXPECT_EQ(d.file, file.string());
  }
  fs::remove(file);
}

TEST(Loading, MissingFileIsOneDiagnosticNamingTheFile) {
  const auto diagnostics = validateFile("/nonexistent/rimp.yaml");
  ASSERT_EQ(diagnostics.size(), 1u);
  EXPECT_NE(diagnostics[0].reason.find("cannot open"), std::string::npos);
  EXPECT_THROW(loadKnowledge("/nonexistent/rimp.yaml"), ScenarioError);
}

TEST(Diagnostics, FormatIsFileLineColumnKeyReason) {
  const Diagnostic d{"a.yaml", 3, 7, "robot.radius", "must be positive (> 0), got -1"};
  EXPECT_EQ(d.format(), "a.yaml:3:7: robot.radius: must be positive (> 0), got -1");
}

TEST(Robustness, EveryTruncationOfAValidFileIsReportedNeverThrown) {
  // A file cut anywhere (editor crash, partial copy) must give diagnostics, never an exception
  // or a crash; cuts inside the required sections must give at least one.
  for (std::size_t cut = 0; cut < kBase.size(); ++cut) {
    std::vector<Diagnostic> diagnostics;
    ASSERT_NO_THROW(diagnostics = check(kBase.substr(0, cut))) << "cut at " << cut;
    if (cut < kBase.find("\n  unknown_obstacles:")) {
      EXPECT_FALSE(diagnostics.empty()) << "cut at " << cut << " accepted:\n" << kBase.substr(0, cut);
    }
    for (const auto& d : diagnostics) EXPECT_FALSE(d.reason.empty());
  }
}

TEST(Robustness, MalformedStreamThatNeverEndsInYamlCppIsReported) {
  // Found by fuzz_scenario: yaml-cpp 0.7's LoadAll() yields empty documents forever on this.
  const std::string text =
      "# a\n# b  >-\x11  S-A:[9.0, 7.4], [9.0, 7.8], [8.2-A:[9.0, 7.4], [9.0, 7.8]].8]\n, [7.8, 88.]]\n";
  std::vector<Diagnostic> diagnostics;
  ASSERT_NO_THROW(diagnostics = check(text));
  EXPECT_FALSE(diagnostics.empty());
}

TEST(Robustness, SecondYamlDocumentIsReported) {
  const std::string text = kBase + "---\nname: other\n";
  expectAt(expectDiagnostic(check(text), "", "more than one YAML document"),
           positionOf(text, "---\nname: other"));
}

// ----- one test per class of error -----

TEST(Errors, YamlSyntaxErrorHasItsPosition) {
  const std::string text = replaced(kBase, "  range: 3.0\n", "  range: [3.0\n");
  const auto diagnostics = check(text);
  ASSERT_EQ(diagnostics.size(), 1u) << dump(diagnostics);
  EXPECT_NE(diagnostics[0].reason.find("YAML syntax error"), std::string::npos);
  EXPECT_GT(diagnostics[0].line, positionOf(text, "[3.0").line - 1);
  // A key indented under a scalar: yaml-cpp points at the offending ':'.
  const std::string bad_indent = replaced(kBase, "  range: 3.0\n", "  range: 3.0\n   rays: 5\n");
  const auto indent = check(bad_indent);
  ASSERT_EQ(indent.size(), 1u) << dump(indent);
  EXPECT_NE(indent[0].reason.find("YAML syntax error"), std::string::npos);
  expectAt(indent[0], positionOf(bad_indent, ": 5"));
}

TEST(Errors, UnknownKeySuggestsTheNearestKnownKey) {
  const std::string text = replaced(kBase, "  range: 3.0", "  rnage: 3.0");
  const Diagnostic d = expectDiagnostic(check(text), "sensor.rnage", "did you mean 'range'?");
  expectAt(d, positionOf(text, "rnage"));
  const std::string top = kBase + "planer: {step: 0.5}\n";
  expectDiagnostic(check(top), "planer", "did you mean 'planner'?");
}

TEST(Errors, MissingRequiredKeysAreNamed) {
  struct Case {
    std::string remove, key;
  };
  for (const Case& c : std::vector<Case>{
           {"  radius: 0.25\n  initial_pose", "robot.radius"},
           {"  initial_pose: [1.0, 1.0, 0.0]\n", "robot.initial_pose"},
           {"  boundary: [[0, 0], [10, 0], [10, 10], [0, 10]]\n", "workspace.boundary"},
           {"task: F(grasp_1 && F release_1_r1)\n", "task"},
           {"      position: [6.0, 6.5]\n", "truth.objects[1].position"},
           {"      mean: [6.0, 6.0]\n", "objects[1].prior.mean"}}) {
    const std::string to = c.key == "robot.radius" ? "  initial_pose" : "";
    const auto diagnostics = check(replaced(kBase, c.remove, to));
    expectDiagnostic(diagnostics, c.key, "missing required key");
  }
  // A missing required key is reported where its parent mapping starts.
  const std::string text = replaced(kBase, "  radius: 0.25\n  initial_pose", "  initial_pose");
  expectAt(expectDiagnostic(check(text), "robot.radius", "missing"),
           positionOf(text, "initial_pose"));
  // Whole required sections.
  const std::string no_truth = kBase.substr(0, kBase.find("truth:"));
  expectDiagnostic(check(no_truth), "truth", "missing required key 'truth'");
  const std::string no_truth_objects =
      replaced(kBase, "  objects:\n    - id: 1\n      position: [2.5, 7.5]\n    - id: 2\n"
                      "      position: [6.0, 6.5]\n", "");
  expectDiagnostic(check(no_truth_objects), "truth.objects", "missing required key");
}

TEST(Errors, WrongTypesSayWhatWasExpectedAndWhatWasFound) {
  {
    const std::string text = replaced(kBase, "  radius: 0.25\n  initial", "  radius: big\n  initial");
    expectAt(expectDiagnostic(check(text), "robot.radius", "expected a number, got \"big\""),
             positionOf(text, "big"));
  }
  {
    const std::string text = replaced(kBase, "  range: 3.0", "  range: \"3.0\"");
    expectDiagnostic(check(text), "sensor.range", "quoted string");
  }
  {
    const std::string text =
        replaced(kBase, "boundary: [[0, 0], [10, 0], [10, 10], [0, 10]]", "boundary: 5");
    expectAt(expectDiagnostic(check(text), "workspace.boundary", "expected a polygon"),
             positionOf(text, "5", "boundary:"));
  }
  {
    const std::string text = replaced(kBase, "initial_pose: [1.0, 1.0, 0.0]", "initial_pose: [1.0, 1.0]");
    expectDiagnostic(check(text), "robot.initial_pose", "expected a pose [x, y, psi]");
  }
  {
    const std::string text = replaced(kBase, "  range: 3.0", "  range: 3.0\n  rays: 10.5");
    expectDiagnostic(check(text), "sensor.rays", "expected an integer");
  }
  {
    const std::string text = replaced(kBase, "  range: 3.0", "  range: 3.0\n  per_axis_noise: maybe");
    expectDiagnostic(check(text), "sensor.per_axis_noise", "expected true or false");
  }
  {
    const std::string text = replaced(kBase, "sensor:\n  range: 3.0", "sensor: [3.0]");
    expectDiagnostic(check(text), "sensor", "expected a mapping");
  }
}

TEST(Errors, NanAndInfinityAreRejected) {
  {
    const std::string text = replaced(kBase, "  range: 3.0", "  range: .nan");
    expectAt(expectDiagnostic(check(text), "sensor.range", "NaN"), positionOf(text, ".nan"));
  }
  {
    const std::string text = replaced(kBase, "mean: [2.0, 7.0]", "mean: [2.0, .inf]");
    expectAt(expectDiagnostic(check(text), "objects[0].prior.mean[1]", "infinite"),
             positionOf(text, ".inf"));
  }
}

TEST(Errors, NonPositiveRadiiRangesAndLimitsAreRejected) {
  {
    const std::string text = replaced(kBase, "  radius: 0.25\n  initial", "  radius: -0.25\n  initial");
    expectAt(expectDiagnostic(check(text), "robot.radius", "must be positive"),
             positionOf(text, "-0.25"));
  }
  expectDiagnostic(check(replaced(kBase, "  range: 3.0", "  range: 0")), "sensor.range",
                   "must be positive");
  expectDiagnostic(check(replaced(kBase, "radius: 0.2\n", "radius: 0\n")), "objects[1].radius",
                   "must be positive");
  expectDiagnostic(check(kBase + "controller: {k_v: -0.4}\n"), "controller.k_v", "must be positive");
  expectDiagnostic(check(kBase + "sim: {dt: 0}\n"), "sim.dt", "must be positive");
  expectDiagnostic(check(replaced(kBase, "radius: 0.4}", "radius: -1}")),
                   "truth.unknown_obstacles[1].disk.radius", "must be positive");
  expectDiagnostic(check(replaced(kBase, "  range: 3.0", "  range: 3.0\n  noise_fraction: -0.05")),
                   "sensor.noise_fraction", "must not be negative");
}

TEST(Errors, ProbabilitiesOutsideTheOpenUnitIntervalAreRejected) {
  const std::string text = kBase + "planner: {p_v: 1.0, p_u: 0}\n";
  const auto diagnostics = check(text);
  expectAt(expectDiagnostic(diagnostics, "planner.p_v", "(0, 1)"), positionOf(text, "1.0, p_u"));
  expectDiagnostic(diagnostics, "planner.p_u", "(0, 1)");
}

TEST(Errors, FewerThanOneRayIsRejected) {
  const std::string text = replaced(kBase, "  range: 3.0", "  range: 3.0\n  rays: 0");
  expectAt(expectDiagnostic(check(text), "sensor.rays", "at least 1"), positionOf(text, "0", "rays:"));
}

TEST(Errors, CovarianceMustBeSymmetricPositiveDefinite) {
  {
    const std::string text =
        replaced(kBase, "[[0.3, 0.0], [0.0, 0.3]]", "[[0.3, 0.1], [0.0, 0.3]]");
    expectAt(expectDiagnostic(check(text), "objects[1].prior.covariance", "not symmetric"),
             positionOf(text, "[[0.3, 0.1]"));
  }
  {
    const std::string text =
        replaced(kBase, "[[0.3, 0.0], [0.0, 0.3]]", "[[0.3, 0.5], [0.5, 0.3]]");
    expectDiagnostic(check(text), "objects[1].prior.covariance", "not positive definite");
  }
  {
    const std::string text = replaced(kBase, "[[0.3, 0.0], [0.0, 0.3]]", "[[0.3, 0.0]]");
    expectDiagnostic(check(text), "objects[1].prior.covariance", "2x2 matrix");
  }
}

TEST(Errors, UnknownObstacleThatIsNotStrictlyConvexIsRejected) {
  {  // A reflex vertex.
    const std::string text = replaced(kBase, "[[2, 3], [3, 3], [3, 4], [2, 4]]",
                                      "[[2, 3], [3, 3], [2.5, 3.5], [3, 4], [2, 4]]");
    expectAt(expectDiagnostic(check(text), "truth.unknown_obstacles[0].polygon",
                              "not strictly convex"),
             positionOf(text, "[[2, 3]"));
  }
  {  // A collinear vertex: convex but not strictly.
    const std::string text = replaced(kBase, "[[2, 3], [3, 3], [3, 4], [2, 4]]",
                                      "[[2, 3], [2.5, 3], [3, 3], [3, 4], [2, 4]]");
    expectDiagnostic(check(text), "truth.unknown_obstacles[0].polygon", "not strictly convex");
  }
  {  // Both shapes at once.
    const std::string text =
        replaced(kBase, "polygon: [[2, 3], [3, 3], [3, 4], [2, 4]]",
                 "polygon: [[2, 3], [3, 3], [3, 4], [2, 4]]\n      disk: {center: [1, 1], radius: 1}");
    expectDiagnostic(check(text), "truth.unknown_obstacles[0].disk", "not both");
  }
}

TEST(Errors, SelfIntersectingOrDegeneratePolygonsAreRejected) {
  {  // A bow-tie boundary.
    const std::string text = replaced(kBase, "[[0, 0], [10, 0], [10, 10], [0, 10]]",
                                      "[[0, 0], [10, 10], [10, 0], [0, 10]]");
    expectAt(expectDiagnostic(check(text), "workspace.boundary", "self-intersecting"),
             positionOf(text, "[[0, 0]"));
  }
  {  // A known polygon with collinear vertices only.
    const std::string text = replaced(kBase, "[[4, 0], [4.4, 0], [4.4, 4], [4, 4]]",
                                      "[[4, 0], [4, 2], [4, 4]]");
    expectDiagnostic(check(text), "workspace.known[0].vertices", "degenerate");
  }
  {  // A region with two vertices.
    const std::string text =
        replaced(kBase, "[[7.5, 1], [9, 1], [9, 2.5], [7.5, 2.5]]", "[[7.5, 1], [9, 1]]");
    expectDiagnostic(check(text), "regions[0].polygon", "at least 3");
  }
  {  // A recognizable polygon with a repeated vertex.
    const std::string text =
        replaced(kBase, "[[7, 5], [8, 5], [8, 5.5]", "[[7, 5], [8, 5], [8, 5], [8, 5.5]");
    expectDiagnostic(check(text), "truth.recognizable[0].vertices", "coincide");
  }
}

TEST(Errors, StartPoseInCollisionNamesWhatItHits) {
  struct Case {
    std::string pose, phrase;
  };
  for (const Case& c : std::vector<Case>{{"[0.1, 1.0, 0.0]", "crosses the workspace boundary"},
                                         {"[-1.0, 1.0, 0.0]", "outside the workspace"},
                                         {"[4.2, 2.0, 0.0]", "known obstacle \"wall\""},
                                         {"[2.5, 3.5, 0.0]", "unknown obstacle \"rock\""},
                                         {"[5.5, 3.5, 0.0]", "unknown obstacle \"pillar\""},
                                         {"[7.2, 5.8, 0.0]", "recognizable obstacle \"crate\""},
                                         {"[2.7, 7.5, 0.0]", "object 1"}}) {
    const std::string text = replaced(kBase, "[1.0, 1.0, 0.0]", c.pose);
    const auto d = expectDiagnostic(check(text), "robot.initial_pose", c.phrase);
    expectAt(d, positionOf(text, c.pose));
    EXPECT_NE(d.reason.find("start pose in collision"), std::string::npos) << d.reason;
  }
}

TEST(Errors, ObjectsInCollisionOrOutsideTheWorkspaceAreRejected) {
  {
    const std::string text = replaced(kBase, "[2.5, 7.5]", "[2.5, 3.5]");
    expectAt(expectDiagnostic(check(text), "truth.objects[0].position", "unknown obstacle \"rock\""),
             positionOf(text, "[2.5, 3.5]"));
  }
  expectDiagnostic(check(replaced(kBase, "[2.5, 7.5]", "[4.5, 2.0]")), "truth.objects[0].position",
                   "known obstacle \"wall\"");
  expectDiagnostic(check(replaced(kBase, "[2.5, 7.5]", "[7.2, 5.8]")), "truth.objects[0].position",
                   "recognizable obstacle \"crate\"");
  expectDiagnostic(check(replaced(kBase, "[2.5, 7.5]", "[12.0, 5.0]")), "truth.objects[0].position",
                   "outside the workspace");
  expectDiagnostic(check(replaced(kBase, "[2.5, 7.5]", "[9.9, 5.0]")), "truth.objects[0].position",
                   "crosses the workspace boundary");
}

TEST(Errors, OverlappingObjectsAreRejected) {
  const std::string text = replaced(kBase, "[6.0, 6.5]", "[2.8, 7.6]");
  expectAt(expectDiagnostic(check(text), "truth.objects[1].position", "overlaps object 1"),
           positionOf(text, "[2.8, 7.6]"));
}

TEST(Errors, DuplicateNamesAndIdsAreRejected) {
  {
    const std::string text = replaced(kBase, "  - name: r2", "  - name: r1");
    expectAt(expectDiagnostic(check(text), "regions[1].name", "duplicate region name \"r1\""),
             positionOf(text, "r1", "[7.5, 2.5]]"));
  }
  {  // Obstacle names share one namespace across known, unknown and recognizable.
    const std::string text = replaced(kBase, "- name: crate", "- name: wall");
    expectDiagnostic(check(text), "truth.recognizable[0].name", "duplicate obstacle name \"wall\"");
    expectDiagnostic(check(replaced(kBase, "- name: pillar", "- name: rock")),
                     "truth.unknown_obstacles[1].name", "duplicate obstacle name");
  }
  {
    const std::string text = replaced(kBase, "  - id: 2\n    radius", "  - id: 1\n    radius");
    expectDiagnostic(check(text), "objects[1].id", "duplicate object id 1");
  }
  {
    const std::string text = replaced(kBase, "- id: 2\n      position", "- id: 1\n      position");
    expectDiagnostic(check(text), "truth.objects[1].id", "duplicate true position for object 1");
  }
  {  // A key given twice in one mapping.
    const std::string text = replaced(kBase, "  range: 3.0", "  range: 3.0\n  range: 4.0");
    expectDiagnostic(check(text), "sensor.range", "duplicate key");
  }
}

TEST(Errors, ObjectIdsMustBeOneToN) {
  const std::string text = replaced(kBase, "  - id: 2\n    radius", "  - id: 3\n    radius");
  const auto diagnostics = check(text);
  expectAt(expectDiagnostic(diagnostics, "objects[1].id", "not in 1..2"),
           positionOf(text, "3", "  - id: 3"));
}

TEST(Errors, RegionNamesMustBeLowercaseIdentifiers) {
  for (const std::string bad : {"R1", "r-1", "1r"}) {
    const std::string text = replaced(kBase, "  - name: r2", "  - name: " + bad);
    expectAt(expectDiagnostic(check(text), "regions[1].name", "lowercase identifier"),
             positionOf(text, bad, "  - name: " + bad));
  }
}

TEST(Errors, TruthObjectIdsMustMatchTheObjects) {
  const std::string text = replaced(kBase, "- id: 2\n      position", "- id: 5\n      position");
  const auto diagnostics = check(text);
  expectDiagnostic(diagnostics, "truth.objects[1].id", "no object with id 5");
  expectAt(expectDiagnostic(diagnostics, "truth.objects", "no true position for object 2"),
           positionOf(text, "- id: 1", "truth:"));
}

TEST(Errors, PriorMeanOutsideTheWorkspaceIsRejected) {
  const std::string text = replaced(kBase, "mean: [6.0, 6.0]", "mean: [6.0, 16.0]");
  expectAt(expectDiagnostic(check(text), "objects[1].prior.mean", "outside the workspace"),
           positionOf(text, "[6.0, 16.0]"));
}

TEST(Errors, RegionOutsideTheWorkspaceIsRejected) {
  const std::string text =
      replaced(kBase, "[[7.5, 7.5], [9, 7.5], [9, 9], [7.5, 9]]", "[[7.5, 7.5], [11, 7.5], [11, 9], [7.5, 9]]");
  expectDiagnostic(check(text), "regions[1].polygon", "outside the workspace");
}

TEST(Errors, ObstacleEntirelyOutsideTheWorkspaceIsRejected) {
  {
    const std::string text = replaced(kBase, "[[2, 3], [3, 3], [3, 4], [2, 4]]",
                                      "[[12, 3], [13, 3], [13, 4], [12, 4]]");
    expectAt(expectDiagnostic(check(text), "truth.unknown_obstacles[0].polygon",
                              "entirely outside the workspace"),
             positionOf(text, "[[12, 3]"));
  }
  expectDiagnostic(check(replaced(kBase, "center: [5.5, 3.0]", "center: [-5.5, 3.0]")),
                   "truth.unknown_obstacles[1].disk", "entirely outside the workspace");
  // A known wall that only pokes out of the boundary is fine (it touches it).
  EXPECT_TRUE(check(replaced(kBase, "[[4, 0], [4.4, 0]", "[[4, -1], [4.4, -1]")).empty());
}

TEST(Errors, ReleaseTargetOutsideItsRegionOrInsideAKnownObstacleIsRejected) {
  {  // A U-shaped region: its centroid is in the notch, outside the region.
    const std::string text =
        replaced(kBase, "[[7.5, 7.5], [9, 7.5], [9, 9], [7.5, 9]]",
                 "[[7.5, 7.5], [9, 7.5], [9, 9], [8.75, 9], [8.75, 7.75], [7.75, 7.75], "
                 "[7.75, 9], [7.5, 9]]");
    expectDiagnostic(check(text), "regions[1].polygon", "lies outside the region");
  }
  {
    const std::string text = replaced(kBase, "[[7.5, 1], [9, 1], [9, 2.5], [7.5, 2.5]]",
                                      "[[3.5, 1], [5, 1], [5, 2.5], [3.5, 2.5]]");
    expectDiagnostic(check(text), "regions[0].polygon", "inside known obstacle \"wall\"");
  }
}

// ----- limits (scenario.hpp, limits; deploy/scenarios/README.md, "Limits") -----

// A list of `n` copies of `entry` in YAML flow style.
std::string flowList(std::size_t n, const std::string& entry) {
  std::string text = "[";
  for (std::size_t i = 0; i < n; ++i) text += (i ? ", " : "") + entry;
  return text + "]";
}

TEST(Limits, RaysBeyondTheLimitAreRejectedAtTheirPositionAndTheLimitItselfPasses) {
  const std::string text = replaced(kBase, "  range: 3.0", "  range: 3.0\n  rays: 2000000000");
  expectAt(expectDiagnostic(check(text), "sensor.rays", "the limit is 10000"), positionOf(text, "2000000000"));
  const std::string at_limit = replaced(kBase, "  range: 3.0", "  range: 3.0\n  rays: " + std::to_string(limits::kRays));
  EXPECT_TRUE(check(at_limit).empty()) << dump(check(at_limit));
}

TEST(Limits, TinyDtAndTooManyStepsAreRejected) {
  {
    const std::string text = kBase + "sim: {dt: 1e-300}\n";
    expectAt(expectDiagnostic(check(text), "sim.dt", "the smallest step is 0.0001"), positionOf(text, "1e-300"));
  }
  {
    const std::string text = kBase + "sim: {dt: 0.001, time_limit: 1e5}\n";  // 1e8 steps
    expectAt(expectDiagnostic(check(text), "sim.time_limit", "steps; the limit is 1e+07"), positionOf(text, "1e5"));
  }
  {
    const std::string text = kBase + "sim: {time_limit: 1e6}\n";  // with the default dt: 2e7 steps
    expectDiagnostic(check(text), "sim.time_limit", "steps");
  }
  {
    const std::string text = kBase + "sim: {dt: 1e-4, time_limit: 1000}\n";  // 1e7 steps: the limit
    EXPECT_TRUE(check(text).empty()) << dump(check(text));
  }
}

TEST(Limits, TooManyObjectsAreReportedOnceAtTheList) {
  const std::string object = "{id: 1, radius: 0.1, prior: {mean: [2, 7], covariance: [[1, 0], [0, 1]]}}";
  const std::string text =
      replaced(kBase, "objects:\n  - id: 1", "objects: " + flowList(limits::kObjects + 1, object) + "\nunused:\n  - id: 1");
  const auto diagnostics = check(text);
  expectAt(expectDiagnostic(diagnostics, "objects", "has 1001 objects; the limit is 1000"),
           positionOf(text, "[{id: 1"));
}

TEST(Limits, PolygonsWithTooManyVerticesAndTooManyPolygonsAreRejected) {
  {
    const std::string text = replaced(kBase, "vertices: [[4, 0], [4.4, 0], [4.4, 4], [4, 4]]",
                                      "vertices: " + flowList(limits::kVertices + 1, "[4, 0]"));
    expectAt(expectDiagnostic(check(text), "workspace.known[0].vertices", "has 1001 vertices; the limit is 1000"),
             positionOf(text, "[[4, 0], [4, 0]"));
  }
  {
    const std::string text = replaced(kBase, "  recognizable:\n    - name: crate\n      vertices: [[7, 5], [8, 5], [8, 5.5], [7.5, 5.5], [7.5, 6], [7, 6]]",
                                      "  recognizable: " + flowList(limits::kPolygons + 1, "{name: c, vertices: [[7, 5], [8, 5], [8, 6]]}"));
    expectDiagnostic(check(text), "truth.recognizable", "has 1001 entries; the limit is 1000");
  }
}

TEST(Limits, PlannerAndControllerCountsHaveUpperBounds) {
  const std::string text = kBase + "planner: {max_iterations: 2000000000, group_cap: 2000000000}\n"
                                   "controller: {max_fix_episodes: 2000000000}\n";
  const auto diagnostics = check(text);
  expectAt(expectDiagnostic(diagnostics, "planner.max_iterations", "the limit is 10000000"),
           positionOf(text, "2000000000"));
  expectDiagnostic(diagnostics, "planner.group_cap", "the limit is 100000");
  expectDiagnostic(diagnostics, "controller.max_fix_episodes", "the limit is 1000");
}

TEST(Limits, AFileBeyondOneMebibyteIsOneDiagnosticAtLineOne) {
  const std::string big = kBase + "# " + std::string(limits::kFileBytes, 'x') + "\n";
  const auto diagnostics = check(big);
  ASSERT_EQ(diagnostics.size(), 1u) << dump(diagnostics);
  EXPECT_EQ(diagnostics[0].line, 1);
  EXPECT_EQ(diagnostics[0].column, 1);
  EXPECT_NE(diagnostics[0].reason.find("the limit is 1048576 bytes"), std::string::npos) << diagnostics[0].reason;
  const std::string path = ::testing::TempDir() + "/too_big.yaml";
  std::ofstream(path) << big;
  const auto from_file = validateFile(path);
  ASSERT_EQ(from_file.size(), 1u) << dump(from_file);
  EXPECT_EQ(from_file[0].format().rfind(path + ":1:1: the file is " + std::to_string(big.size()) + " bytes", 0), 0u)
      << from_file[0].format();
  EXPECT_THROW(loadKnowledge(path), ScenarioError);
}

TEST(Errors, StringsThatAreNotUtf8AreRejectedWithTheirPosition) {
  const std::string text = replaced(kBase, "name: base", "name: \"caf\xE9\"");
  expectAt(expectDiagnostic(check(text), "name", "is not valid UTF-8 (byte 0xE9 at offset 3)"), positionOf(text, "\"caf"));
  const std::string utf8 = replaced(kBase, "name: base", "name: caf\xC3\xA9");
  EXPECT_TRUE(check(utf8).empty()) << dump(check(utf8));
}

TEST(Errors, EveryProblemIsReportedAtOnceInFileOrder) {
  std::string text = replaced(kBase, "  range: 3.0", "  range: -3.0");
  text = replaced(text, "  - name: r2", "  - name: R2");
  text = replaced(text, "[[0.3, 0.0], [0.0, 0.3]]", "[[0.3, 0.2], [0.0, 0.3]]");
  text = replaced(text, "[6.0, 6.5]", "[60.0, 6.5]");
  try {
    parseKnowledge(text, "multi.yaml");
    FAIL() << "accepted a file with four problems";
  } catch (const ScenarioError& error) {
    const auto& diagnostics = error.diagnostics();
    ASSERT_EQ(diagnostics.size(), 4u) << dump(diagnostics);
    for (std::size_t i = 1; i < diagnostics.size(); ++i)
      EXPECT_LT(diagnostics[i - 1].line, diagnostics[i].line);
    // what() is every diagnostic, formatted, one per line.
    const std::string what = error.what();
    std::string expected;
    for (std::size_t i = 0; i < diagnostics.size(); ++i)
      expected += (i ? "\n" : "") + diagnostics[i].format();
    EXPECT_EQ(what, expected);
    EXPECT_EQ(what.rfind("multi.yaml:", 0), 0u);
    expectDiagnostic(diagnostics, "sensor.range", "must be positive");
    expectDiagnostic(diagnostics, "regions[1].name", "lowercase identifier");
    expectDiagnostic(diagnostics, "objects[1].prior.covariance", "not symmetric");
    expectDiagnostic(diagnostics, "truth.objects[1].position", "outside the workspace");
  }
}

}  // namespace
}  // namespace rimp::scenario

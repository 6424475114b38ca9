// rimp-symbolic, rimp-informative and rimp-reactive as processes, driven by the test acting as
// their peers over DDS (own domain, loopback profile).
#include "process_util.hpp"
#include "rimp/dds/convert.hpp"
#include "rimp/dds/node.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

namespace rd = rimp::dds;
namespace msg = rimp::msg;
using namespace std::chrono_literals;

namespace {

using rimp::test::envFor;
using rimp::test::settingsFor;
using rimp::test::slurp;
using rimp::test::spinUntil;

const std::string kSingle = RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml";

// The answer to `a`: a result names the action by (its sender's incarnation, action_id).
msg::ActionResult result(const msg::SymbolicAction& a, bool ok) {
  msg::ActionResult r;
  r.action_id(a.action_id());
  r.action_incarnation(a.header().incarnation());
  r.outcome(ok ? msg::OUTCOME_SUCCEEDED : msg::OUTCOME_FAILED);
  r.reason(ok ? msg::FAILURE_NONE : msg::FAILURE_UNREACHABLE);
  return r;
}

// The test stands in for rimp-reactive: it takes the symbolic controller's actions and task
// status and answers with results.
struct ReactivePeer {
  explicit ReactivePeer(int domain) : node("test-reactive", settingsFor(domain)) {
    node.subscribe(rd::topics::kAction, std::function<void(const msg::SymbolicAction&)>(
                                            [this](const msg::SymbolicAction& a) { actions.push_back(a); }));
    node.subscribe(rd::topics::kTaskStatus, std::function<void(const msg::TaskStatus&)>(
                                                [this](const msg::TaskStatus& s) { statuses.push_back(s); }));
    results = node.createWriter(rd::topics::kResult);
  }
  rd::Node node;
  std::vector<msg::SymbolicAction> actions;
  std::vector<msg::TaskStatus> statuses;
  std::shared_ptr<rd::Writer<msg::ActionResult>> results;
};

}  // namespace

#ifdef RIMP_SYMBOLIC_EXE
TEST(SymbolicProcess, CommandsFigureOneTaskIgnoresStaleResultsAndResumesAfterRestart) {
  const int domain = 51;
  ReactivePeer fake(domain);
  auto& peer = fake.node;
  auto& actions = fake.actions;
  auto& statuses = fake.statuses;
  auto& results = fake.results;
  const std::string state = ::testing::TempDir() + "/symbolic_state.json";
  std::remove(state.c_str());
  {
    rimp::test::Child symbolic(RIMP_SYMBOLIC_EXE, {kSingle, "--state", state}, envFor(domain));
    ASSERT_TRUE(spinUntil(peer, [&] { return actions.size() == 1; })) << "no first action";
    EXPECT_EQ(actions[0].kind(), msg::ACTION_GRASP_OBJECT);
    EXPECT_EQ(actions[0].object_id(), 1);
    auto ok = result(actions[0], true);
    results->publish(ok);
    ASSERT_TRUE(spinUntil(peer, [&] { return actions.size() == 2; })) << "no second action";
    EXPECT_EQ(actions[1].kind(), msg::ACTION_RELEASE_OBJECT);
    EXPECT_EQ(actions[1].region(), "r1");
    EXPECT_NEAR(actions[1].target().x(), 8.5, 1e-9);  // r1's centroid
    // A duplicate of the first result changes nothing.
    auto dup = result(actions[0], true);
    results->publish(dup);
    spinUntil(peer, [] { return false; }, 500ms);
    EXPECT_EQ(actions.size(), 2u);
    symbolic.signal(SIGTERM);
    ASSERT_EQ(symbolic.waitExit(2s).value_or(-1), 0);
  }
  // Restarted, it resumes from its last TaskStatus: the release in flight had no result and
  // nothing shows it done (no RobotState here), so it is sent again, not the grasp.
  actions.clear();
  rimp::test::Child symbolic(RIMP_SYMBOLIC_EXE, {kSingle, "--state", state}, envFor(domain));
  ASSERT_TRUE(spinUntil(peer, [&] {
    for (const auto& a : actions)
      if (a.action_id() > 2) return true;
    return false;
  })) << "no action after the restart";
  const auto& resumed = actions.back();
  EXPECT_EQ(resumed.kind(), msg::ACTION_RELEASE_OBJECT);
  EXPECT_GT(resumed.action_id(), 2u);  // sent again by the new incarnation
  auto done = result(resumed, true);
  results->publish(done);
  ASSERT_TRUE(spinUntil(peer, [&] { return !statuses.empty() && statuses.back().phase() == msg::TASK_ACCOMPLISHED; }));
  symbolic.signal(SIGTERM);
  EXPECT_EQ(symbolic.waitExit(2s).value_or(-1), 0);
}

// Issue 11: killed while the release is in flight, and the release succeeds while it is down;
// the restarted process applies that result (kept by the result writer, transient-local) and
// never sends the release again.
TEST(SymbolicProcess, AResultThatArrivedWhileItWasDownCounts) {
  const int domain = 53;
  ReactivePeer fake(domain);
  auto& peer = fake.node;
  auto& actions = fake.actions;
  auto& statuses = fake.statuses;
  const std::string state = ::testing::TempDir() + "/symbolic_state_down.json";
  std::remove(state.c_str());
  {
    rimp::test::Child symbolic(RIMP_SYMBOLIC_EXE, {kSingle, "--state", state}, envFor(domain));
    ASSERT_TRUE(spinUntil(peer, [&] { return actions.size() == 1; })) << "no first action";
    auto ok = result(actions[0], true);
    fake.results->publish(ok);
    ASSERT_TRUE(spinUntil(peer, [&] { return actions.size() == 2; })) << "no second action";
    ASSERT_EQ(actions[1].kind(), msg::ACTION_RELEASE_OBJECT);
    symbolic.signal(SIGKILL);
    symbolic.waitExit(2s);
  }
  auto done = result(actions[1], true);  // the release ends while rimp-symbolic is down
  fake.results->publish(done);
  actions.clear();
  statuses.clear();
  rimp::test::Child symbolic(RIMP_SYMBOLIC_EXE, {kSingle, "--state", state}, envFor(domain));
  ASSERT_TRUE(spinUntil(peer, [&] { return !statuses.empty() && statuses.back().phase() == msg::TASK_ACCOMPLISHED; }))
      << "the result of the release sent by the earlier incarnation did not count";
  EXPECT_TRUE(actions.empty()) << "sent again: " << actions.size() << " actions, the first " << actions[0].action_id();
  symbolic.signal(SIGTERM);
  EXPECT_EQ(symbolic.waitExit(2s).value_or(-1), 0);
}

TEST(SymbolicProcess, AReleaseThatAlwaysFailsEndsInfeasibleNamingIt) {
  const int domain = 52;
  ReactivePeer fake(domain);
  auto& peer = fake.node;
  auto& actions = fake.actions;
  auto& statuses = fake.statuses;
  auto& results = fake.results;
  rimp::test::Child symbolic(RIMP_SYMBOLIC_EXE, {kSingle}, envFor(domain));
  std::size_t answered = 0;
  ASSERT_TRUE(spinUntil(peer, [&] {
    while (answered < actions.size()) {
      const auto& a = actions[answered++];
      auto r = result(a, a.kind() == msg::ACTION_GRASP_OBJECT);
      results->publish(r);
    }
    return !statuses.empty() && statuses.back().phase() == msg::TASK_INFEASIBLE;
  })) << "never reported infeasible";
  EXPECT_NE(statuses.back().message().find("ReleaseObject(1, r1)"), std::string::npos) << statuses.back().message();
  symbolic.signal(SIGTERM);
  EXPECT_EQ(symbolic.waitExit(2s).value_or(-1), 0);
}

TEST(SymbolicProcess, ASecondResultWriterIsLoggedAsAnError) {
  // Without DDS Security a forged ActionResult can come from anyone on the domain: a second
  // writer on task/result is told through the matched-publication count.
  const int domain = 157;
  ReactivePeer fake(domain);
  const std::string log = ::testing::TempDir() + "/symbolic_second_writer.log";
  rimp::test::Child symbolic(RIMP_SYMBOLIC_EXE, {kSingle}, envFor(domain), log);
  ASSERT_TRUE(spinUntil(fake.node, [&] { return fake.actions.size() == 1; })) << "no first action";
  rd::Node intruder("rimp-intruder", settingsFor(domain));
  auto forged = intruder.createWriter(rd::topics::kResult);
  ASSERT_TRUE(spinUntil(intruder, [&] { return rd::Node::matchedReaders(forged->raw()) > 0; }));
  spinUntil(fake.node, [] { return false; }, 1500ms);  // its once-a-second check
  symbolic.signal(SIGTERM);
  ASSERT_EQ(symbolic.waitExit(10s).value_or(-1), 0);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("2 writers matched on rt/rimp/task/result"), std::string::npos) << text;
  EXPECT_NE(text.find("rimp-intruder"), std::string::npos) << text;
}

// The first decision weighs candidates by the robot's distance to them (symbolic.md): before
// any robot state has arrived, a fresh task takes the scenario's start pose, so of two grasps
// that advance the task equally the nearer one comes first (here object 2, next to the robot),
// not the first one listed.
TEST(SymbolicProcess, TheFirstDecisionWeighsTheRobotsStartPose) {
  const std::string two = ::testing::TempDir() + "/two_objects.yaml";
  {
    std::ifstream in(kSingle);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string object1 = "objects:\n  - id: 1\n";
    const auto at = text.find(object1);
    ASSERT_NE(at, std::string::npos);
    text.insert(at + std::string("objects:\n").size(),
                "  - id: 2\n    radius: 0.25\n    prior:\n      mean: [1.8, 1.2]\n"
                "      covariance: [[0.05, 0.0], [0.0, 0.05]]\n");
    const std::string task = "task: F(grasp_1 && F release_1_r1)";
    ASSERT_NE(text.find(task), std::string::npos);
    text.replace(text.find(task), task.size(), "task: F(grasp_1 && F release_1_r1) && F(grasp_2 && F release_2_r1)");
    const std::string truth = "    - id: 1\n      position: [2.5, 7.5]\n";
    ASSERT_NE(text.find(truth), std::string::npos);
    text.insert(text.find(truth) + truth.size(), "    - id: 2\n      position: [1.9, 1.3]\n");
    std::ofstream(two) << text;
  }
  const int domain = 163;
  ReactivePeer fake(domain);
  rimp::test::Child symbolic(RIMP_SYMBOLIC_EXE, {two}, envFor(domain));
  ASSERT_TRUE(spinUntil(fake.node, [&] { return !fake.actions.empty(); })) << "no first action";
  EXPECT_EQ(fake.actions[0].kind(), msg::ACTION_GRASP_OBJECT);
  EXPECT_EQ(fake.actions[0].object_id(), 2) << "object 2 is 0.8 m from the start pose, object 1 6.2 m";
  symbolic.signal(SIGTERM);
  EXPECT_EQ(symbolic.waitExit(2s).value_or(-1), 0);
}

TEST(SymbolicProcess, UnknownPredicateInTheTaskExitsWithTwo) {
  const std::string bad = ::testing::TempDir() + "/bad_task.yaml";
  {
    std::ifstream in(kSingle);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("task: F(grasp_1 && F release_1_r1)"), 35, "task: F(grasp_7 && F release_1_r1)");
    std::ofstream(bad) << text;
  }
  rimp::test::Child symbolic(RIMP_SYMBOLIC_EXE, {bad}, envFor(53));
  EXPECT_EQ(symbolic.waitExit(10s).value_or(-1), 2);
}
#endif

#ifdef RIMP_INFORMATIVE_EXE
TEST(InformativeProcess, AnswersValidRequestsAndRejectsInvalidOnesWithAReason) {
  const int domain = 54;
  const std::string trees = ::testing::TempDir() + "/rimp-trees";
  std::system(("mkdir -p " + trees + " && rm -f " + trees + "/tree_*").c_str());
  rimp::test::Child planner(RIMP_INFORMATIVE_EXE, {kSingle, "--export-tree", trees}, envFor(domain));
  rd::Node peer("test-reactive", settingsFor(domain));
  std::map<std::uint64_t, msg::WaypointBundle> bundles;
  peer.subscribe(rd::topics::kWaypoints, std::function<void(const msg::WaypointBundle&)>(
                                             [&](const msg::WaypointBundle& b) { bundles[b.request_id()] = b; }));
  auto requests = peer.createWriter(rd::topics::kPlanRequest);
  msg::PlanRequest r;
  r.request_id(1);
  r.object_id(1);
  r.start(rd::toMsg(rimp::geometry::Vec2(1.0, 1.0)));
  r.robot_radius(0.25);
  msg::ObjectPrior p;
  p.object_id(1);
  p.radius(0.25);
  p.mean(rd::toMsg(rimp::geometry::Vec2(2.8, 7.1)));
  p.covariance({0.6, 0.15, 0.15, 0.4});
  r.priors().push_back(p);
  r.world_map().boundary(rd::toMsg(rimp::geometry::Polygon{{0, 0}, {10, 0}, {10, 10}, {0, 10}}));
  requests->publish(r);
  ASSERT_TRUE(spinUntil(peer, [&] { return bundles.count(1); })) << "no answer to a valid request";
  const auto& found = bundles[1];
  ASSERT_EQ(found.outcome(), msg::PLAN_FOUND) << found.reason();
  ASSERT_FALSE(found.waypoints().empty());
  EXPECT_NEAR(found.waypoints()[0].position().x(), 1.0, 1e-9);  // w(0) = x(0)
  // x* lies on the circle of radius r + rho_1 around mu_1.
  const auto xs = rd::fromMsg(found.grasp_point());
  EXPECT_NEAR((xs - rimp::geometry::Vec2(2.8, 7.1)).norm(), 0.5, 1e-6);
  EXPECT_LE(found.waypoints().back().det_sigma_offline(), 1e-3);
  // --export-tree wrote the tree of that request (CSV with det Sigma per node, JSON, GraphML).
  for (const char* ext : {".csv", ".json", ".graphml"}) {
    std::ifstream tree(trees + "/tree_1" + ext);
    std::string first;
    EXPECT_TRUE(std::getline(tree, first) && !first.empty()) << "tree_1" << ext;
  }

  // A covariance that is not positive definite.
  r.request_id(2);
  r.priors()[0].covariance({1.0, 2.0, 2.0, 1.0});
  requests->publish(r);
  ASSERT_TRUE(spinUntil(peer, [&] { return bundles.count(2); }));
  // An unknown object.
  r.request_id(3);
  r.priors()[0].covariance({0.6, 0.15, 0.15, 0.4});
  r.object_id(9);
  requests->publish(r);
  ASSERT_TRUE(spinUntil(peer, [&] { return bundles.count(2) && bundles.count(3); }));
  EXPECT_EQ(bundles[2].outcome(), msg::PLAN_INVALID_REQUEST);
  EXPECT_NE(bundles[2].reason().find("positive semi-definite"), std::string::npos) << bundles[2].reason();
  EXPECT_EQ(bundles[3].outcome(), msg::PLAN_INVALID_REQUEST);
  EXPECT_NE(bundles[3].reason().find("9"), std::string::npos) << bundles[3].reason();

  // Two requests back to back: each gets exactly one answer, the older one interrupted or
  // superseded, the newer one planned.
  r.object_id(1);
  r.request_id(4);
  requests->publish(r);
  r.request_id(5);
  requests->publish(r);
  ASSERT_TRUE(spinUntil(peer, [&] { return bundles.count(4) && bundles.count(5); }));
  EXPECT_TRUE(bundles[4].outcome() == msg::PLAN_INTERRUPTED || bundles[4].outcome() == msg::PLAN_FOUND);
  EXPECT_EQ(bundles[5].outcome(), msg::PLAN_FOUND) << bundles[5].reason();
  planner.signal(SIGTERM);
  EXPECT_EQ(planner.waitExit(2s).value_or(-1), 0);
}
#endif

#ifdef RIMP_REACTIVE_EXE
TEST(ReactiveProcess, RejectsAnActionOnAnUnknownObjectOrRegion) {
  const int domain = 55;
  rimp::test::Child reactive(RIMP_REACTIVE_EXE, {kSingle}, envFor(domain));
  rd::Node peer("test-symbolic", settingsFor(domain));
  std::map<std::uint64_t, msg::ActionResult> got;
  peer.subscribe(rd::topics::kResult, std::function<void(const msg::ActionResult&)>(
                                          [&](const msg::ActionResult& r) { got[r.action_id()] = r; }));
  auto actions = peer.createWriter(rd::topics::kAction);
  msg::SymbolicAction a;
  a.action_id(1);
  a.kind(msg::ACTION_GRASP_OBJECT);
  a.object_id(4);
  actions->publish(a);
  a.action_id(2);
  a.kind(msg::ACTION_RELEASE_OBJECT);
  a.object_id(1);
  a.region("r9");
  actions->publish(a);
  ASSERT_TRUE(spinUntil(peer, [&] { return got.size() == 2; }));
  EXPECT_EQ(got[1].reason(), msg::FAILURE_INVALID_ACTION);
  EXPECT_NE(got[1].message().find("object 4"), std::string::npos) << got[1].message();
  EXPECT_EQ(got[2].reason(), msg::FAILURE_INVALID_ACTION);
  EXPECT_NE(got[2].message().find("r9"), std::string::npos) << got[2].message();
  reactive.signal(SIGTERM);
  EXPECT_EQ(reactive.waitExit(2s).value_or(-1), 0);
}
#endif

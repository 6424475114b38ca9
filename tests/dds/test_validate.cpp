// validate() for every message of the contract: each rejection reason, and that the messages
// the processes really send pass. Plus the per-writer seq tracker, the log rate limiter and
// the UTF-8 repair of the JSON conversion.
#include "rimp/dds/json.hpp"
#include "rimp/dds/validate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace rd = rimp::dds;
namespace msg = rimp::msg;
using namespace std::chrono_literals;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
const rd::ValidationContext kThree{3};  // a scenario with objects 1..3

// The reason code of the rejection, or "ok".
template <class T>
std::string verdict(const T& m, const rd::ValidationContext& c = kThree) {
  const auto r = rd::validate(m, c);
  return r ? r->reason : "ok";
}

// The message of the rejection ("" when accepted), for checks that it names the field.
template <class T>
std::string why(const T& m, const rd::ValidationContext& c = kThree) {
  const auto r = rd::validate(m, c);
  return r ? r->message : "";
}

msg::Header header() {
  msg::Header h;
  h.stamp(1.5);
  h.seq(4);
  return h;
}

msg::Polygon square(double x0 = 1.0) {
  msg::Polygon p;
  p.name("box");
  for (const auto& [x, y] : {std::pair{x0, 1.0}, {x0 + 1, 1.0}, {x0 + 1, 2.0}, {x0, 2.0}}) {
    msg::Point2 v;
    v.x(x);
    v.y(y);
    p.vertices().push_back(v);
  }
  return p;
}

msg::RobotState robotState() {
  msg::RobotState m;
  m.header(header());
  m.step(30);
  m.pose().x(1.0);
  m.pose().y(2.0);
  m.pose().psi(0.3);
  m.v(0.2);
  m.omega(-0.1);
  m.gripper(msg::GRIPPER_OPEN);
  m.held_object(0);
  return m;
}

msg::ObjectMeasurements measurements() {
  msg::ObjectMeasurements m;
  m.header(header());
  msg::ObjectMeasurement y;
  y.object_id(2);
  y.y().x(1.0);
  y.covariance({0.01, 0.0, 0.0, 0.02});
  m.measurements().push_back(y);
  return m;
}

msg::PlanRequest planRequest() {
  msg::PlanRequest m;
  m.header(header());
  m.request_id(3);
  m.object_id(1);
  m.robot_radius(0.25);
  msg::ObjectPrior p;
  p.object_id(1);
  p.radius(0.2);
  p.covariance({0.6, 0.15, 0.15, 0.4});
  m.priors().push_back(p);
  m.world_map().boundary(square(0.0));
  m.world_map().polygons().push_back(square(3.0));
  msg::Disk d;
  d.radius(0.3);
  m.world_map().disks().push_back(d);
  m.reason(msg::PLAN_UNCERTAINTY);
  return m;
}

msg::WaypointBundle bundle() {
  msg::WaypointBundle m;
  m.header(header());
  m.request_id(3);
  m.object_id(1);
  m.outcome(msg::PLAN_FOUND);
  msg::Waypoint w;
  w.sigma_offline({0.1, 0.0, 0.0, 0.1});
  w.det_sigma_offline(0.01);
  m.waypoints().push_back(w);
  m.statistics().time_to_first_solution(-1.0);
  m.statistics().cost(0.01);
  return m;
}

msg::ObjectBelief belief() {
  msg::ObjectBelief m;
  m.header(header());
  m.object_id(3);
  // A localized belief: nearly singular, still a covariance.
  m.covariance({1e-4, 0.0, 0.0, 0.0});
  m.det_covariance(0.0);
  return m;
}

}  // namespace

TEST(ValidateCovariance, AcceptsSymmetricPsdIncludingSingularAndRoundOff) {
  EXPECT_FALSE(rd::validateCovariance({1.0, 0.5, 0.5, 1.0}, "c"));
  EXPECT_FALSE(rd::validateCovariance({0.0, 0.0, 0.0, 0.0}, "c"));  // a held object's block
  EXPECT_FALSE(rd::validateCovariance({1.0, 1.0, 1.0, 1.0}, "c"));  // rank one
  EXPECT_FALSE(rd::validateCovariance({1.0, 0.3, 0.3 + 1e-15, 1.0}, "c"));  // round-off
}

TEST(ValidateCovariance, RejectsNonFiniteAsymmetricAndIndefiniteNamingTheField) {
  auto r = rd::validateCovariance({1.0, kNaN, kNaN, 1.0}, "priors[0].covariance");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason, rd::kReasonNonFinite);
  EXPECT_NE(r->message.find("priors[0].covariance[1]"), std::string::npos) << r->message;
  r = rd::validateCovariance({1.0, 0.5, -0.5, 1.0}, "c");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason, rd::kReasonNotPsd);
  EXPECT_NE(r->message.find("not symmetric"), std::string::npos) << r->message;
  r = rd::validateCovariance({1.0, 2.0, 2.0, 1.0}, "c");  // eigenvalues -1 and 3
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason, rd::kReasonNotPsd);
  EXPECT_NE(r->message.find("-1"), std::string::npos) << r->message;
  r = rd::validateCovariance({-1e-3, 0.0, 0.0, 1.0}, "c");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason, rd::kReasonNotPsd);
}

TEST(ValidateRobotState, AcceptsOpenAndHoldingAndRejectsEachProblem) {
  EXPECT_EQ(verdict(robotState()), "ok");
  auto m = robotState();
  m.gripper(msg::GRIPPER_CLOSED);
  m.held_object(2);
  EXPECT_EQ(verdict(m), "ok");
  m.held_object(4);  // not an object of a three-object scenario
  EXPECT_EQ(verdict(m), rd::kReasonBadId);
  EXPECT_EQ(verdict(m, rd::ValidationContext{}), "ok");  // no scenario: any id >= 1
  m.held_object(0);  // closed on nothing
  EXPECT_EQ(verdict(m), rd::kReasonBadId);
  m = robotState();
  m.held_object(1);  // open yet holding
  EXPECT_EQ(verdict(m), rd::kReasonBadId);
  m = robotState();
  m.gripper(static_cast<msg::GripperState>(7));
  EXPECT_EQ(verdict(m), rd::kReasonBadEnum);
  EXPECT_NE(why(m).find("gripper is 7"), std::string::npos) << why(m);
  m = robotState();
  m.pose().psi(kNaN);
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
  EXPECT_NE(why(m).find("pose.psi"), std::string::npos) << why(m);
  m = robotState();
  m.header().stamp(kInf);
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
}

TEST(ValidateVelocityCommand, HugeIsFiniteAndPassesNanAndInfinityDoNot) {
  msg::VelocityCommand m;
  m.header(header());
  m.v(1e308);  // finite: the simulator clamps it (and says so)
  m.omega(-1e308);
  EXPECT_EQ(verdict(m), "ok");
  m.v(kNaN);
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
  EXPECT_NE(why(m).find("v is nan"), std::string::npos) << why(m);
  m.v(0.0);
  m.omega(-kInf);
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
}

TEST(ValidateGripperCommand, UnknownActionsAreNeverReleasesAndIdsAreChecked) {
  msg::GripperCommand m;
  m.header(header());
  m.command_id(5);
  m.action(msg::GRIPPER_RELEASE);
  m.object_id(3);
  EXPECT_EQ(verdict(m), "ok");
  for (std::uint32_t bad : {2u, 7u, 0xFFFFFFFFu}) {
    m.action(static_cast<msg::GripperAction>(bad));
    EXPECT_EQ(verdict(m), rd::kReasonBadEnum) << bad;
  }
  m.action(msg::GRIPPER_GRASP);
  m.command_id(0);
  EXPECT_EQ(verdict(m), rd::kReasonBadId);
  m.command_id(5);
  for (int bad : {0, -1, 4}) {
    m.object_id(bad);
    EXPECT_EQ(verdict(m), rd::kReasonBadId) << bad;
  }
}

TEST(ValidateGripperResult, NeedsACommandIdAndASaneReason) {
  msg::GripperResult m;
  m.header(header());
  m.command_id(2);
  m.reason("grasp 2 refused: not touching");
  EXPECT_EQ(verdict(m), "ok");
  m.reason(std::string(rd::message_limits::kStringBytes + 1, 'x'));
  EXPECT_EQ(verdict(m), rd::kReasonTooLarge);
  m.reason(std::string("refused\0hidden", 14));  // a CDR string ends at its NUL
  EXPECT_EQ(verdict(m), rd::kReasonOutOfRange);
  EXPECT_NE(why(m).find("reason holds a NUL byte at offset 7"), std::string::npos) << why(m);
  m.reason("");
  m.command_id(0);
  EXPECT_EQ(verdict(m), rd::kReasonBadId);
}

TEST(ValidateLaserScan, RangesFiniteWithinRangeMaxAndBounded) {
  msg::LaserScan m;
  m.header(header());
  m.angle_min(-3.1f);
  m.angle_increment(0.06f);
  m.range_max(3.0f);
  m.ranges({0.0f, 1.5f, 3.0f});
  EXPECT_EQ(verdict(m), "ok");
  m.ranges()[1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
  EXPECT_NE(why(m).find("ranges[1]"), std::string::npos) << why(m);
  m.ranges()[1] = -0.5f;
  EXPECT_EQ(verdict(m), rd::kReasonOutOfRange);
  m.ranges()[1] = 3.5f;
  EXPECT_EQ(verdict(m), rd::kReasonOutOfRange);
  m.ranges().assign(rd::message_limits::kRays + 1, 1.0f);
  EXPECT_EQ(verdict(m), rd::kReasonTooLarge);
  m.ranges().assign(3, 1.0f);
  m.range_max(0.0f);
  EXPECT_EQ(verdict(m), rd::kReasonOutOfRange);
}

TEST(ValidateObjectMeasurements, IdsCovariancesAndCount) {
  EXPECT_EQ(verdict(measurements()), "ok");
  auto m = measurements();
  m.measurements()[0].object_id(9);
  EXPECT_EQ(verdict(m), rd::kReasonBadId);
  m = measurements();
  m.measurements()[0].covariance({0.01, 0.0, 0.0, -0.02});
  EXPECT_EQ(verdict(m), rd::kReasonNotPsd);
  EXPECT_NE(why(m).find("measurements[0].covariance"), std::string::npos) << why(m);
  m = measurements();
  m.measurements()[0].y().y(kInf);
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
  m = measurements();
  m.measurements().resize(rd::message_limits::kObjects + 1, m.measurements()[0]);
  EXPECT_EQ(verdict(m), rd::kReasonTooLarge);
}

TEST(ValidateObstacleDetections, PolygonsFiniteAndBounded) {
  msg::ObstacleDetections m;
  m.header(header());
  m.polygons().push_back(square());
  EXPECT_EQ(verdict(m), "ok");
  m.polygons()[0].vertices()[2].x(kNaN);
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
  EXPECT_NE(why(m).find("polygons[0].vertices[2].x"), std::string::npos) << why(m);
  m.polygons()[0] = square();
  m.polygons()[0].vertices().resize(rd::message_limits::kVertices + 1);
  EXPECT_EQ(verdict(m), rd::kReasonTooLarge);
  m.polygons().assign(rd::message_limits::kPolygons + 1, square());
  EXPECT_EQ(verdict(m), rd::kReasonTooLarge);
}

// A bundle is each of its parts validated as on its own topic, the field named with its part,
// and all of one step.
TEST(ValidateSensorBundle, EveryPartValidatedAndOfTheBundlesStep) {
  msg::SensorBundle m;
  m.header(header());
  m.step(7);
  m.clock().step(7);
  m.clock().dt(0.05);
  m.state().step(7);
  m.scan().step(7);
  m.scan().range_max(3.0f);
  m.scan().ranges({1.0f, 3.0f});
  m.objects().step(7);
  m.obstacles().step(7);
  EXPECT_EQ(verdict(m), "ok");
  m.state().gripper(static_cast<msg::GripperState>(7));
  EXPECT_EQ(verdict(m), rd::kReasonBadEnum);
  EXPECT_EQ(why(m).rfind("state.gripper is 7", 0), 0u) << why(m);
  m.state().gripper(msg::GRIPPER_OPEN);
  m.scan().ranges()[1] = 4.0f;
  EXPECT_EQ(verdict(m), rd::kReasonOutOfRange);
  EXPECT_EQ(why(m).rfind("scan.ranges[1]", 0), 0u) << why(m);
  m.scan().ranges()[1] = 3.0f;
  msg::ObjectMeasurement y;
  y.object_id(4);  // the scenario has 3
  m.objects().measurements().push_back(y);
  EXPECT_EQ(verdict(m), rd::kReasonBadId);
  EXPECT_EQ(why(m).rfind("objects.measurements[0].object_id", 0), 0u) << why(m);
  m.objects().measurements().clear();
  m.clock().dt(0.0);
  EXPECT_EQ(verdict(m), rd::kReasonOutOfRange);
  EXPECT_EQ(why(m).rfind("clock.dt", 0), 0u) << why(m);
  m.clock().dt(0.05);
  m.obstacles().step(6);
  EXPECT_EQ(verdict(m), rd::kReasonOutOfRange);
  EXPECT_NE(why(m).find("obstacles.step is 6; the bundle is of step 7"), std::string::npos) << why(m);
  m.obstacles().step(7);
  m.header().stamp(kNaN);
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
}

TEST(ValidateSimClock, PositiveDtKnownModeNonNegativeTime) {
  msg::SimClock m;
  m.header(header());
  m.time(1.5);
  m.dt(0.05);
  m.mode(msg::CLOCK_MODE_REALTIME);
  EXPECT_EQ(verdict(m), "ok");
  m.mode(static_cast<msg::ClockMode>(2));
  EXPECT_EQ(verdict(m), rd::kReasonBadEnum);
  m.mode(msg::CLOCK_MODE_LOCKSTEP);
  m.dt(0.0);
  EXPECT_EQ(verdict(m), rd::kReasonOutOfRange);
  m.dt(0.05);
  m.time(-1.0);
  EXPECT_EQ(verdict(m), rd::kReasonOutOfRange);
  m.time(kNaN);
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
}

TEST(ValidateSymbolicAction, IdKindObjectAndTarget) {
  msg::SymbolicAction m;
  m.header(header());
  m.action_id(2);
  m.kind(msg::ACTION_RELEASE_OBJECT);
  m.object_id(1);
  m.region("r1");
  m.target().x(8.5);
  EXPECT_EQ(verdict(m), "ok");
  m.kind(static_cast<msg::ActionKind>(5));
  EXPECT_EQ(verdict(m), rd::kReasonBadEnum);
  m.kind(msg::ACTION_GRASP_OBJECT);
  m.object_id(4);
  EXPECT_EQ(verdict(m), rd::kReasonBadId);
  EXPECT_NE(why(m).find("object 4"), std::string::npos) << why(m);
  m.object_id(1);
  m.target().y(kNaN);
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
  m.target().y(0.0);
  m.action_id(0);
  EXPECT_EQ(verdict(m), rd::kReasonBadId);
}

TEST(ValidateActionResult, KnownOutcomeAndReason) {
  msg::ActionResult m;
  m.header(header());
  m.action_id(1);
  m.outcome(msg::OUTCOME_FAILED);
  m.reason(msg::FAILURE_INVALID_ACTION);
  EXPECT_EQ(verdict(m), "ok");
  m.reason(static_cast<msg::FailureReason>(8));
  EXPECT_EQ(verdict(m), rd::kReasonBadEnum);
  m.reason(msg::FAILURE_NONE);
  m.outcome(static_cast<msg::ActionOutcome>(2));
  EXPECT_EQ(verdict(m), rd::kReasonBadEnum);
  m.outcome(msg::OUTCOME_SUCCEEDED);
  m.action_id(0);
  EXPECT_EQ(verdict(m), rd::kReasonBadId);
}

TEST(ValidateTaskStatus, PhaseDistanceAndStrings) {
  msg::TaskStatus m;
  m.header(header());
  m.distance(-1);
  m.phase(msg::TASK_ACCOMPLISHED);
  m.controller_state("q=3 gripper=0");
  EXPECT_EQ(verdict(m), "ok");
  m.distance(-2);
  EXPECT_EQ(verdict(m), rd::kReasonOutOfRange);
  m.distance(2);
  m.phase(static_cast<msg::TaskPhase>(5));
  EXPECT_EQ(verdict(m), rd::kReasonBadEnum);
  m.phase(msg::TASK_RUNNING);
  m.controller_state(std::string(rd::message_limits::kStringBytes + 1, 'q'));
  EXPECT_EQ(verdict(m), rd::kReasonTooLarge);
}

TEST(ValidatePlanRequest, EveryPartOfTheRequest) {
  EXPECT_EQ(verdict(planRequest()), "ok");
  auto m = planRequest();
  m.request_id(0);
  EXPECT_EQ(verdict(m), rd::kReasonBadId);
  m = planRequest();
  m.object_id(9);
  EXPECT_EQ(verdict(m), rd::kReasonBadId);
  m = planRequest();
  m.priors()[0].covariance({1.0, 2.0, 2.0, 1.0});
  EXPECT_EQ(verdict(m), rd::kReasonNotPsd);
  EXPECT_NE(why(m).find("priors[0].covariance is not positive semi-definite"), std::string::npos) << why(m);
  m = planRequest();
  m.priors()[0].radius(-0.2);
  EXPECT_EQ(verdict(m), rd::kReasonOutOfRange);
  m = planRequest();
  m.robot_radius(kNaN);
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
  m = planRequest();
  m.world_map().disks()[0].radius(0.0);
  EXPECT_EQ(verdict(m), rd::kReasonOutOfRange);
  EXPECT_NE(why(m).find("world_map.disks[0].radius"), std::string::npos) << why(m);
  m = planRequest();
  m.world_map().polygons()[0].vertices()[0].y(kInf);
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
  m = planRequest();
  m.reason(static_cast<msg::PlanReason>(6));
  EXPECT_EQ(verdict(m), rd::kReasonBadEnum);
  m = planRequest();
  m.priors().resize(rd::message_limits::kObjects + 1, m.priors()[0]);
  EXPECT_EQ(verdict(m), rd::kReasonTooLarge);
}

TEST(ValidateWaypointBundle, FoundPlansAreCheckedWhole) {
  EXPECT_EQ(verdict(bundle()), "ok");
  auto m = bundle();
  m.outcome(static_cast<msg::PlanOutcome>(4));
  EXPECT_EQ(verdict(m), rd::kReasonBadEnum);
  m = bundle();
  m.waypoints()[0].sigma_offline({0.1, 0.0, 0.0, -0.1});
  EXPECT_EQ(verdict(m), rd::kReasonNotPsd);
  m = bundle();
  m.waypoints()[0].det_sigma_offline(kNaN);
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
  m = bundle();
  m.grasp_point().x(kNaN);
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
  m = bundle();
  m.object_id(9);
  EXPECT_EQ(verdict(m), rd::kReasonBadId);
  // An invalid request is answered with the object id it named.
  m.outcome(msg::PLAN_INVALID_REQUEST);
  m.waypoints().clear();
  EXPECT_EQ(verdict(m), "ok");
  m.statistics().cost(kInf);  // no solution: an infinite cost means something
  EXPECT_EQ(verdict(m), "ok");
  m.statistics().cost(kNaN);
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
  m = bundle();
  m.request_id(0);
  EXPECT_EQ(verdict(m), rd::kReasonBadId);
}

TEST(ValidateObjectBelief, NanInfAndNonPsdAreRejected) {
  EXPECT_EQ(verdict(belief()), "ok");
  auto m = belief();
  m.mean().x(kNaN);
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
  m = belief();
  m.covariance({kInf, 0.0, 0.0, 1.0});
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
  m = belief();
  m.covariance({1.0, 3.0, 3.0, 1.0});
  EXPECT_EQ(verdict(m), rd::kReasonNotPsd);
  m = belief();
  m.det_covariance(kNaN);
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
  m = belief();
  m.object_id(0);
  EXPECT_EQ(verdict(m), rd::kReasonBadId);
}

TEST(ValidateMapUpdate, TheSnapshotIsChecked) {
  msg::MapUpdate m;
  m.header(header());
  m.world_map().boundary(square(0.0));
  EXPECT_EQ(verdict(m), "ok");
  m.world_map().disks().resize(rd::message_limits::kDisks + 1);
  EXPECT_EQ(verdict(m), rd::kReasonTooLarge);
  m.world_map().disks().clear();
  m.world_map().boundary().vertices()[1].x(kNaN);
  EXPECT_EQ(verdict(m), rd::kReasonNonFinite);
  EXPECT_NE(why(m).find("world_map.boundary.vertices[1].x"), std::string::npos) << why(m);
}

TEST(ValidateNodeStatus, NamedKnownStateBoundedCounters) {
  msg::NodeStatus m;
  m.header(header());
  m.node("rimp-sim");
  m.state(msg::NODE_ACTIVE);
  msg::RejectionCount c;
  c.topic("rt/rimp/robot/cmd_vel");
  c.reason(rd::kReasonNonFinite);
  c.count(3);
  m.rejections().push_back(c);
  EXPECT_EQ(verdict(m), "ok");
  m.state(static_cast<msg::NodeState>(9));
  EXPECT_EQ(verdict(m), rd::kReasonBadEnum);
  m.state(msg::NODE_READY);
  m.node("");
  EXPECT_EQ(verdict(m), rd::kReasonOutOfRange);
  m.node("rimp-sim");
  m.rejections().resize(rd::message_limits::kRejectionCounters + 1);
  EXPECT_EQ(verdict(m), rd::kReasonTooLarge);
}

TEST(SequenceTracker, IncreasingPerWriterAndInstanceWithGapsReplaysRejected) {
  rd::SequenceTracker t;
  const rd::SequenceTracker::WriterId a{1}, b{2};
  const rd::SequenceTracker::InstanceId one{1}, two{2};
  EXPECT_FALSE(t.check(a, 1));
  EXPECT_FALSE(t.check(a, 2));
  EXPECT_FALSE(t.check(a, 7));  // lost samples leave gaps
  auto r = t.check(a, 7);       // the same sample again
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason, rd::kReasonBadSeq);
  EXPECT_TRUE(t.check(a, 3));  // going back
  EXPECT_FALSE(t.check(b, 1));  // another writer counts on its own
  EXPECT_TRUE(t.check(b, 0));   // numbered from 1
  // Keyed topics come instance by instance: seq 5 of instance two after seq 9 of instance one.
  EXPECT_FALSE(t.check(b, 9, one));
  EXPECT_FALSE(t.check(b, 5, two));
  EXPECT_TRUE(t.check(b, 8, one));
}

TEST(RateLimiter, FirstOfEachKeyThenOncePerPeriodWithTheCount) {
  rd::RateLimiter limiter(1s);
  const auto t0 = rd::RateLimiter::Clock::time_point{} + 100s;
  EXPECT_EQ(limiter.admit("cmd non_finite", t0), 1u);
  EXPECT_EQ(limiter.admit("gripper bad_enum", t0), 1u);  // another key is not held back
  EXPECT_EQ(limiter.admit("cmd non_finite", t0 + 100ms), 0u);
  EXPECT_EQ(limiter.admit("cmd non_finite", t0 + 900ms), 0u);
  EXPECT_EQ(limiter.admit("cmd non_finite", t0 + 1100ms), 3u);  // this one and the two silenced
  EXPECT_EQ(limiter.admit("cmd non_finite", t0 + 1200ms), 0u);
  EXPECT_EQ(limiter.admit("cmd non_finite", t0 + 2200ms), 2u);
}

TEST(JsonUtf8, InvalidBytesAreReplacedAndValidTextKept) {
  EXPECT_EQ(rd::validUtf8("r1 \xC3\xA9t\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80"),
            "r1 \xC3\xA9t\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80");
  const std::string fffd = "\xEF\xBF\xBD";
  EXPECT_EQ(rd::validUtf8("a\xFF" "b"), "a" + fffd + "b");
  EXPECT_EQ(rd::validUtf8("\xC0\xAF"), fffd + fffd);         // overlong '/'
  EXPECT_EQ(rd::validUtf8("\xED\xA0\x80"), fffd + fffd + fffd);  // a UTF-16 surrogate
  EXPECT_EQ(rd::validUtf8("x\xE2\x82"), "x" + fffd + fffd);  // truncated at the end
  EXPECT_EQ(rd::validUtf8("\xF4\x90\x80\x80"), fffd + fffd + fffd + fffd);  // past U+10FFFF
}

TEST(JsonUtf8, EveryStringFieldOfAMessageDumpsWhateverItsBytes) {
  const std::string bad = "bad \xFF\xFE name";
  msg::GripperResult result;
  result.reason(bad);
  msg::TaskStatus status;
  status.current_action(bad);
  status.blocked_actions(bad);
  status.message(bad);
  status.controller_state(bad);
  msg::SymbolicAction action;
  action.region(bad);
  msg::MapUpdate map;
  map.world_map().boundary().name(bad);
  msg::NodeStatus node;
  node.node(bad);
  msg::RejectionCount c;
  c.topic(bad);
  node.rejections().push_back(c);
  for (const auto& j : {rd::toJson(result), rd::toJson(status), rd::toJson(action), rd::toJson(map), rd::toJson(node)}) {
    std::string text;
    ASSERT_NO_THROW(text = j.dump());
    EXPECT_NE(text.find("bad \xEF\xBF\xBD\xEF\xBF\xBD name"), std::string::npos) << text;
  }
}

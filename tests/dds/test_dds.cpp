// The DDS layer on the loopback profile: typed pub/sub, QoS kinds, executor, events.
#include "rimp/dds/convert.hpp"
#include "rimp/dds/node.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <cstdlib>
#include <thread>

namespace rd = rimp::dds;
namespace msg = rimp::msg;
namespace geometry = rimp::geometry;
using namespace std::chrono_literals;

namespace {

// A domain per test (offsets 0-12: domains 213-225), away from the process-level tests' fixed
// domains (up to 198) and run.sh's free ones (100-149): ctest runs tests in parallel, and on 150 +
// offset three of them shared 151, 152 and 156 with the security and simulator process tests.
// Not up to 232: on Fast DDS's last domain a participant's unicast port is already out of range.
rd::DdsSettings settingsFor(int offset, bool lockstep = true) {
  rd::DdsSettings s;
  s.domain_id = 213 + offset;
  s.profile = "loopback";
  s.profile_dir = RIMP_SOURCE_DIR "/deploy/dds";
  s.lockstep = lockstep;
  return s;
}

// A valid SensorBundle of step k: every part names that step (the validator checks it).
msg::SensorBundle bundleAt(std::uint64_t k, float range_max = 3.0f) {
  msg::SensorBundle b;
  b.step(k);
  b.clock().step(k);
  b.clock().dt(0.05);
  b.state().step(k);
  b.scan().step(k);
  b.scan().range_max(range_max);
  b.objects().step(k);
  b.obstacles().step(k);
  return b;
}

// Spins both nodes until pred() or the timeout.
template <class Pred>
bool spinUntil(rd::Node& a, rd::Node& b, Pred pred, std::chrono::milliseconds timeout = 5000ms) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    a.spinOnce(5ms);
    b.spinOnce(5ms);
    if (pred()) return true;
  }
  return false;
}

}  // namespace

TEST(DdsNode, PublishedCommandArrivesWithHeaderFilled) {
  rd::Node sender("test-sender", settingsFor(0));
  rd::Node receiver("test-receiver", settingsFor(0));
  std::vector<msg::VelocityCommand> got;
  receiver.subscribe(rd::topics::kCmdVel, std::function<void(const msg::VelocityCommand&)>(
                                               [&](const msg::VelocityCommand& m) { got.push_back(m); }));
  auto writer = sender.createWriter(rd::topics::kCmdVel);
  sender.setSimTime(1.25);
  ASSERT_TRUE(spinUntil(sender, receiver, [&] { return rd::Node::matchedReaders(writer->raw()) > 0; }));
  msg::VelocityCommand cmd;
  cmd.step(7);
  cmd.v(0.3);
  cmd.omega(-0.2);
  ASSERT_TRUE(writer->publish(cmd));
  ASSERT_TRUE(spinUntil(sender, receiver, [&] { return !got.empty(); }));
  EXPECT_EQ(got[0].step(), 7u);
  EXPECT_DOUBLE_EQ(got[0].v(), 0.3);
  EXPECT_DOUBLE_EQ(got[0].omega(), -0.2);
  EXPECT_EQ(got[0].header().seq(), 1u);
  EXPECT_DOUBLE_EQ(got[0].header().stamp(), 1.25);
}

TEST(DdsNode, LateJoinerGetsTransientLocalCommand) {
  rd::Node sender("test-sender", settingsFor(1));
  auto writer = sender.createWriter(rd::topics::kAction);
  msg::SymbolicAction action;
  action.action_id(42);
  action.kind(msg::ACTION_RELEASE_OBJECT);
  action.object_id(2);
  action.region("r3");
  ASSERT_TRUE(writer->publish(action));
  // The receiver exists only after the action was published.
  rd::Node receiver("test-receiver", settingsFor(1));
  std::vector<msg::SymbolicAction> got;
  receiver.subscribe(rd::topics::kAction, std::function<void(const msg::SymbolicAction&)>(
                                               [&](const msg::SymbolicAction& m) { got.push_back(m); }));
  ASSERT_TRUE(spinUntil(sender, receiver, [&] { return !got.empty(); }));
  EXPECT_EQ(got[0].action_id(), 42u);
  EXPECT_EQ(got[0].region(), "r3");
}

TEST(DdsNode, BeliefKeepsOneInstancePerObject) {
  rd::Node sender("test-sender", settingsFor(2));
  auto writer = sender.createWriter(rd::topics::kBelief);
  for (int round = 0; round < 3; ++round) {
    for (int id = 1; id <= 2; ++id) {
      msg::ObjectBelief b;
      b.object_id(id);
      b.det_covariance(round);
      writer->publish(b);
    }
  }
  rd::Node receiver("test-receiver", settingsFor(2));
  std::map<int, std::vector<double>> got;
  receiver.subscribe(rd::topics::kBelief, std::function<void(const msg::ObjectBelief&)>(
                                               [&](const msg::ObjectBelief& m) {
                                                 got[m.object_id()].push_back(m.det_covariance());
                                               }));
  ASSERT_TRUE(spinUntil(sender, receiver, [&] { return got.size() == 2; }));
  spinUntil(sender, receiver, [] { return false; }, 300ms);
  // Keep-last 1 per instance: a late joiner sees the latest belief of each object only.
  ASSERT_EQ(got[1].size(), 1u);
  ASSERT_EQ(got[2].size(), 1u);
  EXPECT_EQ(got[1][0], 2.0);
  EXPECT_EQ(got[2][0], 2.0);
}

TEST(DdsNode, TimersRunOnTheSpinThreadAndStopEndsSpin) {
  rd::Node node("test-timer", settingsFor(3));
  int ticks = 0;
  node.addTimer(10ms, [&] {
    if (++ticks == 5) node.requestStop();
  });
  const auto start = std::chrono::steady_clock::now();
  node.spin();
  EXPECT_EQ(ticks, 5);
  EXPECT_LT(std::chrono::steady_clock::now() - start, 2s);
  EXPECT_FALSE(node.spinOnce(1ms));
}

TEST(DdsNode, NodeStatusReportsReadyWithHeartbeats) {
  rd::Node worker("test-worker", settingsFor(4));
  rd::Node monitor("test-monitor", settingsFor(4));
  std::vector<msg::NodeStatus> got;
  monitor.subscribe(rd::topics::kNodeStatus, std::function<void(const msg::NodeStatus&)>(
                                                  [&](const msg::NodeStatus& m) { got.push_back(m); }));
  worker.enableStatus(50ms);
  worker.setState(msg::NODE_READY, "up");
  ASSERT_TRUE(spinUntil(worker, monitor, [&] {
    return got.size() >= 3 && got.back().state() == msg::NODE_READY;
  }));
  EXPECT_EQ(got.back().node(), "test-worker");
  EXPECT_GT(got.back().heartbeat(), got.front().heartbeat());
}

// deliverOnReceive(): samples reach the callback while nobody spins, on Fast DDS's thread, in
// order, and never while the process holds lock() (the callbacks' one mutex).
TEST(DdsNode, DeliverOnReceiveRunsWithoutSpinAndUnderTheNodesLock) {
  rd::Node sender("test-sender", settingsFor(6));
  rd::Node receiver("test-receiver", settingsFor(6));
  std::mutex seen_mutex;
  std::vector<std::uint64_t> steps;
  std::vector<std::thread::id> threads;
  std::atomic<bool> held{false};
  std::atomic<int> overlaps{0};
  auto* reader = receiver.subscribe(rd::topics::kSensorBundle, std::function<void(const msg::SensorBundle&)>(
                                                                   [&](const msg::SensorBundle& b) {
    if (held.load()) ++overlaps;
    std::lock_guard<std::mutex> lock(seen_mutex);
    steps.push_back(b.step());
    threads.push_back(std::this_thread::get_id());
  }));
  receiver.deliverOnReceive(reader);
  auto writer = sender.createWriter(rd::topics::kSensorBundle);
  ASSERT_TRUE(spinUntil(sender, receiver, [&] { return rd::Node::matchedReaders(writer->raw()) > 0; }));
  const auto publish = [&](std::uint64_t k) {
    auto b = bundleAt(k);
    ASSERT_TRUE(writer->publish(b));
  };
  // From a thread of its own: two nodes in one process may get Fast DDS's intra-process
  // delivery, which runs the reader's callback on the writer's thread.
  std::thread([&] {
    for (std::uint64_t k = 1; k <= 5; ++k) publish(k);
  }).join();
  // No spinOnce() on the receiver from here on.
  const auto count = [&] {
    std::lock_guard<std::mutex> lock(seen_mutex);
    return steps.size();
  };
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (count() < 5 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
  ASSERT_EQ(count(), 5u);
  std::thread late;
  {
    // While the process holds the lock, a sample waits (the receiving thread does not: it
    // leaves the sample in the reader), and spin() takes it once the lock is released.
    auto lock = receiver.lock();
    held = true;
    late = std::thread([&] { publish(6); });
    std::this_thread::sleep_for(200ms);
    EXPECT_EQ(count(), 5u);
    held = false;
  }
  late.join();
  ASSERT_TRUE(spinUntil(sender, receiver, [&] { return count() == 6; }));
  EXPECT_EQ(overlaps.load(), 0);
  std::lock_guard<std::mutex> lock(seen_mutex);
  EXPECT_EQ(steps, (std::vector<std::uint64_t>{1, 2, 3, 4, 5, 6}));
  for (std::size_t i = 0; i < 5; ++i) EXPECT_NE(threads[i], std::this_thread::get_id()) << "sample " << i + 1;
  EXPECT_EQ(threads[5], std::this_thread::get_id()) << "the sample left by the receiving thread is spin()'s";
}

// A callback on the spin() thread that creates a DDS entity (rimp-reactive's cmd_vel writer with
// the first action) while samples keep arriving on a deliverOnReceive() reader: Fast DDS locks
// its receivers to create the entity, and a receiving thread that waited for the node's mutex
// held that lock for ever (a deadlock of both threads). Samples go on being delivered.
TEST(DdsNode, ACallbackCreatingAWriterWhileSamplesArriveOnTheReceiveThreadDoesNotDeadlock) {
  rd::Node sender("test-sender", settingsFor(11));
  rd::Node receiver("test-receiver", settingsFor(11));
  std::atomic<std::uint64_t> received{0}, newest{0};
  auto* reader = receiver.subscribe(rd::topics::kSensorBundle, std::function<void(const msg::SensorBundle&)>(
                                                                   [&](const msg::SensorBundle& b) {
    ++received;
    newest = b.step();
  }));
  receiver.deliverOnReceive(reader);
  constexpr std::size_t kWriters = 60;
  std::vector<std::shared_ptr<rd::Writer<msg::VelocityCommand>>> made;
  receiver.addTimer(std::chrono::milliseconds(1), [&] {
    if (made.size() < kWriters) made.push_back(receiver.createWriter(rd::topics::kCmdVel));
  });
  // A deadlock would hang this thread inside createWriter: the watchdog ends the binary, saying so.
  std::mutex finished_mutex;
  std::condition_variable finished_cv;
  bool finished = false;
  std::thread watchdog([&] {
    std::unique_lock<std::mutex> lock(finished_mutex);
    if (!finished_cv.wait_for(lock, 60s, [&] { return finished; })) {
      std::fprintf(stderr, "DEADLOCK: the spin thread made %zu writers, then stopped for 60 s\n", made.size());
      std::_Exit(1);
    }
  });
  auto writer = sender.createWriter(rd::topics::kSensorBundle);
  ASSERT_TRUE(spinUntil(sender, receiver, [&] { return rd::Node::matchedReaders(writer->raw()) > 0; }));
  std::atomic<bool> done{false};
  std::thread flood([&] {
    for (std::uint64_t k = 1; k <= 1500 && !done.load(); ++k) {
      auto b = bundleAt(k);
      writer->publish(b);
      std::this_thread::sleep_for(1ms);
    }
  });
  // The topic keeps the last samples only (state QoS), so some may be replaced while the spin()
  // thread is busy; the last one must come.
  const bool all = spinUntil(sender, receiver, [&] { return made.size() == kWriters && newest.load() == 1500; }, 30s);
  done = true;
  flood.join();
  {
    std::lock_guard<std::mutex> lock(finished_mutex);
    finished = true;
  }
  finished_cv.notify_one();
  watchdog.join();
  EXPECT_TRUE(all) << made.size() << " writers made, " << received.load() << " samples received, the newest step "
                   << newest.load();
}

// rimp-sim writes the SensorBundle's part topics every step only while a tool other than the
// recorder reads them: it asks who its matched readers are (Fast DDS 2.9 cannot list them, so
// discovery answers).
TEST(DdsNode, MatchedReaderParticipantsNamesTheReadersProcesses) {
  rd::Node sender("test-sender", settingsFor(9));
  rd::Node recorder("rimp-record", settingsFor(9));
  rd::Node tool("rimp-echo", settingsFor(9));
  auto writer = sender.createWriter(rd::topics::kRobotState);
  const auto none = std::function<void(const msg::RobotState&)>([](const msg::RobotState&) {});
  recorder.subscribe(rd::topics::kRobotState, none);
  const auto names = [&] {
    auto n = sender.matchedReaderParticipants(writer->raw()).value_or(std::vector<std::string>{});
    std::sort(n.begin(), n.end());
    return n;
  };
  ASSERT_TRUE(spinUntil(sender, recorder, [&] { return names() == std::vector<std::string>{"rimp-record"}; }));
  tool.subscribe(rd::topics::kRobotState, none);
  EXPECT_TRUE(spinUntil(sender, tool, [&] {
    return names() == std::vector<std::string>{"rimp-echo", "rimp-record"};
  })) << "got " << names().size() << " names";
}

// subscribeLatest(): the newest valid sample once, then nothing until another comes; a sample
// that fails validation is counted and not handed out.
TEST(DdsNode, SubscribeLatestTakesTheNewestValidSampleOnce) {
  rd::Node sender("test-sender", settingsFor(10));
  rd::Node receiver("test-receiver", settingsFor(10));
  auto latest = receiver.subscribeLatest(rd::topics::kSensorBundle);
  auto writer = sender.createWriter(rd::topics::kSensorBundle);  // reliable (lockstep)
  ASSERT_TRUE(spinUntil(sender, receiver, [&] { return rd::Node::matchedReaders(writer->raw()) > 0; }));
  const auto publish = [&](std::uint64_t k, float range_max) {
    auto b = bundleAt(k, range_max);
    ASSERT_TRUE(writer->publish(b));
  };
  EXPECT_FALSE(latest());
  // The writer's match does not mean the best-effort reader hears it yet (discovery is two-way):
  // publish until one sample comes through, then the burst.
  std::uint64_t k = 0;
  ASSERT_TRUE(spinUntil(sender, receiver, [&] {
    publish(++k, 3.0f);
    return latest().has_value();
  }));
  const std::uint64_t last = k + 5;
  while (k < last) publish(++k, 3.0f);
  std::vector<std::uint64_t> taken;
  ASSERT_TRUE(spinUntil(sender, receiver, [&] {
    if (auto b = latest()) taken.push_back(b->step());
    return !taken.empty() && taken.back() == last;
  }));
  EXPECT_LE(taken.size(), 5u);
  EXPECT_TRUE(std::is_sorted(taken.begin(), taken.end()));
  EXPECT_FALSE(latest());  // taken once
  publish(6, -1.0f);       // a negative range_max: rejected
  const auto key = std::make_pair(std::string(rd::topics::kSensorBundle.name), std::string(rd::kReasonOutOfRange));
  ASSERT_TRUE(spinUntil(sender, receiver, [&] {
    EXPECT_FALSE(latest());
    return receiver.rejections().count(key) > 0;
  }));
}

// A process destroys what its callbacks use once spin() returns (rimp-reactive: the executor,
// right after a SIGINT). A deliverOnReceive() callback still running on Fast DDS's thread then
// would work on freed memory: spin() must not return before it ends. Here the callback is under
// way when the stop comes, and waits (bounded) for spin() to return before it reads its state.
TEST(DdsNode, SpinReturnsOnlyAfterAReceiveCallbackUnderWayEnds) {
  rd::Node sender("test-sender", settingsFor(12));
  rd::Node receiver("test-receiver", settingsFor(12));
  auto state = std::make_unique<std::vector<std::uint64_t>>(64, 7);  // what the callbacks use
  std::atomic<bool> entered{false}, spin_returned{false}, done{false};
  std::atomic<int> ran_after_spin{0};
  std::atomic<std::uint64_t> read{0};
  auto* reader = receiver.subscribe(rd::topics::kSensorBundle, std::function<void(const msg::SensorBundle&)>(
                                                                   [&](const msg::SensorBundle&) {
    if (entered.exchange(true)) return;  // the first sample only
    const std::vector<std::uint64_t>& mine = *state;  // as a step holds its executor
    const auto bound = std::chrono::steady_clock::now() + 5s;
    while (!receiver.stopRequested() && std::chrono::steady_clock::now() < bound) std::this_thread::sleep_for(1ms);
    // Give spin() every chance to return while this callback runs.
    const auto until = std::chrono::steady_clock::now() + 300ms;
    while (!spin_returned.load() && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(1ms);
    if (spin_returned.load()) {
      ++ran_after_spin;
      std::this_thread::sleep_for(50ms);  // the test body frees the state meanwhile
    }
    read = mine[0];  // freed already if spin() returned
    done = true;
  }));
  receiver.deliverOnReceive(reader);
  auto writer = sender.createWriter(rd::topics::kSensorBundle);
  ASSERT_TRUE(spinUntil(sender, receiver, [&] { return rd::Node::matchedReaders(writer->raw()) > 0; }));
  // Joined at the end: with Fast DDS's intra-process delivery the callback may run on this thread.
  std::thread publisher([&] {
    auto b = bundleAt(1);
    writer->publish(b);
  });
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (!entered.load() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(1ms);
  if (!entered.load()) {
    publisher.join();
    FAIL() << "no sample reached the callback";
  }
  receiver.requestStop();
  receiver.spin();
  spin_returned = true;
  state.reset();  // what a process does next: its callbacks' objects go
  const auto deadline2 = std::chrono::steady_clock::now() + 5s;
  while (!done.load() && std::chrono::steady_clock::now() < deadline2) std::this_thread::sleep_for(1ms);
  publisher.join();
  ASSERT_TRUE(done.load());
  EXPECT_EQ(ran_after_spin.load(), 0) << "spin() returned while a receive callback was running";
  EXPECT_EQ(read.load(), 7u);
}

TEST(DdsSettings, MalformedEnvironmentIsReportedByName) {
  setenv("RIMP_DOMAIN_ID", "abc", 1);
  try {
    rd::DdsSettings::fromEnvironment();
    FAIL() << "accepted a non-numeric domain";
  } catch (const rd::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("RIMP_DOMAIN_ID"), std::string::npos);
  }
  setenv("RIMP_DOMAIN_ID", "233", 1);
  EXPECT_THROW(rd::DdsSettings::fromEnvironment(), rd::DdsError);
  setenv("RIMP_DOMAIN_ID", "7", 1);
  setenv("RIMP_DDS_PROFILE", "wifi", 1);
  EXPECT_THROW(rd::DdsSettings::fromEnvironment(), rd::DdsError);
  unsetenv("RIMP_DDS_PROFILE");
  setenv("RIMP_CLOCK_MODE", "fast", 1);
  EXPECT_THROW(rd::DdsSettings::fromEnvironment(), rd::DdsError);
  unsetenv("RIMP_CLOCK_MODE");
  const auto s = rd::DdsSettings::fromEnvironment();
  EXPECT_EQ(s.domain_id, 7);
  EXPECT_EQ(s.profile, "loopback");
  EXPECT_TRUE(s.lockstep);
  unsetenv("RIMP_DOMAIN_ID");
}

TEST(DdsSettings, MissingProfileFolderIsAClearError) {
  auto s = settingsFor(5);
  s.profile_dir = "/nonexistent/rimp-dds";
  try {
    rd::Node node("test-bad", s);
    FAIL() << "created a node without profiles";
  } catch (const rd::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rimp-dds/qos.xml"), std::string::npos);
  }
}

TEST(Convert, CovarianceIsRowMajorAndRoundTrips) {
  Eigen::Matrix2d m;
  m << 1.0, 0.2, 0.3, 4.0;
  const auto a = rd::toRowMajor(m);
  EXPECT_EQ(a[1], 0.2);
  EXPECT_EQ(a[2], 0.3);
  EXPECT_EQ(rd::fromRowMajor(a), m);
  const geometry::Polygon poly{{0, 0}, {1, 0}, {0, 1}};
  EXPECT_EQ(rd::fromMsg(rd::toMsg(poly, "tri")), poly);
  EXPECT_EQ(rd::toMsg(poly, "tri").name(), "tri");
}

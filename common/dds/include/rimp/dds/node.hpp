// The DDS layer every rimp process stands on: one participant per process, QoS by kind from
// named XML profiles, typed publish/subscribe, and a wait-set executor.
//
// Threading model: Fast DDS's own threads never run application code. Every subscription
// callback, timer and QoS event handler runs on the thread that calls Node::spin(), woken by a
// WaitSet (status conditions of readers and writers, plus a guard condition for stop).
#pragma once

#include "rimp/dds/raw.hpp"
#include "rimp/dds/topics.hpp"

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace rimp::dds {

namespace fdds = eprosima::fastdds::dds;

/// A DDS set-up problem (bad environment, missing profile, entity creation failed).
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where a process's DDS settings come from. fromEnvironment() reads:
///   RIMP_DOMAIN_ID        domain id, 0..232 (default 0)
///   RIMP_DDS_PROFILE      loopback (default) | lan | discovery_server
///   RIMP_DDS_DIR          folder with qos.xml and <profile>.xml (default: the source tree's deploy/dds)
///   RIMP_DISCOVERY_SERVER IP:PORT of the discovery server (discovery_server profile only)
///   RIMP_CLOCK_MODE       lockstep (default) | realtime: selects the "state" QoS variant
struct DdsSettings {
  int domain_id{0};
  std::string profile{"loopback"};
  std::string profile_dir;
  std::string discovery_server;  // "IP:PORT", empty = the profile's default
  bool lockstep{true};
  /// Monitoring tools (rimp echo, rimp topics, recorders): state readers become best-effort
  /// without a deadline so they match every writer in either clock mode.
  bool monitor{false};

  /// Throws DdsError naming the variable and the accepted values when one is malformed.
  static DdsSettings fromEnvironment();
};

class Node;

/// Typed writer. publish() fills the header (sequence number, sim-time stamp).
template <class T>
class Writer {
 public:
  Writer(Node& node, fdds::DataWriter* writer) : node_(node), writer_(writer) {}
  /// Returns false (and logs) when the middleware refused the sample.
  bool publish(T& message);
  fdds::DataWriter* raw() const { return writer_; }
  std::uint64_t published() const { return seq_; }

 private:
  Node& node_;
  fdds::DataWriter* writer_;
  std::uint64_t seq_{0};
};

/// One process's participant, entities and executor. Create it after installing the
/// SignalGuard (so Fast DDS's threads inherit the blocked signal mask).
class Node {
 public:
  /// `listener` (optional, e.g. for discovery in `rimp topics`) must outlive the node and only
  /// record what it is told: no application work on Fast DDS threads.
  Node(std::string name, DdsSettings settings, fdds::DomainParticipantListener* listener = nullptr);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  const std::string& name() const { return name_; }
  const DdsSettings& settings() const { return settings_; }
  fdds::DomainParticipant* participant() const { return participant_; }

  template <class T>
  std::shared_ptr<Writer<T>> createWriter(const Topic<T>& topic);

  /// The callback runs on the spin() thread for every valid sample taken. Returns the reader
  /// (owned by the node) for status queries such as matchedWriters().
  template <class T>
  fdds::DataReader* subscribe(const Topic<T>& topic, std::function<void(const T&)> callback);

  /// Like subscribe(), but the callback gets each sample's serialized CDR as it arrived, never
  /// decoded (RawPubSubType<T>, registered under T's name). A participant holds one type per
  /// name, so a node uses either the typed or the raw form of a message, never both (DdsError);
  /// a node with raw NodeStatus publishes its own status in raw form too.
  /// poll > 0: the reader is not woken per sample; a timer of that period takes what came in
  /// (history deepened to 1024 so nothing is overwritten unread). For tools that take every
  /// topic (rimp record, rimp bridge): one wake-up per period instead of one per sample.
  template <class T>
  fdds::DataReader* subscribeRaw(const Topic<T>& topic,
                                 std::function<void(const RawSample&, const fdds::SampleInfo&)> callback,
                                 std::chrono::milliseconds poll = std::chrono::milliseconds(0));

  /// A periodic callback on the spin() thread (wall-clock period).
  void addTimer(std::chrono::nanoseconds period, std::function<void()> callback);

  /// Runs callbacks until requestStop(). Returns normally after a stop.
  void spin();
  /// Waits at most `timeout` for work, runs what is ready; false once stopped.
  bool spinOnce(std::chrono::nanoseconds timeout);
  /// Thread-safe and async-signal-agnostic (call it from the signal thread).
  void requestStop();
  bool stopRequested() const { return stop_.load(); }

  /// Starts publishing NodeStatus (heartbeat each `period`) and sets the state.
  void enableStatus(std::chrono::milliseconds period = std::chrono::milliseconds(500));
  void setState(msg::NodeState state, const std::string& message = "");

  /// Sim time used to stamp headers; the simulator sets it, others follow SimClock.
  void setSimTime(double t) { sim_time_.store(t); }
  double simTime() const { return sim_time_.load(); }

  /// Number of matched remote readers of a writer / writers of a reader (for readiness).
  static int matchedReaders(fdds::DataWriter* writer);
  static int matchedWriters(fdds::DataReader* reader);

 private:
  struct Handler;
  fdds::Topic* topicFor(const std::string& name, fdds::TypeSupport type);
  fdds::TypeSupport registerType(fdds::TypeSupport type);
  fdds::DataWriter* makeWriter(const std::string& topic, QosKind kind, fdds::TypeSupport type);
  fdds::DataReader* makeReader(const std::string& topic, QosKind kind, fdds::TypeSupport type, int min_depth = 0);
  std::string profileName(QosKind kind, bool writer) const;
  void attach(fdds::Entity* entity, std::function<void()> on_data, const std::string& what);
  void handleEvents(fdds::Entity* entity, const std::string& what);
  void publishStatus();

  std::string name_;
  DdsSettings settings_;
  fdds::DomainParticipant* participant_{nullptr};
  fdds::Publisher* publisher_{nullptr};
  fdds::Subscriber* subscriber_{nullptr};
  std::map<std::string, fdds::Topic*> topics_;
  std::map<std::string, fdds::TypeSupport> types_;
  fdds::WaitSet waitset_;
  fdds::GuardCondition stop_guard_;
  std::map<fdds::Entity*, std::unique_ptr<Handler>> handlers_;
  struct Timer {
    std::chrono::nanoseconds period;
    std::chrono::steady_clock::time_point next;
    std::function<void()> callback;
  };
  std::vector<Timer> timers_;
  std::atomic<bool> stop_{false};
  std::atomic<double> sim_time_{0.0};
  std::shared_ptr<Writer<msg::NodeStatus>> status_writer_;
  fdds::DataWriter* raw_status_writer_{nullptr};  // when NodeStatus is registered raw
  std::uint64_t raw_status_seq_{0};
  msg::NodeState state_{msg::NODE_STARTING};
  std::string state_message_;
  std::uint64_t heartbeat_{0};
};

/// Blocks SIGINT/SIGTERM in every thread (construct it first thing in main, before any thread
/// exists) and waits for them with sigwait on a thread of its own; on a signal it calls the
/// handler (typically Node::requestStop). A second signal while stopping exits at once.
class SignalGuard {
 public:
  SignalGuard();
  ~SignalGuard();
  void onSignal(std::function<void(int)> handler);
  int received() const { return received_.load(); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<int> received_{0};
};

// ---------------------------------------------------------------------------------------------

struct Node::Handler {
  std::function<void()> on_data;
  std::string what;
};

template <class T>
bool Writer<T>::publish(T& message) {
  message.header().seq(++seq_);
  message.header().stamp(node_.simTime());
  if (!writer_->write(&message)) {
    return false;
  }
  return true;
}

template <class T>
std::shared_ptr<Writer<T>> Node::createWriter(const Topic<T>& topic) {
  fdds::TypeSupport type(new typename MessageTraits<T>::PubSubType());
  fdds::DataWriter* w = makeWriter(topic.name, topic.kind, type);
  return std::make_shared<Writer<T>>(*this, w);
}

template <class T>
fdds::DataReader* Node::subscribe(const Topic<T>& topic, std::function<void(const T&)> callback) {
  fdds::TypeSupport type(new typename MessageTraits<T>::PubSubType());
  fdds::DataReader* reader = makeReader(topic.name, topic.kind, type);
  attach(
      reader,
      [reader, callback = std::move(callback)]() {
        T sample;
        fdds::SampleInfo info;
        while (reader->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
          if (info.valid_data) callback(sample);
        }
      },
      topic.name);
  return reader;
}

template <class T>
fdds::DataReader* Node::subscribeRaw(const Topic<T>& topic,
                                     std::function<void(const RawSample&, const fdds::SampleInfo&)> callback,
                                     std::chrono::milliseconds poll) {
  fdds::TypeSupport type(new RawPubSubType<T>());
  fdds::DataReader* reader = makeReader(topic.name, topic.kind, type, poll.count() > 0 ? 1024 : 0);
  auto take = [reader, callback = std::move(callback)]() {
    RawSample sample;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) callback(sample, info);
    }
  };
  if (poll.count() > 0) {
    addTimer(poll, std::move(take));
  } else {
    attach(reader, std::move(take), topic.name);
  }
  return reader;
}

}  // namespace rimp::dds

// The DDS layer every rimp process stands on: one participant per process, QoS by kind from
// named XML profiles, typed publish/subscribe, and a wait-set executor.
//
// Threading model: Fast DDS's own threads never run application code. Every subscription
// callback, timer and QoS event handler runs on the thread that calls Node::spin(), woken by a
// WaitSet (status conditions of readers and writers, plus a guard condition for stop).
#pragma once

#include "rimp/dds/raw.hpp"
#include "rimp/dds/topics.hpp"
#include "rimp/dds/validate.hpp"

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
#include <fastcdr/exceptions/Exception.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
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
///   RIMP_DDS_PROFILE      loopback (default) | lan | discovery_server | secure (= loopback with
///                         DDS Security)
///   RIMP_DDS_SECURITY     1: DDS Security on top of the profile's transport (lan,
///                         discovery_server); 0 or unset: off (on anyway for `secure`)
///   RIMP_SECURITY_DIR     the PKI folder of deploy/security/make_pki.sh (needed when secure)
///   RIMP_SECURITY_IDENTITY which identity folder of it to use (default: by node name, see
///                         securityIdentityFor in security.hpp)
///   RIMP_DDS_DIR          folder with qos.xml and <profile>.xml (default: the source tree's deploy/dds)
///   RIMP_DISCOVERY_SERVER IP:PORT of the discovery server (discovery_server profile only)
///   RIMP_CLOCK_MODE       lockstep (default) | realtime: selects the "state" QoS variant
struct DdsSettings {
  int domain_id{0};
  std::string profile{"loopback"};
  std::string profile_dir;
  std::string discovery_server;  // "IP:PORT", empty = the profile's default
  bool lockstep{true};
  /// DDS Security (authentication, encryption, access control) with the files under
  /// security_dir; the identity is security_identity, or the node's by name.
  bool secure{false};
  std::string security_dir;
  std::string security_identity;
  /// Monitoring tools (rimp echo, rimp topics, recorders): state readers become best-effort
  /// without a deadline so they match every writer in either clock mode.
  bool monitor{false};

  /// Throws DdsError naming the variable and the accepted values when one is malformed.
  static DdsSettings fromEnvironment();
  /// The XML file (without .xml) of the transport: the secure profile runs on loopback's.
  std::string transportProfile() const { return profile == "secure" ? "loopback" : profile; }
};

/// A fresh incarnation: 64 bits unique to this process start, never 0. Mixes std::random_device
/// with the pid and the wall and steady clocks, so even a random_device that repeats itself
/// (some containers) gives two starts of one program different values. Identity, not a
/// simulated random choice: it does not come from a run's seed.
std::uint64_t newIncarnation();

class Node;

/// A remote writer as discovery announced it.
struct RemoteWriter {
  eprosima::fastrtps::rtps::GUID_t guid;
  std::string participant;  // the name its participant announced ("" when none)
  std::uint64_t order{0};   // discovery order: smaller was discovered first
};

/// The generated TypeSupport of T, hardened for bytes from the wire: fastddsgen's deserialize()
/// catches only NotEnoughMemoryException, so a payload with an unknown encapsulation (its first
/// two bytes) threw BadParamException out of take_next_sample and ended the process (found by
/// tests/dds/fuzz_msg_*). Here every Fast CDR exception means "not a sample": false, dropped.
template <class T>
class CheckedPubSubType : public MessageTraits<T>::PubSubType {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return MessageTraits<T>::PubSubType::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;
    }
  }
};

/// Typed writer. publish() fills the header (sequence number, sim-time stamp, the node's
/// incarnation).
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
  /// This process start's identity (newIncarnation()), written into every header.
  std::uint64_t incarnation() const { return incarnation_; }

  template <class T>
  std::shared_ptr<Writer<T>> createWriter(const Topic<T>& topic);

  /// The callback runs on the spin() thread for every valid sample taken that passes
  /// validate(sample, validation()) and the per-writer header.seq check; a sample that fails is
  /// counted (NodeStatus.rejections), logged (rate-limited) and never reaches `callback`.
  /// `on_reject` (optional) hears of content rejections, so a receiver can answer a request it
  /// will not execute (a refused GripperCommand, an invalid PlanRequest); it is not called for
  /// seq rejections (replays and forgeries get no answer). Returns the reader (owned by the
  /// node) for status queries such as matchedWriters().
  template <class T>
  fdds::DataReader* subscribe(const Topic<T>& topic, std::function<void(const T&)> callback,
                              std::function<void(const T&, const Rejection&)> on_reject = nullptr);

  /// Every sample as it came, unvalidated: for tools whose job is to show what is on the wire
  /// (rimp echo, rimp record). Nothing that acts on a sample uses this.
  template <class T>
  fdds::DataReader* subscribeUnchecked(const Topic<T>& topic, std::function<void(const T&)> callback);

  /// What subscribe() validates against (the scenario's object count); set it before spinning.
  void setValidation(const ValidationContext& context) { validation_ = context; }
  const ValidationContext& validation() const { return validation_; }

  /// Counts a rejected sample of `topic` and logs it, rate-limited per (topic, reason). Public
  /// so a receiver's own checks (beyond validate()) are counted and logged the same way.
  void reject(const std::string& topic, const Rejection& rejection);
  /// Rejections so far per (topic, reason).
  const std::map<std::pair<std::string, std::string>, std::uint64_t>& rejections() const { return rejections_; }

  /// A warning that may repeat every step (a clamped command): logged the first time per key,
  /// then at most once per second with the number of occurrences.
  void warnLimited(const std::string& key, const std::string& message);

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

  /// For a per-step topic of which a process wants only the current value now and then (rimp-
  /// symbolic's robot state and clock; rimp monitor's progress): the reader is best-effort with
  /// keep-last 1 and never woken per sample; the returned function takes the newest sample that
  /// came in since its last call, validated as subscribe() does (nullopt when none came or it
  /// was rejected). Best-effort matches the lockstep state writers too (a reliable writer serves
  /// best-effort readers) and spares the writer a reliable exchange with this reader per sample,
  /// and this process a wake-up and a decode per sample (issue 14).
  template <class T>
  std::function<std::optional<T>()> subscribeLatest(const Topic<T>& topic);

  /// Like subscribe() (validated the same way), with each sample's SampleInfo
  /// (publication_handle names its writer).
  template <class T>
  fdds::DataReader* subscribeWithInfo(const Topic<T>& topic,
                                      std::function<void(const T&, const fdds::SampleInfo&)> callback,
                                      std::function<void(const T&, const Rejection&)> on_reject = nullptr);

  /// The name announced by the participant of a writer or participant GUID prefix, "" when
  /// unknown (thread-safe; kept from discovery).
  std::string participantName(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const;
  /// The remote writers of a topic that discovery reports alive, in discovery order.
  std::vector<RemoteWriter> remoteWriters(const std::string& topic) const;
  /// The participant names of the remote readers matched with one of our writers ("" for a
  /// participant not yet announced). Fast DDS 2.9 cannot list matched readers: there, the
  /// remote readers discovery announced on the writer's topic (compatible or not).
  std::optional<std::vector<std::string>> matchedReaderParticipants(fdds::DataWriter* writer) const;

  /// Moves a reader made by subscribe*() from the spin() thread to the thread that receives
  /// its samples (a DataReaderListener): the callback runs as soon as a sample is in, without
  /// waking the spin() thread, which saves a thread hand-off per sample (issue 14: the lockstep
  /// round trip). Callbacks never run concurrently: every callback, timer and the code a
  /// process runs under lock() holds one mutex. The reader's other events (deadline,
  /// liveliness, matching) stay on the spin() thread. The callback must not wait for another
  /// sample of the same process (it would wait on the thread that delivers it). Samples already
  /// in the reader when this is called are taken by this call (one arriving during it, with the
  /// next one). The receiving thread never waits for the mutex: while another callback runs
  /// (on the spin() thread) the sample is left in the reader and the spin() thread takes it
  /// right after, so a callback may create DDS entities (Fast DDS locks its receivers for that,
  /// which a receiving thread blocked on our mutex would hold for ever).
  void deliverOnReceive(fdds::DataReader* reader);
  /// The callbacks' mutex, for a process's own code outside callbacks once deliverOnReceive()
  /// is used (its main loop): while held, no callback runs.
  std::unique_lock<std::recursive_mutex> lock() { return std::unique_lock<std::recursive_mutex>(dispatch_); }

  /// A periodic callback on the spin() thread (wall-clock period).
  void addTimer(std::chrono::nanoseconds period, std::function<void()> callback);

  /// Runs callbacks until requestStop(). Returns normally after a stop, and only once no
  /// callback runs on any thread (a deliverOnReceive() callback under way has ended; none starts
  /// after): what the callbacks use may be destroyed then.
  void spin();
  /// Waits at most `timeout` for work, runs what is ready; false once stopped (with the same
  /// guarantee as spin()).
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
  class Discovery;
  void addSecurity(fdds::DomainParticipantQos& qos);
  fdds::Topic* topicFor(const std::string& name, fdds::TypeSupport type);
  fdds::TypeSupport registerType(fdds::TypeSupport type);
  fdds::DataWriter* makeWriter(const std::string& topic, QosKind kind, fdds::TypeSupport type);
  fdds::DataReader* makeReader(const std::string& topic, QosKind kind, fdds::TypeSupport type, int min_depth = 0,
                               bool latest_only = false);
  std::string profileName(QosKind kind, bool writer) const;
  void attach(fdds::Entity* entity, std::function<void()> on_data, const std::string& what);
  void handleEvents(fdds::Entity* entity, Handler& handler);
  void checkWriters(fdds::DataReader* reader, Handler& handler);
  void publishStatus();

  std::string name_;
  DdsSettings settings_;
  std::unique_ptr<Discovery> discovery_;  // outlives the participant (deleted in ~Node first)
  fdds::DomainParticipant* participant_{nullptr};
  fdds::Publisher* publisher_{nullptr};
  fdds::Subscriber* subscriber_{nullptr};
  std::map<std::string, fdds::Topic*> topics_;
  std::map<std::string, fdds::TypeSupport> types_;
  fdds::WaitSet waitset_;
  fdds::GuardCondition stop_guard_;
  fdds::GuardCondition receive_guard_;  // a deliverOnReceive() sample left for spin() to take
  std::map<fdds::Entity*, std::unique_ptr<Handler>> handlers_;
  class ReceiveListener;
  std::vector<std::unique_ptr<ReceiveListener>> receive_listeners_;  // deliverOnReceive()
  std::recursive_mutex dispatch_;  // held while any callback or timer runs
  struct Timer {
    std::chrono::nanoseconds period;
    std::chrono::steady_clock::time_point next;
    std::function<void()> callback;
  };
  std::vector<Timer> timers_;
  std::chrono::steady_clock::time_point next_writer_check_{};
  std::atomic<bool> stop_{false};
  std::atomic<double> sim_time_{0.0};
  std::uint64_t incarnation_{newIncarnation()};
  std::shared_ptr<Writer<msg::NodeStatus>> status_writer_;
  fdds::DataWriter* raw_status_writer_{nullptr};  // when NodeStatus is registered raw
  std::uint64_t raw_status_seq_{0};
  msg::NodeState state_{msg::NODE_STARTING};
  std::string state_message_;
  std::uint64_t heartbeat_{0};
  std::string identity_;  // secure profile: the identity folder in use
  ValidationContext validation_;
  std::map<std::pair<std::string, std::string>, std::uint64_t> rejections_;
  RateLimiter log_limiter_;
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
  int matched_writers{0};  // readers: the matched-publication count last seen
  bool receive{false};     // deliverOnReceive(): on_data runs on the receiving thread
};

/// After publish() has filled a message's header: a SensorBundle's parts get the same header,
/// so each is the message its own topic would carry. Other messages have no parts.
inline void propagateHeader(msg::SensorBundle& b) {
  b.clock().header(b.header());
  b.state().header(b.header());
  b.scan().header(b.header());
  b.objects().header(b.header());
  b.obstacles().header(b.header());
}
template <class T>
void propagateHeader(T&) {}

template <class T>
bool Writer<T>::publish(T& message) {
  message.header().seq(++seq_);
  message.header().stamp(node_.simTime());
  message.header().incarnation(node_.incarnation());
  propagateHeader(message);
  if (!writer_->write(&message)) {
    return false;
  }
  return true;
}

template <class T>
std::shared_ptr<Writer<T>> Node::createWriter(const Topic<T>& topic) {
  fdds::TypeSupport type(new CheckedPubSubType<T>());
  fdds::DataWriter* w = makeWriter(topic.name, topic.kind, type);
  return std::make_shared<Writer<T>>(*this, w);
}

namespace detail {
inline SequenceTracker::WriterId writerOf(const fdds::SampleInfo& info) {
  const auto& guid = info.sample_identity.writer_guid();
  SequenceTracker::WriterId id{};
  std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value), id.begin());
  std::copy(std::begin(guid.entityId.value), std::end(guid.entityId.value), id.begin() + 12);
  return id;
}
inline SequenceTracker::InstanceId instanceOf(const fdds::SampleInfo& info) {
  SequenceTracker::InstanceId id{};
  for (std::size_t i = 0; i < id.size(); ++i) id[i] = info.instance_handle.value[i];
  return id;
}
}  // namespace detail

template <class T>
fdds::DataReader* Node::subscribe(const Topic<T>& topic, std::function<void(const T&)> callback,
                                  std::function<void(const T&, const Rejection&)> on_reject) {
  return subscribeWithInfo(
      topic,
      std::function<void(const T&, const fdds::SampleInfo&)>(
          [callback = std::move(callback)](const T& sample, const fdds::SampleInfo&) { callback(sample); }),
      std::move(on_reject));
}

template <class T>
fdds::DataReader* Node::subscribeWithInfo(const Topic<T>& topic,
                                          std::function<void(const T&, const fdds::SampleInfo&)> callback,
                                          std::function<void(const T&, const Rejection&)> on_reject) {
  fdds::TypeSupport type(new CheckedPubSubType<T>());
  fdds::DataReader* reader = makeReader(topic.name, topic.kind, type);
  auto tracker = std::make_shared<SequenceTracker>();
  const std::string name = topic.name;
  attach(
      reader,
      [this, reader, name, tracker, callback = std::move(callback), on_reject = std::move(on_reject)]() {
        T sample;
        fdds::SampleInfo info;
        while (reader->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
          if (!info.valid_data) continue;
          if (auto bad = tracker->check(detail::writerOf(info), sample.header().seq(), detail::instanceOf(info))) {
            reject(name, *bad);
            continue;
          }
          if (auto bad = validate(sample, validation_)) {
            reject(name, *bad);
            if (on_reject) on_reject(sample, *bad);
            continue;
          }
          callback(sample, info);
        }
      },
      topic.name);
  return reader;
}

template <class T>
std::function<std::optional<T>()> Node::subscribeLatest(const Topic<T>& topic) {
  fdds::TypeSupport type(new CheckedPubSubType<T>());
  fdds::DataReader* reader = makeReader(topic.name, topic.kind, type, 0, true);
  auto tracker = std::make_shared<SequenceTracker>();
  const std::string name = topic.name;
  return [this, reader, name, tracker]() -> std::optional<T> {
    std::optional<T> latest;
    T sample;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (auto bad = tracker->check(detail::writerOf(info), sample.header().seq(), detail::instanceOf(info))) {
        reject(name, *bad);
        continue;
      }
      latest = std::move(sample);
    }
    if (!latest) return std::nullopt;
    if (auto bad = validate(*latest, validation_)) {
      reject(name, *bad);
      return std::nullopt;
    }
    return latest;
  };
}

template <class T>
fdds::DataReader* Node::subscribeUnchecked(const Topic<T>& topic, std::function<void(const T&)> callback) {
  fdds::TypeSupport type(new CheckedPubSubType<T>());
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

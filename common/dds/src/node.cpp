#include "rimp/dds/node.hpp"

#include "rimp/dds/security.hpp"

#include <typeinfo>

#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastrtps/utils/IPLocator.h>
#include <spdlog/spdlog.h>

#include <pthread.h>
#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <random>
#include <sstream>
#include <thread>

#ifndef RIMP_DEFAULT_DDS_DIR
#define RIMP_DEFAULT_DDS_DIR "deploy/dds"
#endif

namespace rimp::dds {
namespace {

using eprosima::fastrtps::types::ReturnCode_t;
constexpr auto kOk = ReturnCode_t::RETCODE_OK;

std::string envOr(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return (value != nullptr && *value != '\0') ? std::string(value) : fallback;
}

fdds::StatusMask readerEvents() {
  fdds::StatusMask mask = fdds::StatusMask::data_available();
  mask << fdds::StatusMask::requested_deadline_missed() << fdds::StatusMask::liveliness_changed()
       << fdds::StatusMask::requested_incompatible_qos() << fdds::StatusMask::sample_lost()
       << fdds::StatusMask::subscription_matched();
  return mask;
}

fdds::StatusMask writerEvents() {
  fdds::StatusMask mask = fdds::StatusMask::offered_deadline_missed();
  mask << fdds::StatusMask::liveliness_lost() << fdds::StatusMask::offered_incompatible_qos();
  return mask;
}

const char* policyName(fdds::QosPolicyId_t id) {
  switch (id) {
    case fdds::RELIABILITY_QOS_POLICY_ID: return "reliability";
    case fdds::DURABILITY_QOS_POLICY_ID: return "durability";
    case fdds::DEADLINE_QOS_POLICY_ID: return "deadline";
    case fdds::LIVELINESS_QOS_POLICY_ID: return "liveliness";
    case fdds::OWNERSHIP_QOS_POLICY_ID: return "ownership";
    case fdds::DATAREPRESENTATION_QOS_POLICY_ID: return "data representation";
    default: return "another policy";
  }
}

std::string guidText(const eprosima::fastrtps::rtps::GUID_t& guid) {
  std::ostringstream out;
  out << guid;
  return out.str();
}

}  // namespace

// Who is on the domain, from discovery (Fast DDS's threads): participant names by GUID prefix,
// and remote writers by topic. Only recorded here; the spin() thread reads it. Forwards every
// discovery callback to the caller's listener (rimp topics).
class Node::Discovery : public fdds::DomainParticipantListener {
 public:
  explicit Discovery(fdds::DomainParticipantListener* next) : next_(next) {}

  void on_participant_discovery(fdds::DomainParticipant* p,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto& prefix = info.info.m_guid.guidPrefix;
      if (info.status == Info::DISCOVERED_PARTICIPANT || info.status == Info::CHANGED_QOS_PARTICIPANT) {
        names_[prefix] = info.info.m_participantName.to_string();
      } else {
        names_.erase(prefix);
        for (auto* endpoints : {&writers_, &readers_}) {
          for (auto& [topic, list] : *endpoints) {
            for (auto it = list.begin(); it != list.end();) {
              it = it->guid.guidPrefix == prefix ? list.erase(it) : std::next(it);
            }
          }
        }
      }
    }
    if (next_ != nullptr) next_->on_participant_discovery(p, std::move(info));
  }

  void on_publisher_discovery(fdds::DomainParticipant* p,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::WriterDiscoveryInfo;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto& writers = writers_[info.info.topicName().to_string()];
      const auto guid = info.info.guid();
      auto it = std::find_if(writers.begin(), writers.end(), [&](const RemoteWriter& w) { return w.guid == guid; });
      if (info.status == Info::REMOVED_WRITER) {
        if (it != writers.end()) writers.erase(it);
      } else if (it == writers.end()) {
        const auto name = names_.find(guid.guidPrefix);
        writers.push_back(RemoteWriter{guid, name == names_.end() ? std::string() : name->second, ++order_});
      }
    }
    if (next_ != nullptr) next_->on_publisher_discovery(p, std::move(info));
  }

  void on_subscriber_discovery(fdds::DomainParticipant* p,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::ReaderDiscoveryInfo;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto& readers = readers_[info.info.topicName().to_string()];
      const auto guid = info.info.guid();
      auto it = std::find_if(readers.begin(), readers.end(), [&](const RemoteWriter& r) { return r.guid == guid; });
      if (info.status == Info::REMOVED_READER) {
        if (it != readers.end()) readers.erase(it);
      } else if (it == readers.end()) {
        readers.push_back(RemoteWriter{guid, std::string(), ++order_});
      }
    }
    if (next_ != nullptr) next_->on_subscriber_discovery(p, std::move(info));
  }

  // The participant names of the remote readers of a topic ("" for one not yet announced).
  std::vector<std::string> readerParticipants(const std::string& topic) const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> out;
    const auto it = readers_.find(topic);
    if (it == readers_.end()) return out;
    for (const auto& r : it->second) {
      const auto n = names_.find(r.guid.guidPrefix);
      out.push_back(n == names_.end() ? std::string() : n->second);
    }
    return out;
  }

  std::string name(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = names_.find(prefix);
    return it == names_.end() ? std::string() : it->second;
  }

  std::vector<RemoteWriter> writers(const std::string& topic) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = writers_.find(topic);
    if (it == writers_.end()) return {};
    std::vector<RemoteWriter> out = it->second;
    for (auto& w : out) {  // a writer may be announced before its participant's name
      if (w.participant.empty()) {
        const auto n = names_.find(w.guid.guidPrefix);
        if (n != names_.end()) w.participant = n->second;
      }
    }
    return out;
  }

 private:
  fdds::DomainParticipantListener* next_;
  mutable std::mutex mutex_;
  std::map<eprosima::fastrtps::rtps::GuidPrefix_t, std::string> names_;
  std::map<std::string, std::vector<RemoteWriter>> writers_;
  std::map<std::string, std::vector<RemoteWriter>> readers_;  // remote readers, same shape
  std::uint64_t order_{0};
};

const char* toString(QosKind kind) {
  switch (kind) {
    case QosKind::Command: return "command";
    case QosKind::State: return "state";
    case QosKind::Belief: return "belief";
    case QosKind::Status: return "status";
  }
  return "?";
}

DdsSettings DdsSettings::fromEnvironment() {
  DdsSettings s;
  const std::string domain = envOr("RIMP_DOMAIN_ID", "0");
  char* end = nullptr;
  const long id = std::strtol(domain.c_str(), &end, 10);
  if (end == domain.c_str() || *end != '\0' || id < 0 || id > 232) {
    throw DdsError("RIMP_DOMAIN_ID='" + domain + "' is not a DDS domain id (an integer 0..232)");
  }
  s.domain_id = static_cast<int>(id);
  s.profile = envOr("RIMP_DDS_PROFILE", "loopback");
  if (s.profile != "loopback" && s.profile != "lan" && s.profile != "discovery_server" &&
      s.profile != "secure") {
    throw DdsError("RIMP_DDS_PROFILE='" + s.profile +
                   "' is not a rimp profile (loopback, lan, discovery_server or secure)");
  }
  const std::string security = envOr("RIMP_DDS_SECURITY", "0");
  if (security != "0" && security != "1") {
    throw DdsError("RIMP_DDS_SECURITY='" + security + "' must be 0 or 1");
  }
  s.secure = s.profile == "secure" || security == "1";
  s.security_dir = envOr("RIMP_SECURITY_DIR", "");
  s.security_identity = envOr("RIMP_SECURITY_IDENTITY", "");
  if (s.secure && s.security_dir.empty()) {
    throw DdsError("the " + (s.profile == "secure" ? std::string("secure profile") : "RIMP_DDS_SECURITY=1") +
                   " needs RIMP_SECURITY_DIR, a folder made by deploy/security/make_pki.sh DIR");
  }
  s.profile_dir = envOr("RIMP_DDS_DIR", RIMP_DEFAULT_DDS_DIR);
  s.discovery_server = envOr("RIMP_DISCOVERY_SERVER", "");
  if (!s.discovery_server.empty() && s.discovery_server.find(':') == std::string::npos) {
    throw DdsError("RIMP_DISCOVERY_SERVER='" + s.discovery_server + "' must be IP:PORT");
  }
  const std::string mode = envOr("RIMP_CLOCK_MODE", "lockstep");
  if (mode != "lockstep" && mode != "realtime") {
    throw DdsError("RIMP_CLOCK_MODE='" + mode + "' must be lockstep or realtime");
  }
  s.lockstep = (mode == "lockstep");
  return s;
}

std::uint64_t newIncarnation() {
  auto mix = [](std::uint64_t x) {  // splitmix64 finalizer
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  };
  std::random_device device;
  std::uint64_t x = (static_cast<std::uint64_t>(device()) << 32) ^ device();
  x = mix(x ^ static_cast<std::uint64_t>(::getpid()));
  x = mix(x ^ static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count()));
  x = mix(x ^ static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()));
  return x == 0 ? 1 : x;
}

Node::Node(std::string name, DdsSettings settings, fdds::DomainParticipantListener* listener)
    : name_(std::move(name)), settings_(std::move(settings)) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // Fast DDS 2.9 ignores XML profiles unless they are loaded before any default QoS is read.
  if (factory->load_profiles() != kOk) throw DdsError("Fast DDS could not load its default profiles");
  for (const std::string& file : {std::string("qos.xml"), settings_.transportProfile() + ".xml"}) {
    const std::string path = settings_.profile_dir + "/" + file;
    if (factory->load_XML_profiles_file(path) != kOk) {
      throw DdsError("cannot load DDS profile file " + path +
                     " (set RIMP_DDS_DIR to the folder holding rimp's deploy/dds/*.xml)");
    }
  }
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile("rimp_participant", qos) != kOk) {
    throw DdsError("profile rimp_participant missing in " + settings_.profile_dir + "/" +
                   settings_.transportProfile() + ".xml");
  }
  qos.name(name_);
  if (settings_.secure) addSecurity(qos);
  if (settings_.profile == "discovery_server" && !settings_.discovery_server.empty()) {
    const auto colon = settings_.discovery_server.rfind(':');
    const std::string ip = settings_.discovery_server.substr(0, colon);
    const int port = std::atoi(settings_.discovery_server.substr(colon + 1).c_str());
    if (port <= 0 || port > 65535) throw DdsError("RIMP_DISCOVERY_SERVER has no valid port");
    eprosima::fastdds::rtps::RemoteServerAttributes server;
    eprosima::fastdds::rtps::get_server_client_default_guidPrefix(0, server.guidPrefix);
    eprosima::fastrtps::rtps::Locator_t locator;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, ip);
    locator.port = static_cast<uint32_t>(port);
    server.metatrafficUnicastLocatorList.push_back(locator);
    auto& servers = qos.wire_protocol().builtin.discovery_config.m_DiscoveryServers;
    servers.clear();
    servers.push_back(server);
  }
  discovery_ = std::make_unique<Discovery>(listener);
  participant_ = factory->create_participant(settings_.domain_id, qos, discovery_.get(),
                                             fdds::StatusMask::none());
  if (participant_ == nullptr) {
    throw DdsError("cannot create DDS participant '" + name_ + "' on domain " +
                   std::to_string(settings_.domain_id) +
                   (settings_.secure ? " (Fast DDS refused the security set-up of identity '" + identity_ +
                                           "' in " + settings_.security_dir + "; its reason is logged above)"
                                     : std::string()));
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT, nullptr);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT, nullptr);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    throw DdsError("cannot create publisher/subscriber for '" + name_ + "'");
  }
  waitset_.attach_condition(stop_guard_);
  waitset_.attach_condition(receive_guard_);
  spdlog::info("{}: DDS participant on domain {} (profile {}{}, {} state QoS), incarnation {:016x}", name_,
               settings_.domain_id, settings_.profile,
               settings_.secure ? ", DDS Security as '" + identity_ + "'" : std::string(),
               settings_.lockstep ? "lockstep" : "realtime", incarnation_);
}

Node::~Node() {
  // No receive callback from here on (one under way ends first): the rest of the tear-down,
  // the last status included, runs alone.
  if (!receive_listeners_.empty()) {
    stop_.store(true);
    std::lock_guard<std::recursive_mutex> lock(dispatch_);  // a listener's callback has ended
    for (auto& [entity, handler] : handlers_) {
      if (handler->receive) static_cast<fdds::DataReader*>(entity)->set_listener(nullptr);
    }
  }
  if (status_writer_ || raw_status_writer_) {
    setState(msg::NODE_STOPPING, "shutting down");
  }
  // Reverse tear-down: conditions, then every contained entity, then the participant.
  fdds::ConditionSeq attached;
  waitset_.get_conditions(attached);
  for (auto* c : attached) waitset_.detach_condition(*c);
  handlers_.clear();
  status_writer_.reset();
  if (participant_ != nullptr) {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    participant_ = nullptr;
  }
}

void Node::addSecurity(fdds::DomainParticipantQos& qos) {
  identity_ = securityIdentityFor(name_, settings_.security_identity);
  if (identity_.empty()) {
    throw DdsError("secure profile: no identity for node '" + name_ +
                   "'; set RIMP_SECURITY_IDENTITY to one of the folders in " + settings_.security_dir);
  }
  const SecurityFiles files = securityFiles(settings_.security_dir, identity_);
  checkSecurityFiles(files);
  // The builtin plugins of the DDS Security specification, as Fast DDS names them.
  auto& props = qos.properties().properties();
  const auto set = [&props](const std::string& name, const std::string& value) {
    props.emplace_back(name, value);
  };
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", "file://" + files.ca);
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", "file://" + files.certificate);
  set("dds.sec.auth.builtin.PKI-DH.private_key", "file://" + files.private_key);
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", "file://" + files.ca);
  set("dds.sec.access.builtin.Access-Permissions.governance", "file://" + files.governance);
  set("dds.sec.access.builtin.Access-Permissions.permissions", "file://" + files.permissions);
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

fdds::TypeSupport Node::registerType(fdds::TypeSupport type) {
  const std::string type_name = type.get_type_name();
  auto it = types_.find(type_name);
  if (it != types_.end()) {
    // The typed and the raw form (rimp/dds/raw.hpp) share a name but not a sample layout.
    const auto& have = *it->second.get();
    const auto& want = *type.get();
    if (typeid(have) != typeid(want)) {
      throw DdsError(type_name + " is already registered in its other form (typed and raw samples " +
                     "of one type cannot share a participant)");
    }
    return it->second;
  }
  // Announcing TypeObjects of types holding sequences of structs crashes peers that lack the
  // type (Fast-DDS issue 3296): never announce them.
  type->auto_fill_type_object(false);
  type->auto_fill_type_information(false);
  if (type.register_type(participant_) != kOk) throw DdsError("cannot register type " + type_name);
  types_.emplace(type_name, type);
  return type;
}

fdds::Topic* Node::topicFor(const std::string& name, fdds::TypeSupport type) {
  auto it = topics_.find(name);
  if (it != topics_.end()) return it->second;
  type = registerType(type);
  fdds::Topic* topic = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw DdsError("cannot create topic " + name);
  topics_.emplace(name, topic);
  return topic;
}

std::string Node::profileName(QosKind kind, bool writer) const {
  std::string base = std::string("rimp_") + toString(kind);
  if (kind == QosKind::State && settings_.lockstep) base += "_lockstep";
  return base + (writer ? "_writer" : "_reader");
}

fdds::DataWriter* Node::makeWriter(const std::string& topic_name, QosKind kind,
                                   fdds::TypeSupport type) {
  fdds::Topic* topic = topicFor(topic_name, type);
  fdds::DataWriterQos qos;
  const std::string profile = profileName(kind, true);
  if (publisher_->get_datawriter_qos_from_profile(profile, qos) != kOk) {
    throw DdsError("QoS profile " + profile + " missing from " + settings_.profile_dir + "/qos.xml");
  }
  fdds::DataWriter* writer = publisher_->create_datawriter(topic, qos, nullptr, fdds::StatusMask::none());
  if (writer == nullptr) {
    throw DdsError("cannot create writer on " + topic_name +
                   (settings_.secure ? ": the permissions of identity '" + identity_ + "' (" +
                                           securityFiles(settings_.security_dir, identity_).permissions +
                                           ") do not allow publishing it"
                                     : std::string()));
  }
  attach(writer, nullptr, topic_name);
  return writer;
}

fdds::DataReader* Node::makeReader(const std::string& topic_name, QosKind kind,
                                   fdds::TypeSupport type, int min_depth, bool latest_only) {
  fdds::Topic* topic = topicFor(topic_name, type);
  fdds::DataReaderQos qos;
  const std::string profile = profileName(kind, false);
  if (subscriber_->get_datareader_qos_from_profile(profile, qos) != kOk) {
    throw DdsError("QoS profile " + profile + " missing from " + settings_.profile_dir + "/qos.xml");
  }
  if (settings_.monitor && kind == QosKind::State) {
    qos.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
    qos.deadline().period = eprosima::fastrtps::c_TimeInfinite;
  }
  if (latest_only) {  // subscribeLatest(): the newest sample only, taken when wanted
    qos.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
    qos.deadline().period = eprosima::fastrtps::c_TimeInfinite;  // nobody listens for it
    qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = 1;
  }
  if (min_depth > 0 && qos.history().kind == fdds::KEEP_LAST_HISTORY_QOS && qos.history().depth < min_depth) {
    // Reader-side only (history is not part of matching): a polled reader keeps what comes in
    // between two takes.
    qos.history().depth = min_depth;
    auto& limits = qos.resource_limits();
    limits.max_samples_per_instance = std::max(limits.max_samples_per_instance, min_depth);
    // Fast DDS wants max_samples >= max_instances * max_samples_per_instance (keyed topics).
    if (limits.max_samples > 0) {
      const int instances = limits.max_instances > 0 ? limits.max_instances : 1;
      limits.max_samples = std::max(limits.max_samples, instances * limits.max_samples_per_instance);
    }
  }
  fdds::DataReader* reader = subscriber_->create_datareader(topic, qos, nullptr, fdds::StatusMask::none());
  if (reader == nullptr) {
    throw DdsError("cannot create reader on " + topic_name +
                   (settings_.secure ? ": the permissions of identity '" + identity_ + "' (" +
                                           securityFiles(settings_.security_dir, identity_).permissions +
                                           ") do not allow subscribing to it"
                                     : std::string()));
  }
  return reader;
}

void Node::attach(fdds::Entity* entity, std::function<void()> on_data, const std::string& what) {
  fdds::StatusCondition& condition = entity->get_statuscondition();
  const bool is_reader = static_cast<bool>(on_data);
  condition.set_enabled_statuses(is_reader ? readerEvents() : writerEvents());
  waitset_.attach_condition(condition);
  handlers_[entity] = std::make_unique<Handler>(Handler{std::move(on_data), what});
}

std::string Node::participantName(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const {
  return discovery_->name(prefix);
}

std::vector<RemoteWriter> Node::remoteWriters(const std::string& topic) const {
  return discovery_->writers(topic);
}

std::optional<std::vector<std::string>> Node::matchedReaderParticipants(fdds::DataWriter* writer) const {
  std::vector<fdds::InstanceHandle_t> handles;
  // Fast DDS 2.9 does not implement get_matched_subscriptions (RETCODE_UNSUPPORTED): then the
  // remote readers discovery announced on the writer's topic stand for the matched ones.
  if (writer->get_matched_subscriptions(handles) != kOk) return discovery_->readerParticipants(writer->get_topic()->get_name());
  std::vector<std::string> names;
  for (const auto& h : handles) names.push_back(participantName(eprosima::fastrtps::rtps::iHandle2GUID(h).guidPrefix));
  return names;
}

void Node::checkWriters(fdds::DataReader* reader, Handler& handler) {
  // Reading the status also resets it, which would otherwise keep waking the wait set.
  fdds::SubscriptionMatchedStatus s;
  reader->get_subscription_matched_status(s);
  const int before = handler.matched_writers;
  handler.matched_writers = s.current_count;
  // A command topic has one writer per run; a second is another controller (or an intruder)
  // whose commands would mix with the real ones. Monitoring tools only watch.
  if (settings_.monitor || !singleWriterTopic(handler.what) || s.current_count <= 1 || s.current_count <= before) {
    return;
  }
  std::string who;
  for (const auto& w : remoteWriters(handler.what)) {
    who += (who.empty() ? "" : ", ") + guidText(w.guid) + " ('" + w.participant + "')";
  }
  spdlog::error("{}: {} writers matched on {}, where a run has one: {}", name_, s.current_count, handler.what,
                who.empty() ? std::string("(not yet announced)") : who);
}

void Node::handleEvents(fdds::Entity* entity, Handler& handler) {
  const std::string& what = handler.what;
  const fdds::StatusMask changes = entity->get_status_changes();
  if (auto* reader = dynamic_cast<fdds::DataReader*>(entity)) {
    if (changes.is_active(fdds::StatusMask::subscription_matched())) checkWriters(reader, handler);
    if (changes.is_active(fdds::StatusMask::requested_deadline_missed())) {
      fdds::RequestedDeadlineMissedStatus s;
      reader->get_requested_deadline_missed_status(s);
      spdlog::warn("{}: no sample on {} within its deadline ({} missed so far)", name_, what, s.total_count);
    }
    if (changes.is_active(fdds::StatusMask::liveliness_changed())) {
      fdds::LivelinessChangedStatus s;
      reader->get_liveliness_changed_status(s);
      if (s.not_alive_count_change > 0) {
        spdlog::warn("{}: a writer of {} lost liveliness ({} alive, {} not alive)", name_, what,
                     s.alive_count, s.not_alive_count);
      }
    }
    if (changes.is_active(fdds::StatusMask::requested_incompatible_qos())) {
      fdds::RequestedIncompatibleQosStatus s;
      reader->get_requested_incompatible_qos_status(s);
      spdlog::error("{}: reader of {} is incompatible with a writer ({})", name_, what,
                    policyName(s.last_policy_id));
    }
    if (changes.is_active(fdds::StatusMask::sample_lost())) {
      fdds::SampleLostStatus s;
      reader->get_sample_lost_status(s);
      spdlog::debug("{}: {} samples lost on {}", name_, s.total_count, what);
    }
  } else if (auto* writer = dynamic_cast<fdds::DataWriter*>(entity)) {
    if (changes.is_active(fdds::StatusMask::offered_deadline_missed())) {
      fdds::OfferedDeadlineMissedStatus s;
      writer->get_offered_deadline_missed_status(s);
      spdlog::warn("{}: {} not published within its deadline ({} missed)", name_, what, s.total_count);
    }
    if (changes.is_active(fdds::StatusMask::liveliness_lost())) {
      fdds::LivelinessLostStatus s;
      writer->get_liveliness_lost_status(s);
      spdlog::warn("{}: liveliness of {} lost ({} times)", name_, what, s.total_count);
    }
    if (changes.is_active(fdds::StatusMask::offered_incompatible_qos())) {
      fdds::OfferedIncompatibleQosStatus s;
      writer->get_offered_incompatible_qos_status(s);
      spdlog::error("{}: writer of {} is incompatible with a reader ({})", name_, what,
                    policyName(s.last_policy_id));
    }
  }
}

// Runs a reader's data callback on the thread that received the sample (Fast DDS's), under the
// node's dispatch mutex. Holds its own copy of the callback: the handler map may change on the
// spin() thread meanwhile.
//
// It only tries the mutex. Fast DDS calls on_data_available holding its receiver's lock, and a
// callback on the spin() thread that creates an entity (rimp-reactive's cmd_vel writer, with
// the first action) waits for that lock under the dispatch mutex: waiting for the mutex here
// deadlocked both threads (seen: ValidationProcess.ReactiveRejectsBadSensors..., 1 in 4, and a
// run whose first action met a bundle would hang the same way). When the mutex is taken, the
// sample stays in the reader and the spin() thread takes it as soon as the callback ends.
class Node::ReceiveListener : public fdds::DataReaderListener {
 public:
  ReceiveListener(Node& node, std::function<void()> on_data) : node_(node), on_data_(std::move(on_data)) {}
  void on_data_available(fdds::DataReader*) override {
    std::unique_lock<std::recursive_mutex> lock(node_.dispatch_, std::try_to_lock);
    if (!lock.owns_lock()) {
      pending_.store(true);
      node_.receive_guard_.set_trigger_value(true);
      return;
    }
    if (node_.stop_.load()) return;  // under the mutex: ~Node waits for a callback under way
    pending_.store(false);
    on_data_();
  }
  /// On the spin() thread, under the dispatch mutex: the samples left by on_data_available.
  void takeLeft() {
    if (pending_.exchange(false)) on_data_();
  }

 private:
  Node& node_;
  std::function<void()> on_data_;
  std::atomic<bool> pending_{false};
};

void Node::deliverOnReceive(fdds::DataReader* reader) {
  const auto it = handlers_.find(reader);
  if (it == handlers_.end() || !it->second->on_data) {
    throw DdsError("deliverOnReceive: not a reader of this node's subscribe*() (" + name_ + ")");
  }
  // Samples already in: taken here, before the listener exists. Not after: taking under the
  // dispatch mutex while Fast DDS's thread holds the reader and waits for that mutex (a sample
  // arriving then) deadlocks (seen in CliAgainstSim.PubDrives...). A sample that comes between
  // this and set_listener is taken with the next one.
  {
    std::lock_guard<std::recursive_mutex> lock(dispatch_);
    it->second->on_data();
  }
  auto listener = std::make_unique<ReceiveListener>(*this, it->second->on_data);
  it->second->on_data = nullptr;  // the spin() thread no longer takes its samples
  it->second->receive = true;
  fdds::StatusMask events = readerEvents();
  events >> fdds::StatusMask::data_available();
  reader->get_statuscondition().set_enabled_statuses(events);
  if (reader->set_listener(listener.get(), fdds::StatusMask::data_available()) != kOk) {
    throw DdsError("deliverOnReceive: Fast DDS refused the listener of " + it->second->what);
  }
  receive_listeners_.push_back(std::move(listener));
}

void Node::addTimer(std::chrono::nanoseconds period, std::function<void()> callback) {
  timers_.push_back(Timer{period, std::chrono::steady_clock::now() + period, std::move(callback)});
}

void Node::requestStop() {
  stop_.store(true);
  stop_guard_.set_trigger_value(true);
}

namespace {

// spinOnce() seeing the stop. A deliverOnReceive() callback that began before it may still run
// on Fast DDS's thread, and the caller of spin() goes on to destroy what that callback uses
// (rimp-reactive: its executor, read by the step under way; a heap-use-after-free that logged
// a phase string out of freed memory). Taking the dispatch mutex waits for that callback; none
// begins after, as ReceiveListener reads stop_ under the same mutex.
bool stopped(std::recursive_mutex& dispatch) {
  std::lock_guard<std::recursive_mutex> lock(dispatch);
  return false;
}

}  // namespace

bool Node::spinOnce(std::chrono::nanoseconds timeout) {
  if (stop_.load()) return stopped(dispatch_);
  auto now = std::chrono::steady_clock::now();
  auto wake = now + timeout;
  for (const auto& t : timers_) wake = std::min(wake, t.next);
  const auto wait = std::max<std::chrono::nanoseconds>(wake - now, std::chrono::nanoseconds(0));
  fdds::ConditionSeq active;
  const auto secs = std::chrono::duration_cast<std::chrono::seconds>(wait);
  const eprosima::fastrtps::Duration_t dds_wait(static_cast<int32_t>(secs.count()),
                                                static_cast<uint32_t>((wait - secs).count()));
  waitset_.wait(active, dds_wait);
  if (stop_.load()) return stopped(dispatch_);
  if (receive_guard_.get_trigger_value()) {
    // Reset first: a sample left after this is signalled again and taken on the next turn.
    receive_guard_.set_trigger_value(false);
    std::lock_guard<std::recursive_mutex> lock(dispatch_);
    for (auto& listener : receive_listeners_) listener->takeLeft();
  }
  for (fdds::Condition* condition : active) {
    auto* status = dynamic_cast<fdds::StatusCondition*>(condition);
    if (status == nullptr) continue;
    fdds::Entity* entity = status->get_entity();
    auto it = handlers_.find(entity);
    if (it == handlers_.end()) continue;
    const fdds::StatusMask changes = entity->get_status_changes();
    if (it->second->on_data && changes.is_active(fdds::StatusMask::data_available())) {
      std::lock_guard<std::recursive_mutex> lock(dispatch_);
      it->second->on_data();
    }
    // Not under the dispatch mutex: a deliverOnReceive() reader's thread may hold the reader
    // while it waits for that mutex.
    handleEvents(entity, *it->second);
  }
  now = std::chrono::steady_clock::now();
  // The matched status may have been read (and reset) elsewhere (matchedWriters()), so the
  // command topics' writer counts are also looked at once a second.
  if (now >= next_writer_check_) {
    next_writer_check_ = now + std::chrono::seconds(1);
    for (auto& [entity, handler] : handlers_) {
      if ((!handler->on_data && !handler->receive) || !singleWriterTopic(handler->what)) continue;
      if (auto* reader = dynamic_cast<fdds::DataReader*>(entity)) checkWriters(reader, *handler);
    }
  }
  for (auto& t : timers_) {
    if (t.next <= now) {
      t.next = now + t.period;
      std::lock_guard<std::recursive_mutex> lock(dispatch_);
      t.callback();
      if (stop_.load()) return stopped(dispatch_);
    }
  }
  return stop_.load() ? stopped(dispatch_) : true;
}

void Node::spin() {
  while (spinOnce(std::chrono::milliseconds(100))) {
  }
}

void Node::enableStatus(std::chrono::milliseconds period) {
  if (status_writer_ || raw_status_writer_) return;
  const auto registered = types_.find(MessageTraits<msg::NodeStatus>::PubSubType().getName());
  if (registered != types_.end() &&
      typeid(*registered->second.get()) == typeid(RawPubSubType<msg::NodeStatus>)) {
    raw_status_writer_ = makeWriter(topics::kNodeStatus.name, topics::kNodeStatus.kind, registered->second);
  } else {
    status_writer_ = createWriter(topics::kNodeStatus);
  }
  // The heartbeat is published from this process's own loop, so a hung loop stops asserting
  // manual-by-topic liveliness while the participant (and its automatic liveliness) lives on.
  addTimer(period, [this]() { publishStatus(); });
  publishStatus();
}

void Node::setState(msg::NodeState state, const std::string& message) {
  state_ = state;
  state_message_ = message;
  if (status_writer_ || raw_status_writer_) publishStatus();
  spdlog::info("{}: {}{}{}", name_,
               state == msg::NODE_READY      ? "ready"
               : state == msg::NODE_ACTIVE   ? "active"
               : state == msg::NODE_STOPPING ? "stopping"
               : state == msg::NODE_ERROR    ? "error"
                                             : "starting",
               message.empty() ? "" : ": ", message);
}

void Node::publishStatus() {
  msg::NodeStatus status;
  status.node(name_);
  status.state(state_);
  status.heartbeat(++heartbeat_);
  status.pid(static_cast<int32_t>(::getpid()));
  status.message(state_message_);
  for (const auto& [key, count] : rejections_) {
    if (status.rejections().size() >= message_limits::kRejectionCounters) break;
    msg::RejectionCount c;
    c.topic(key.first);
    c.reason(key.second);
    c.count(count);
    status.rejections().push_back(c);
  }
  if (raw_status_writer_ != nullptr) {
    status.header().seq(++raw_status_seq_);
    status.header().stamp(simTime());
    status.header().incarnation(incarnation_);
    RawSample raw = encodeRaw(status);
    raw_status_writer_->write(&raw);
    return;
  }
  status_writer_->publish(status);
}

void Node::reject(const std::string& topic, const Rejection& rejection) {
  ++rejections_[{topic, rejection.reason}];
  const std::uint64_t events = log_limiter_.admit(topic + " " + rejection.reason);
  if (events == 0) return;
  if (events == 1) {
    spdlog::warn("{}: rejected a sample on {} ({}): {}", name_, topic, rejection.reason, rejection.message);
  } else {
    spdlog::warn("{}: rejected {} samples on {} ({}) since the last report; the latest: {}", name_, events, topic,
                 rejection.reason, rejection.message);
  }
}

void Node::warnLimited(const std::string& key, const std::string& message) {
  const std::uint64_t events = log_limiter_.admit("warn " + key);
  if (events == 0) return;
  if (events == 1) {
    spdlog::warn("{}: {}", name_, message);
  } else {
    spdlog::warn("{}: {} ({} times since the last report)", name_, message, events);
  }
}

int Node::matchedReaders(fdds::DataWriter* writer) {
  fdds::PublicationMatchedStatus s;
  writer->get_publication_matched_status(s);
  return s.current_count;
}

int Node::matchedWriters(fdds::DataReader* reader) {
  fdds::SubscriptionMatchedStatus s;
  reader->get_subscription_matched_status(s);
  return s.current_count;
}

// ---------------------------------------------------------------------------------------------

struct SignalGuard::Impl {
  sigset_t set{};
  std::thread thread;
  std::mutex mutex;
  std::function<void(int)> handler;
  std::atomic<bool> closing{false};
};

SignalGuard::SignalGuard() : impl_(std::make_unique<Impl>()) {
  sigemptyset(&impl_->set);
  sigaddset(&impl_->set, SIGINT);
  sigaddset(&impl_->set, SIGTERM);
  // Blocked here, before Fast DDS starts its threads, so every thread inherits the mask and
  // only sigwait below ever sees the signals: no async-signal-unsafe work in a handler.
  pthread_sigmask(SIG_BLOCK, &impl_->set, nullptr);
  // RIMP_STOP_WITH_PARENT=1 (deploy/run.sh and the tests set it): a SIGTERM, handled like any
  // other, when the parent dies, so a launcher killed outright leaves no process behind.
  if (const char* with_parent = std::getenv("RIMP_STOP_WITH_PARENT");
      with_parent != nullptr && std::string(with_parent) == "1") {
    const pid_t parent = getppid();
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) kill(getpid(), SIGTERM);  // it died before prctl took effect
  }
  impl_->thread = std::thread([this]() {
    for (;;) {
      int sig = 0;
      if (sigwait(&impl_->set, &sig) != 0) continue;
      if (impl_->closing.load()) return;
      const int previous = received_.exchange(sig);
      if (previous != 0) {
        // A second Ctrl-C while a clean stop hangs: leave now.
        std::_Exit(128 + sig);
      }
      std::function<void(int)> handler;
      {
        std::lock_guard<std::mutex> lock(impl_->mutex);
        handler = impl_->handler;
      }
      if (handler) handler(sig);
    }
  });
}

SignalGuard::~SignalGuard() {
  impl_->closing.store(true);
  pthread_kill(impl_->thread.native_handle(), SIGTERM);
  impl_->thread.join();
}

void SignalGuard::onSignal(std::function<void(int)> handler) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->handler = std::move(handler);
}

}  // namespace rimp::dds

// rimp topics: listens to discovery for a while and prints what is on the domain.
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/reader/ReaderDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "commands.hpp"
#include "rimp/dds/node.hpp"

namespace rimp::cli {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

struct Endpoint {
  std::string topic;
  std::string type;
  bool writer;
  std::string qos;
};

std::string guidString(const frtps::GUID_t& guid) {
  std::ostringstream out;
  out << guid;
  return out.str();
}

// Records discovery only: printing happens on the main thread after the listening window.
class DiscoveryRecorder : public fdds::DomainParticipantListener {
 public:
  void on_publisher_discovery(fdds::DomainParticipant*, frtps::WriterDiscoveryInfo&& info) override {
    record(guidString(info.info.guid()), info.status == frtps::WriterDiscoveryInfo::REMOVED_WRITER,
           Endpoint{info.info.topicName().to_string(), info.info.typeName().to_string(), true,
                    describe(info.info.m_qos.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS,
                             info.info.m_qos.m_durability.kind)});
  }
  void on_subscriber_discovery(fdds::DomainParticipant*, frtps::ReaderDiscoveryInfo&& info) override {
    record(guidString(info.info.guid()), info.status == frtps::ReaderDiscoveryInfo::REMOVED_READER,
           Endpoint{info.info.topicName().to_string(), info.info.typeName().to_string(), false,
                    describe(info.info.m_qos.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS,
                             info.info.m_qos.m_durability.kind)});
  }
  std::map<std::string, Endpoint> snapshot() {
    std::lock_guard<std::mutex> lock(mutex_);
    return endpoints_;
  }

 private:
  static std::string describe(bool reliable, fdds::DurabilityQosPolicyKind durability) {
    std::string d = durability == fdds::TRANSIENT_LOCAL_DURABILITY_QOS ? "transient-local"
                    : durability == fdds::VOLATILE_DURABILITY_QOS      ? "volatile"
                                                                       : "durable";
    return std::string(reliable ? "reliable" : "best-effort") + "/" + d;
  }
  void record(const std::string& guid, bool removed, Endpoint endpoint) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (removed) {
      endpoints_.erase(guid);
    } else {
      endpoints_[guid] = std::move(endpoint);
    }
  }
  std::mutex mutex_;
  std::map<std::string, Endpoint> endpoints_;
};

int topics(double timeout) {
  auto settings = dds::DdsSettings::fromEnvironment();
  settings.monitor = true;
  DiscoveryRecorder recorder;
  {
    dds::Node node("rimp-topics", settings, &recorder);
    const auto stop_hook = onStopSignal([&node] { node.requestStop(); });
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    while (std::chrono::steady_clock::now() < end && node.spinOnce(std::chrono::milliseconds(50))) {
    }
  }
  struct Row {
    std::string type;
    int writers = 0;
    int readers = 0;
    std::set<std::string> qos;
  };
  std::map<std::string, Row> rows;
  for (const auto& [guid, e] : recorder.snapshot()) {
    Row& row = rows[e.topic];
    row.type = e.type;
    (e.writer ? row.writers : row.readers)++;
    row.qos.insert(std::string(e.writer ? "W:" : "R:") + e.qos);
  }
  if (rows.empty()) {
    std::cout << "no topics on domain " << settings.domain_id << " (profile " << settings.profile << ")\n";
    return 0;
  }
  std::printf("%-30s %-40s %7s %7s  %s\n", "TOPIC", "TYPE", "WRITERS", "READERS", "QOS");
  for (const auto& [topic, row] : rows) {
    std::string qos;
    for (const auto& q : row.qos) qos += (qos.empty() ? "" : " ") + q;
    std::printf("%-30s %-40s %7d %7d  %s\n", topic.c_str(), row.type.c_str(), row.writers,
                row.readers, qos.c_str());
  }
  return 0;
}

}  // namespace

void addTopics(CLI::App& rimp, int& exit_code) {
  auto* sub = rimp.add_subcommand("topics", "what is on the domain: topic, type, writers, readers, QoS");
  auto timeout = std::make_shared<double>(2.0);
  sub->add_option("--timeout", *timeout, "seconds of listening to discovery")
      ->transform(app::seconds())
      ->option_text("S")
      ->capture_default_str();
  sub->callback([timeout, &exit_code] { exit_code = topics(*timeout); });
}

}  // namespace rimp::cli

// rimp record --out FILE.mcap [--duration S] [--json]: every topic of the contract into one
// MCAP file. By default each message is the serialized CDR exactly as it arrived (message
// encoding "cdr"; never decoded), and each channel's schema is the IDL of its type (encoding
// "omgidl", name rimp::msg::<Type>, the IDL files embedded at build time with their #include's
// resolved), which Foxglove and @foxglove/omgidl-serialization decode. --json keeps the older
// form: each message as the JSON of rimp::dds::toJson, schema encoding "jsonschema".
// log_time = the header's sim-time stamp, publish_time = wall time when it was received, in ns.
#include <chrono>
#include <cmath>
#include <iostream>

#include "commands.hpp"
#include "record.hpp"
#include "rimp/dds/json.hpp"
#include "rimp/dds/node.hpp"
#include "rimp/mcap/mcap.hpp"
#include "rimp/msg/idl_text.hpp"

namespace rimp::cli {
namespace {

std::uint64_t nanoseconds(double seconds) {
  if (!std::isfinite(seconds) || seconds <= 0.0) return 0;
  return static_cast<std::uint64_t>(std::llround(seconds * 1e9));
}

std::uint64_t wallNanoseconds() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

}  // namespace

int runRecord(const RecordOptions& options) {
  if (options.out.empty()) {
    std::cerr << "rimp record: where to? (usage: rimp record --out FILE.mcap [--duration S] [--json])\n";
    return 2;
  }
  std::unique_ptr<mcap::Writer> writer;
  try {
    mcap::WriterOptions mcap_options;
    mcap_options.library = "rimp record";
    // Foxglove's well-known profile for DDS-encoded recordings is "ros2"; ours are not ROS 2
    // messages, so the profile stays empty.
    writer = std::make_unique<mcap::Writer>(options.out, mcap_options);
  } catch (const mcap::McapError& e) {
    std::cerr << "rimp record: " << e.what() << "\n";
    return 2;
  }
  auto settings = dds::DdsSettings::fromEnvironment();
  settings.monitor = true;
  dds::Node node("rimp-record", settings);
  const auto stop_hook = onStopSignal([&node] { node.requestStop(); });
  std::string failure;
  std::size_t topics = 0;
  std::uint64_t malformed = 0;
  dds::forEachTopic([&](const auto& t) {
    using T = typename std::decay_t<decltype(t)>::Message;
    const std::string type = std::string("rimp::msg::") + dds::MessageTraits<T>::kName;
    const std::string dds_type = typename dds::MessageTraits<T>::PubSubType{}.getName();
    const std::map<std::string, std::string> metadata{{"dds_qos_kind", dds::toString(t.kind)},
                                                      {"dds_type", dds_type}};
    ++topics;
    if (options.json) {
      // A minimal JSON Schema per type: the fields are those of the IDL (see rimp/dds/json.hpp).
      const auto schema = writer->addSchema(type, "jsonschema", R"({"title":")" + type + R"(","type":"object"})");
      const auto channel = writer->addChannel(schema, t.name, "json", metadata);
      // Unchecked: a recording keeps what was on the wire, malformed samples included.
      node.subscribeUnchecked(t, std::function<void(const T&)>([&, channel](const T& m) {
        if (!failure.empty()) return;
        try {
          writer->write(channel, static_cast<std::uint32_t>(m.header().seq()), nanoseconds(m.header().stamp()),
                        wallNanoseconds(), dds::toJson(m).dump());
        } catch (const mcap::McapError& e) {
          failure = e.what();
          node.requestStop();
        }
      }));
      return;
    }
    const char* idl = msg::idlText(dds::MessageTraits<T>::kName);
    if (idl == nullptr) {
      // The build embeds every IDL file; a type missing from it is a build defect.
      failure = "no IDL text for " + type;
      return;
    }
    const auto schema = writer->addSchema(type, "omgidl", idl);
    const auto channel = writer->addChannel(schema, t.name, "cdr", metadata);
    // rimp-sim's samples on the topics that are parts of its SensorBundle are copies of the
    // bundle's parts (written while some tool reads them, and once a second): the bundle is
    // recorded, they are not. Other writers' samples there are kept.
    const bool part = dds::partOfSensorBundle(t.name);
    node.subscribeRaw(t, [&, channel, part](const dds::RawSample& m, const dds::fdds::SampleInfo& info) {
      if (!failure.empty()) return;
      if (part &&
          node.participantName(eprosima::fastrtps::rtps::iHandle2GUID(info.publication_handle).guidPrefix) ==
              "rimp-sim")
        return;
      // Only the header is read (log time and sequence); the bytes go to the file unchanged.
      dds::RawHeader header;
      if (!dds::peekHeader(m, header)) ++malformed;
      try {
        writer->write(channel, static_cast<std::uint32_t>(header.seq), nanoseconds(header.stamp), wallNanoseconds(),
                      m.bytes.data(), m.bytes.size());
      } catch (const mcap::McapError& e) {
        failure = e.what();
        node.requestStop();
      }
    }, std::chrono::milliseconds(20));  // one wake-up per 20 ms, not one per sample
  });
  if (!failure.empty()) {
    std::cerr << "rimp record: " << failure << "\n";
    return 1;
  }
  node.enableStatus();
  node.setState(msg::NODE_READY, "recording to " + options.out);
  std::cerr << "rimp record: " << topics << " topics to " << options.out << " ("
            << (options.json ? "JSON" : "CDR as received, omgidl schemas") << ")\n";
  const auto start = std::chrono::steady_clock::now();
  while (node.spinOnce(std::chrono::milliseconds(50))) {
    if (options.duration > 0 &&
        std::chrono::steady_clock::now() - start > std::chrono::duration<double>(options.duration))
      break;
  }
  try {
    writer->close();
  } catch (const mcap::McapError& e) {
    if (failure.empty()) failure = e.what();
  }
  if (malformed > 0) {
    std::cerr << "rimp record: " << malformed << " samples too short to hold a header (recorded as they came, log time 0)\n";
  }
  if (!failure.empty()) {
    std::cerr << "rimp record: " << failure << "\n";
    return 1;
  }
  std::cerr << "rimp record: " << writer->statistics().message_count << " messages in " << options.out << "\n";
  return 0;
}

void addRecord(CLI::App& rimp, int& exit_code) {
  auto* sub = rimp.add_subcommand(
      "record", "every topic into an MCAP file until SIGINT/SIGTERM: the CDR as it arrived, with omgidl schemas");
  auto a = std::make_shared<RecordOptions>();
  sub->add_option("--out", a->out, "the MCAP file to write")->required()->option_text("FILE.mcap");
  sub->add_option("--duration", a->duration, "stop after S seconds (default: at SIGINT/SIGTERM)")
      ->transform(app::seconds())
      ->option_text("S");
  sub->add_flag("--json", a->json, "JSON messages (rimp echo's form, jsonschema schemas) instead of the wire bytes");
  sub->callback([a, &exit_code] { exit_code = runRecord(*a); });
}

}  // namespace rimp::cli

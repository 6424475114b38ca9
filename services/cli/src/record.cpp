// rimp record --out FILE.mcap [--duration S]: every topic of the contract into one MCAP file,
// each message as the JSON of rimp::dds::toJson (message encoding "json"), log_time = the
// header's sim-time stamp, publish_time = wall time when it was received, both in ns.
#include <chrono>
#include <cmath>
#include <iostream>

#include "commands.hpp"
#include "rimp/dds/json.hpp"
#include "rimp/dds/node.hpp"
#include "rimp/mcap/mcap.hpp"

namespace rimp::cli {
namespace {

std::uint64_t nanoseconds(double seconds) {
  if (!std::isfinite(seconds) || seconds <= 0.0) return 0;
  return static_cast<std::uint64_t>(std::llround(seconds * 1e9));
}

}  // namespace

int record(const Args& args) {
  std::string out;
  double duration = -1.0;
  const char* usage = "(usage: rimp record --out FILE.mcap [--duration S])";
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--out" && i + 1 < args.size()) {
      out = args[++i];
    } else if (args[i] == "--duration" && i + 1 < args.size()) {
      if (!parseDouble("record", "--duration", args[++i], duration) || duration <= 0) {
        std::cerr << "rimp record: --duration must be a positive number of seconds\n";
        return 2;
      }
    } else {
      std::cerr << "rimp record: unknown argument '" << args[i] << "' " << usage << "\n";
      return 2;
    }
  }
  if (out.empty()) {
    std::cerr << "rimp record: where to? " << usage << "\n";
    return 2;
  }
  std::unique_ptr<mcap::Writer> writer;
  try {
    mcap::WriterOptions options;
    options.library = "rimp record";
    writer = std::make_unique<mcap::Writer>(out, options);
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
  dds::forEachTopic([&](const auto& t) {
    using T = typename std::decay_t<decltype(t)>::Message;
    const std::string type = std::string("rimp::msg::") + dds::MessageTraits<T>::kName;
    // A minimal JSON Schema per type: the fields are those of the IDL (see rimp/dds/json.hpp).
    const auto schema = writer->addSchema(type, "jsonschema",
                                          R"({"title":")" + type + R"(","type":"object"})");
    const auto channel = writer->addChannel(schema, t.name, "json",
                                            {{"dds_qos_kind", dds::toString(t.kind)}, {"dds_type", type}});
    ++topics;
    // Unchecked: a recording keeps what was on the wire, malformed samples included.
    node.subscribeUnchecked(t, std::function<void(const T&)>([&, channel](const T& m) {
      if (!failure.empty()) return;
      const auto wall = std::chrono::duration_cast<std::chrono::nanoseconds>(
          std::chrono::system_clock::now().time_since_epoch());
      try {
        writer->write(channel, static_cast<std::uint32_t>(m.header().seq()), nanoseconds(m.header().stamp()),
                      static_cast<std::uint64_t>(wall.count()), dds::toJson(m).dump());
      } catch (const mcap::McapError& e) {
        failure = e.what();
        node.requestStop();
      }
    }));
  });
  node.enableStatus();
  node.setState(msg::NODE_READY, "recording to " + out);
  std::cerr << "rimp record: " << topics << " topics to " << out << "\n";
  const auto start = std::chrono::steady_clock::now();
  while (node.spinOnce(std::chrono::milliseconds(50))) {
    if (duration > 0 && std::chrono::steady_clock::now() - start > std::chrono::duration<double>(duration)) break;
  }
  try {
    writer->close();
  } catch (const mcap::McapError& e) {
    if (failure.empty()) failure = e.what();
  }
  if (!failure.empty()) {
    std::cerr << "rimp record: " << failure << "\n";
    return 1;
  }
  std::cerr << "rimp record: " << writer->statistics().message_count << " messages in " << out << "\n";
  return 0;
}

}  // namespace rimp::cli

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

int record(const std::string& out, double duration) {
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
    node.subscribe(t, std::function<void(const T&)>([&, channel](const T& m) {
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

}  // namespace

void addRecord(CLI::App& rimp, int& exit_code) {
  auto* sub = rimp.add_subcommand("record", "every topic into an MCAP file (JSON messages) until SIGINT/SIGTERM");
  struct RecordArgs {
    std::string out;
    double duration{-1.0};
  };
  auto a = std::make_shared<RecordArgs>();
  sub->add_option("--out", a->out, "the MCAP file to write")->required()->option_text("FILE.mcap");
  sub->add_option("--duration", a->duration, "stop after S seconds (default: at SIGINT/SIGTERM)")
      ->transform(app::seconds())
      ->option_text("S");
  sub->callback([a, &exit_code] { exit_code = record(a->out, a->duration); });
}

}  // namespace rimp::cli

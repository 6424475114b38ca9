// rimp echo TOPIC: prints every message on a topic of the contract as one JSON line.
#include <chrono>
#include <iostream>

#include "commands.hpp"
#include "rimp/dds/json.hpp"
#include "rimp/dds/node.hpp"

namespace rimp::cli {

namespace {

int echo(const std::string& topic, long count, double timeout) {
  // Accept "rt/rimp/robot/state", "rimp/robot/state" and "robot/state".
  auto matches = [&](const char* name) {
    const std::string full(name);
    return topic == full || "rt/" + topic == full || "rt/rimp/" + topic == full;
  };
  auto settings = dds::DdsSettings::fromEnvironment();
  settings.monitor = true;
  dds::Node node("rimp-echo", settings);
  const auto stop_hook = onStopSignal([&node] { node.requestStop(); });
  long received = 0;
  bool found = false;
  dds::forEachTopic([&](const auto& t) {
    using T = typename std::decay_t<decltype(t)>::Message;
    if (found || !matches(t.name)) return;
    found = true;
    // Unchecked: echo shows what is on the wire, malformed samples included.
    node.subscribeUnchecked(t, std::function<void(const T&)>([&](const T& m) {
      std::cout << dds::toJson(m).dump() << "\n" << std::flush;
      if (++received == count) node.requestStop();
    }));
  });
  if (!found) {
    std::cerr << "rimp echo: '" << topic << "' is not a rimp topic; known topics:\n";
    dds::forEachTopic([](const auto& t) { std::cerr << "  " << t.name << "\n"; });
    return 2;
  }
  const auto start = std::chrono::steady_clock::now();
  while (node.spinOnce(std::chrono::milliseconds(50))) {
    if (timeout > 0 && std::chrono::steady_clock::now() - start > std::chrono::duration<double>(timeout)) break;
  }
  if (count > 0 && received < count) {
    std::cerr << "rimp echo: " << received << " of " << count << " messages before the timeout\n";
    return 1;
  }
  return 0;
}

}  // namespace

void addEcho(CLI::App& rimp, int& exit_code) {
  auto* sub = rimp.add_subcommand("echo", "messages of one topic as JSON lines");
  struct EchoArgs {
    std::string topic;
    long count{-1};
    double timeout{-1.0};
  };
  auto a = std::make_shared<EchoArgs>();
  sub->add_option("TOPIC", a->topic, "rt/rimp/robot/state, rimp/robot/state or robot/state")
      ->required()
      ->option_text("TOPIC");
  sub->add_option("--count", a->count, "stop after N messages (exit 1 if fewer before --timeout)")
      ->check(app::integer<long>(1))
      ->option_text("N");
  sub->add_option("--timeout", a->timeout, "stop after S seconds (default: never)")
      ->check(app::seconds())
      ->option_text("S");
  sub->callback([a, &exit_code] { exit_code = echo(a->topic, a->count, a->timeout); });
}

}  // namespace rimp::cli

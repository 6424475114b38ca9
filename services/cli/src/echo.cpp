// rimp echo TOPIC: prints every message on a topic of the contract as one JSON line.
#include <chrono>
#include <iostream>

#include "commands.hpp"
#include "rimp/dds/json.hpp"
#include "rimp/dds/node.hpp"

namespace rimp::cli {

int echo(const Args& args) {
  std::string topic;
  long count = -1;
  double timeout = -1.0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--count" && i + 1 < args.size()) {
      if (!parseInt("echo", "--count", args[++i], count) || count <= 0) {
        std::cerr << "rimp echo: --count must be a positive integer\n";
        return 2;
      }
    } else if (args[i] == "--timeout" && i + 1 < args.size()) {
      if (!parseDouble("echo", "--timeout", args[++i], timeout) || timeout <= 0) return 2;
    } else if (topic.empty() && args[i].rfind("--", 0) != 0) {
      topic = args[i];
    } else {
      std::cerr << "rimp echo: unknown argument '" << args[i]
                << "' (usage: rimp echo TOPIC [--count N] [--timeout S])\n";
      return 2;
    }
  }
  if (topic.empty()) {
    std::cerr << "rimp echo: which topic? (usage: rimp echo TOPIC [--count N] [--timeout S])\n";
    return 2;
  }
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

}  // namespace rimp::cli

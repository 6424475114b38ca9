// Options of `rimp bridge` (the parsed command line), so the command runs from any front end.
#pragma once

#include <string>

namespace rimp::cli {

struct BridgeOptions {
  int port{8765};                  // 0: any free port (printed on stdout)
  std::string address{"127.0.0.1"};  // loopback unless told otherwise
  std::string scenario;            // optional: regions, known obstacles and (labelled) simulation truth
};

/// Serves the Foxglove WebSocket protocol until SIGINT/SIGTERM; 0 after a clean stop, 1 on a
/// runtime failure (e.g. the port is taken), 2 on bad usage or input.
int runBridge(const BridgeOptions& options);

}  // namespace rimp::cli

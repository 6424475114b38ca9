// Options of `rimp record` (the parsed command line), so the command runs from any front end.
#pragma once

#include <string>

namespace rimp::cli {

struct RecordOptions {
  std::string out;        // FILE.mcap
  double duration{-1.0};  // [s] of wall time; <= 0: until SIGINT/SIGTERM
  bool json{false};       // JSON messages (the older form) instead of CDR as received
};

/// Records every topic until stopped; 0 success, 1 runtime failure, 2 bad usage.
int runRecord(const RecordOptions& options);

}  // namespace rimp::cli

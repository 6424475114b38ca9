#include "progress.hpp"

#include <cstdio>

namespace rimp::cli {

std::string progressLine(const ProgressState& s) {
  std::string det = "-";
  const auto it = s.target > 0 ? s.beliefs.find(s.target) : s.beliefs.end();
  if (it != s.beliefs.end()) {
    char buf[64];
    if (it->second.held) {
      std::snprintf(buf, sizeof buf, "Sigma_%d held", s.target);
    } else {
      std::snprintf(buf, sizeof buf, "det Sigma_%d %.3g", s.target, it->second.det);
    }
    det = buf;
  }
  char line[512];
  std::snprintf(line, sizeof line, "t = %7.2f s | %-28s | d_F %3ld | %-22s | replans %zu", s.sim_time,
                s.action.c_str(), s.distance, det.c_str(), s.replans);
  return line;
}

}  // namespace rimp::cli

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "commands.hpp"

namespace rimp::cli {

bool parseDouble(const std::string& command, const std::string& option, const std::string& text,
                 double& out) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno != 0 || !std::isfinite(v)) {
    std::cerr << "rimp " << command << ": " << option << " expects a finite number, got '" << text
              << "'\n";
    return false;
  }
  out = v;
  return true;
}

bool parseInt(const std::string& command, const std::string& option, const std::string& text,
              long& out) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno != 0) {
    std::cerr << "rimp " << command << ": " << option << " expects an integer, got '" << text << "'\n";
    return false;
  }
  out = v;
  return true;
}

}  // namespace rimp::cli

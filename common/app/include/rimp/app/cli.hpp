// Command-line parsing shared by every rimp executable (CLI11, header only).
//
// - --help (exit 0, stdout) lists every option; --version prints the project's one version.
// - Anything malformed gets one line on stderr, "<program>: <what was wrong> (see <program>
//   --help)", and exit 2.
// - Numbers go through the validators below, not CLI11's own conversion: CLI11 2.1 reads unsigned
//   values with strtoull in base 0, so "-1" and "99999999999999999999999" become 2^64-1 and "010"
//   is eight. integer() takes decimal digits only and checks the range in the target type;
//   number() takes finite values only. Attach them with ->transform(), not ->check(): CLI11 runs
//   a check() on a copy, so the canonical text would not reach the conversion.
#pragma once

#include <CLI/CLI.hpp>

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <string>
#include <type_traits>

#include "rimp/version.hpp"

namespace rimp::app {

/// What `--version` prints, the same for every executable of one build.
inline std::string versionString() { return std::string("rimp ") + kVersion; }

/// A strict decimal integer in [lo, hi]. The text is rewritten to its canonical form, so CLI11's
/// conversion into the option's variable reads exactly the checked value.
template <class T>
CLI::Validator integer(T lo = std::numeric_limits<T>::min(), T hi = std::numeric_limits<T>::max()) {
  static_assert(std::is_integral_v<T>);
  const std::string range = "an integer in " + std::to_string(lo) + ".." + std::to_string(hi);
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        T value{};
        const char* begin = text.data();
        const char* end = begin + text.size();
        const bool digits = !text.empty() && (std::isdigit(static_cast<unsigned char>(text[0])) ||
                                              (text[0] == '-' && text.size() > 1));
        const auto [stop, error] = std::from_chars(begin, end, value);
        const bool number_like = digits && stop == end;
        const bool negative_unsigned = std::is_unsigned_v<T> && digits && text[0] == '-';
        if (!number_like && !negative_unsigned) return "expects " + range + ", got '" + text + "'";
        if (negative_unsigned || error == std::errc::result_out_of_range || value < lo || value > hi)
          return "'" + text + "' is out of range: expects " + range;
        text = std::to_string(value);
        return {};
      },
      "", "integer");
}

/// A finite number x with lo <= x <= hi (lo < x when lo_open), e.g. number(0, 1e6, true) for a
/// positive duration. The text is rewritten with every digit kept, so the option reads the value
/// that was checked (CLI11 would accept "nan", "inf" and hex floats).
inline CLI::Validator number(double lo, double hi, bool lo_open = false) {
  auto fmt = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return std::string(buf);
  };
  const std::string range = std::string("a number ") + (lo_open ? "> " : ">= ") + fmt(lo) + " and <= " + fmt(hi);
  return CLI::Validator(
      [lo, hi, lo_open, range](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || std::isspace(static_cast<unsigned char>(text[0])) ||
            !std::isfinite(v) || errno == ERANGE) {
          return "expects " + range + ", got '" + text + "'";
        }
        if (v < lo || v > hi || (lo_open && v == lo)) return "'" + text + "' is out of range: expects " + range;
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.17g", v);
        text = buf;
        return {};
      },
      "", "number");
}

/// Upper bound for durations given in seconds: a week, far beyond any run, and far below where a
/// steady_clock time point would overflow.
inline constexpr double kMaxSeconds = 7 * 24 * 3600.0;

/// A positive duration in seconds (0 < S <= kMaxSeconds).
inline CLI::Validator seconds() { return number(0.0, kMaxSeconds, true); }

/// Sets up the program's --help and --version, and the options' layout.
inline void setup(CLI::App& app) {
  app.set_version_flag("--version", versionString(), "print the version and exit");
  app.set_help_flag("-h,--help", "print this help (every option) and exit");
  app.get_formatter()->column_width(32);
}

/// "rimp pub gripper": the program and the subcommands parsed so far, for messages.
inline std::string commandPath(const CLI::App& app) {
  std::string path = app.get_name();
  const CLI::App* at = &app;
  while (!at->get_subcommands().empty()) {
    at = at->get_subcommands().front();
    path += " " + at->get_name();
  }
  return path;
}

/// CLI11's message on one line (some of its messages carry a line break).
inline std::string oneLine(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

/// Prints what a ParseError asks for and returns the exit code: help or version (0, stdout), or
/// one line naming what was wrong (2, stderr).
inline int report(CLI::App& app, const CLI::ParseError& e) {
  if (dynamic_cast<const CLI::CallForVersion*>(&e) != nullptr) {
    std::cout << versionString() << "\n";
    return 0;
  }
  if (dynamic_cast<const CLI::CallForHelp*>(&e) != nullptr ||
      dynamic_cast<const CLI::CallForAllHelp*>(&e) != nullptr) {
    app.exit(e, std::cout, std::cerr);
    return 0;
  }
  const std::string path = commandPath(app);
  std::cerr << path << ": " << oneLine(e.what()) << " (see " << path << " --help)\n";
  return 2;
}

/// Parses argv. Returns -1 to go on, or the exit code (0 after --help/--version, 2 on bad input).
inline int parse(CLI::App& app, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return report(app, e);
  }
  return -1;
}

}  // namespace rimp::app

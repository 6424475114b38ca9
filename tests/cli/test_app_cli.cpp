// The validators every rimp command line uses (common/app): strict decimal integers checked in
// their own type, finite numbers only, and one-line messages.
#include "rimp/app/cli.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace {

// Parses `--n TEXT` into an option of type T with the validator; returns the exit code of
// rimp::app::parse (-1: accepted) and the value.
template <class T>
std::pair<int, T> parseOne(const std::string& text, CLI::Validator check) {
  CLI::App app("test", "test");
  rimp::app::setup(app);
  T value{};
  app.add_option("--n", value)->transform(check);
  const std::string arg = "--n=" + text;
  const char* argv[] = {"test", arg.c_str()};
  const int rc = rimp::app::parse(app, 2, argv);
  return {rc, value};
}

}  // namespace

TEST(AppCli, IntegersAreDecimalAndInRangeOfTheirType) {
  using U = std::uint64_t;
  EXPECT_EQ(parseOne<U>("18446744073709551615", rimp::app::integer<U>()), (std::pair<int, U>{-1, UINT64_MAX}));
  EXPECT_EQ(parseOne<U>("18446744073709551616", rimp::app::integer<U>()).first, 2);
  EXPECT_EQ(parseOne<U>("99999999999999999999999", rimp::app::integer<U>()).first, 2);
  EXPECT_EQ(parseOne<U>("-1", rimp::app::integer<U>()).first, 2);  // CLI11 alone: 2^64-1
  EXPECT_EQ(parseOne<U>("010", rimp::app::integer<U>()), (std::pair<int, U>{-1, 10}));  // CLI11 alone: 8
  EXPECT_EQ(parseOne<U>("0x10", rimp::app::integer<U>()).first, 2);
  EXPECT_EQ(parseOne<U>("1e3", rimp::app::integer<U>()).first, 2);
  EXPECT_EQ(parseOne<U>(" 5", rimp::app::integer<U>()).first, 2);
  EXPECT_EQ(parseOne<U>("", rimp::app::integer<U>()).first, 2);
  EXPECT_EQ(parseOne<std::int32_t>("4294967297", rimp::app::integer<std::int32_t>(1)).first, 2);
  EXPECT_EQ(parseOne<std::int32_t>("0", rimp::app::integer<std::int32_t>(1)).first, 2);
  EXPECT_EQ(parseOne<std::int32_t>("2147483647", rimp::app::integer<std::int32_t>(1)).second, 2147483647);
  EXPECT_EQ(parseOne<long>("-7", rimp::app::integer<long>(-10, 10)).second, -7);
}

TEST(AppCli, NumbersAreFiniteAndInRange) {
  EXPECT_EQ(parseOne<double>("0.25", rimp::app::seconds()), (std::pair<int, double>{-1, 0.25}));
  for (const char* bad : {"0", "-1", "nan", "inf", "-inf", "1e400", "1e9", "abc", "1.5s", ""}) {
    EXPECT_EQ(parseOne<double>(bad, rimp::app::seconds()).first, 2) << bad;
  }
  EXPECT_EQ(parseOne<double>("0", rimp::app::number(0, 1)).first, -1);  // closed at lo unless lo_open
  EXPECT_EQ(parseOne<double>("0.1", rimp::app::number(0, 1)).second, 0.1);
}

TEST(AppCli, HelpAndVersionExitZero) {
  for (const char* flag : {"--help", "--version"}) {
    CLI::App app("test", "test");
    rimp::app::setup(app);
    const char* argv[] = {"test", flag};
    testing::internal::CaptureStdout();
    EXPECT_EQ(rimp::app::parse(app, 2, argv), 0) << flag;
    const std::string out = testing::internal::GetCapturedStdout();
    if (std::string(flag) == "--version") {
      EXPECT_EQ(out, rimp::app::versionString() + "\n");
    }
  }
}

// Files from rimp's own MCAP writer, read by an independent implementation: Foxglove's
// @mcap/core through tools/mcap-check/check.mjs (indexed and streamed, CRCs checked). The
// counts it reports must be what was written, and a damaged file must make it fail.
//
// Needs node and tools/mcap-check/node_modules (deploy/setup.sh installs both); without them
// these tests fail and say so, rather than skip: a silent skip would hide a broken writer.
#include "rimp/mcap/mcap.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

namespace fs = std::filesystem;
namespace mc = rimp::mcap;

namespace {

const std::string kNode = RIMP_NODE;
const std::string kCheck = RIMP_MCAP_CHECK;

std::string tempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("rimp_test_mcap_check_" + std::to_string(::getpid()) + "_" + name)).string();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

struct Run {
  int exit_code{-1};
  std::string out, err;
};

/// Runs the checker on `file` (with --json when asked); the test fails, naming what is missing,
/// when node or the installed package is not there.
Run check(const std::string& file, bool json = true) {
  Run r;
  if (kNode.empty() || !fs::exists(kNode)) {
    ADD_FAILURE() << "node was not found when this build was configured (RIMP_NODE='" << kNode
                  << "'): run deploy/setup.sh, then configure again";
    return r;
  }
  const fs::path package = fs::path(kCheck).parent_path() / "node_modules" / "@mcap" / "core" / "package.json";
  if (!fs::exists(package)) {
    ADD_FAILURE() << package.string() << " is missing: install the checker with deploy/setup.sh "
                  << "(it runs `npm ci --prefix tools/mcap-check`)";
    return r;
  }
  const std::string out = tempPath("stdout.txt"), err = tempPath("stderr.txt");
  const std::string cmd = quoted(kNode) + " " + quoted(kCheck) + (json ? " --json " : " ") + quoted(file) + " >" +
                          quoted(out) + " 2>" + quoted(err);
  const int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::remove(out.c_str());
  std::remove(err.c_str());
  return r;
}

/// A file that is removed when the test ends, also when an assertion ends it early.
struct TempFile {
  std::string path;
  explicit TempFile(std::string p) : path(std::move(p)) {}
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() { std::remove(path.c_str()); }
};

/// What a test wrote, to compare with what the checker read.
struct Written {
  TempFile file;
  const std::string& path;
  mc::Statistics stats;
  std::map<std::uint16_t, std::string> topics;
  explicit Written(const std::string& name) : file(tempPath(name)), path(file.path) {}
};

/// Four channels (three schemas, one channel without a schema), `n` JSON messages round-robin
/// with log times that run slightly out of order across channels, as a recorder's do.
void writeRecording(Written& w, std::size_t n, std::size_t chunk_size) {
  mc::WriterOptions options;
  options.library = "rimp-test-check";
  options.chunk_size = chunk_size;
  mc::Writer writer(w.path, options);
  const auto state = writer.addSchema("rimp::msg::RobotState", "jsonschema", R"({"title":"rimp::msg::RobotState","type":"object"})");
  const auto belief = writer.addSchema("rimp::msg::Belief", "jsonschema", R"({"title":"rimp::msg::Belief","type":"object"})");
  const auto plan = writer.addSchema("rimp::msg::Plan", "jsonschema", R"({"title":"rimp::msg::Plan","type":"object"})");
  const std::uint16_t channels[] = {
      writer.addChannel(state, "rt/rimp/robot/state", "json", {{"dds_qos_kind", "state"}}),
      writer.addChannel(belief, "rt/rimp/belief", "json", {{"dds_qos_kind", "state"}, {"dds_type", "rimp::msg::Belief"}}),
      writer.addChannel(plan, "rt/rimp/plan", "json"),
      writer.addChannel(0, "rt/rimp/log", "json"),
  };
  w.topics = {{channels[0], "rt/rimp/robot/state"}, {channels[1], "rt/rimp/belief"}, {channels[2], "rt/rimp/plan"}, {channels[3], "rt/rimp/log"}};
  for (std::size_t i = 0; i < n; ++i) {
    const auto ch = channels[i % 4];
    // 10 ms steps, every channel a little behind the one before it.
    const std::uint64_t t = 1'000'000'000ULL + i * 10'000'000ULL - (i % 4) * 15'000'000ULL;
    const std::string data = R"({"header":{"seq":)" + std::to_string(i) + R"(,"stamp":)" + std::to_string(t / 1e9) +
                             R"(},"values":[)" + std::to_string(i * 0.5) + "," + std::to_string(i % 7) + "]}";
    writer.write(ch, static_cast<std::uint32_t>(i), t, 5'000'000'000ULL + i, data);
  }
  writer.close();
  w.stats = writer.statistics();
}

nlohmann::json parsed(const Run& r) {
  try {
    return nlohmann::json::parse(r.out);
  } catch (const nlohmann::json::exception& e) {
    ADD_FAILURE() << "the checker's --json output does not parse (" << e.what() << "):\n" << r.out << r.err;
    return nlohmann::json::object();
  }
}

/// Every count the checker printed equals what the writer wrote.
void expectCountsMatch(const Written& w, const nlohmann::json& j, bool indexed) {
  EXPECT_EQ(j.value("ok", false), true);
  EXPECT_EQ(j.value("library", std::string()), "rimp-test-check");
  EXPECT_EQ(j.value("messages", -1), static_cast<long>(w.stats.message_count));
  EXPECT_EQ(j.value("chunks", -1), static_cast<long>(w.stats.chunk_count));
  EXPECT_EQ(j.value("schemas", -1), 3);
  EXPECT_EQ(j.value("channels", -1), 4);
  if (indexed) {
    EXPECT_EQ(j.value("indexed_messages", -1L), static_cast<long>(w.stats.message_count));
  } else {
    EXPECT_TRUE(j.at("indexed_messages").is_null()) << "unchunked messages cannot be reached through indexes";
  }
  EXPECT_EQ(j.value("start_ns", std::string()), std::to_string(w.stats.message_start_time));
  EXPECT_EQ(j.value("end_ns", std::string()), std::to_string(w.stats.message_end_time));
  EXPECT_EQ(j.at("schema_encodings"), nlohmann::json::array({"jsonschema"}));
  EXPECT_EQ(j.at("message_encodings"), nlohmann::json::array({"json"}));
  EXPECT_EQ(j.value("data_section_crc", false), true);
  EXPECT_EQ(j.value("summary_crc", false), true);
  ASSERT_EQ(j.at("per_channel").size(), w.topics.size());
  for (const auto& c : j.at("per_channel")) {
    const auto id = c.at("id").get<std::uint16_t>();
    SCOPED_TRACE("channel " + std::to_string(id));
    EXPECT_EQ(c.at("topic").get<std::string>(), w.topics.at(id));
    EXPECT_EQ(c.at("messages").get<std::uint64_t>(), w.stats.channel_message_counts.at(id));
    if (indexed) {
      EXPECT_EQ(c.at("indexed_messages").get<std::uint64_t>(), w.stats.channel_message_counts.at(id));
    }
    EXPECT_EQ(c.at("message_encoding").get<std::string>(), "json");
    EXPECT_EQ(c.at("schema_encoding").get<std::string>(), id == 3 ? "" : "jsonschema");
  }
}

/// Offset of the first byte of the first chunk's records (after its fixed fields).
std::size_t firstChunkRecords(const std::string& b) {
  std::size_t pos = 8;
  while (pos + 9 <= b.size()) {
    std::uint64_t length = 0;
    for (int i = 0; i < 8; ++i) length |= static_cast<std::uint64_t>(static_cast<unsigned char>(b[pos + 1 + i])) << (8 * i);
    if (static_cast<unsigned char>(b[pos]) == 0x06) return pos + 9 + 8 + 8 + 8 + 4 + 4 + 8;
    pos += 9 + length;
  }
  return 0;
}

}  // namespace

TEST(McapCheck, ManyChunksAreReadBackByMcapCoreWithTheCountsWritten) {
  Written w("chunks.mcap");
  writeRecording(w, 3000, 4096);
  ASSERT_GT(w.stats.chunk_count, 10U) << "the file should span many chunks";
  const auto r = check(w.path);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  expectCountsMatch(w, parsed(r), true);
}

TEST(McapCheck, DefaultChunkSizeAsRimpRecordWritesIt) {
  Written w("default.mcap");
  writeRecording(w, 20000, mc::WriterOptions{}.chunk_size);
  ASSERT_GT(w.stats.chunk_count, 1U);
  const auto r = check(w.path);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  expectCountsMatch(w, parsed(r), true);
}

TEST(McapCheck, UnchunkedFileIsReadFrontToBack) {
  Written w("unchunked.mcap");
  writeRecording(w, 200, 0);
  ASSERT_EQ(w.stats.chunk_count, 0U);
  const auto r = check(w.path);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  expectCountsMatch(w, parsed(r), false);
}

TEST(McapCheck, HumanReadableReportNamesTopicsAndCounts) {
  Written w("text.mcap");
  writeRecording(w, 400, 4096);
  const auto r = check(w.path, false);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find(": OK (read with @mcap/core"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("400 messages in " + std::to_string(w.stats.chunk_count) + " chunks"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("     100  rt/rimp/robot/state"), std::string::npos) << r.out;
}

TEST(McapCheck, AByteFlippedInsideAChunkFailsTheCheck) {
  Written w("flip.mcap");
  writeRecording(w, 3000, 4096);
  std::string b = slurp(w.path);
  const std::size_t records = firstChunkRecords(b);
  ASSERT_GT(records, 0U) << "no chunk found";
  // Inside the first message's JSON data (record header 9 + fixed fields 22 bytes before it).
  b[records + 40] = static_cast<char>(b[records + 40] ^ 0x20);
  const TempFile bad(tempPath("flipped.mcap"));
  std::ofstream(bad.path, std::ios::binary) << b;
  const auto r = check(bad.path);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("FAILED"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("chunk CRC"), std::string::npos) << r.err;
}

TEST(McapCheck, AByteFlippedInTheSummaryFailsTheIndexedRead) {
  Written w("summary.mcap");
  writeRecording(w, 3000, 4096);
  std::string b = slurp(w.path);
  // The summary starts where the footer says; its first record is a Schema: flip a byte of the
  // schema's name, so every record length stays intact and only the summary CRC can tell.
  const std::size_t footer = b.size() - 8 - 29;
  std::uint64_t summary_start = 0;
  for (int i = 0; i < 8; ++i) summary_start |= static_cast<std::uint64_t>(static_cast<unsigned char>(b[footer + 9 + i])) << (8 * i);
  ASSERT_EQ(static_cast<unsigned char>(b[summary_start]), 0x03) << "the summary should open with a Schema";
  b[summary_start + 9 + 2 + 4] = static_cast<char>(b[summary_start + 9 + 2 + 4] ^ 0x01);
  const TempFile bad(tempPath("summary_flipped.mcap"));
  std::ofstream(bad.path, std::ios::binary) << b;
  const auto r = check(bad.path);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("indexed read: Incorrect summary CRC"), std::string::npos) << r.err;
}

TEST(McapCheck, ATruncatedFileFailsTheCheck) {
  Written w("cut.mcap");
  writeRecording(w, 3000, 4096);
  const std::string b = slurp(w.path);
  const TempFile bad(tempPath("cut_short.mcap"));
  std::ofstream(bad.path, std::ios::binary) << b.substr(0, b.size() / 2);
  const auto r = check(bad.path);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
}

TEST(McapCheck, AMissingFileIsAUsageError) {
  const auto r = check(tempPath("does_not_exist.mcap"));
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("cannot read"), std::string::npos) << r.err;
}

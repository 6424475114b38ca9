// rimp::mcap: what the writer puts on disk follows the MCAP specification byte for byte, the
// reader gets back exactly what was written, and damaged files are refused with a clear reason.
#include "rimp/mcap/mcap.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace mc = rimp::mcap;

namespace {

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("rimp_test_mcap_" + std::to_string(::getpid()) + "_" + name)).string();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::uint64_t le64(const std::string& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(b[at + i])) << (8 * i);
  return v;
}
std::uint32_t le32(const std::string& b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + i])) << (8 * i);
  return v;
}

/// Two channels, one schema, messages out of log-time order. chunk_size 0: no chunks.
std::string writeSample(const std::string& name, std::size_t chunk_size = 0) {
  const std::string path = tempPath(name);
  mc::WriterOptions options;
  options.library = "rimp-test";
  options.chunk_size = chunk_size;
  mc::Writer w(path, options);
  const auto schema = w.addSchema("rimp::msg::RobotState", "jsonschema", R"({"type":"object"})");
  const auto a = w.addChannel(schema, "rt/rimp/robot/state", "json", {{"qos", "state"}});
  const auto b = w.addChannel(0, "rt/rimp/belief", "json");
  w.write(a, 1, 2'000'000'000, 10, R"({"x":1})");
  w.write(b, 1, 1'000'000'000, 11, R"({"mean":[1,2]})");
  w.write(a, 2, 3'500'000'000, 12, std::string("bin\0ary", 7));
  w.close();
  return path;
}

}  // namespace

TEST(Mcap, Crc32MatchesTheStandardCheckValue) {
  // The CRC-32/ISO-HDLC check value of "123456789".
  EXPECT_EQ(mc::crc32("123456789", 9), 0xCBF43926U);
  // Continuing a running CRC equals one pass over the whole.
  EXPECT_EQ(mc::crc32("6789", 4, mc::crc32("12345", 5)), 0xCBF43926U);
}

class McapLayout : public ::testing::TestWithParam<std::size_t> {};

TEST_P(McapLayout, RoundTripGivesBackSchemasChannelsAndMessagesInWriteOrder) {
  const auto path = writeSample("roundtrip" + std::to_string(GetParam()) + ".mcap", GetParam());
  const mc::File f = mc::readFile(path);
  EXPECT_EQ(f.library, "rimp-test");
  ASSERT_EQ(f.schemas.size(), 1U);
  EXPECT_EQ(f.schemas.at(1).name, "rimp::msg::RobotState");
  EXPECT_EQ(f.schemas.at(1).encoding, "jsonschema");
  ASSERT_EQ(f.channels.size(), 2U);
  EXPECT_EQ(f.channels.at(0).topic, "rt/rimp/robot/state");
  EXPECT_EQ(f.channels.at(0).metadata.at("qos"), "state");
  EXPECT_EQ(f.channels.at(1).schema_id, 0);
  ASSERT_EQ(f.messages.size(), 3U);
  EXPECT_EQ(f.messages[0].data, R"({"x":1})");
  EXPECT_EQ(f.messages[1].channel_id, 1);
  EXPECT_EQ(f.messages[1].log_time, 1'000'000'000U);
  EXPECT_EQ(f.messages[2].data, std::string("bin\0ary", 7));
  EXPECT_EQ(f.messages[2].sequence, 2U);
  EXPECT_EQ(f.messages[2].publish_time, 12U);
  ASSERT_TRUE(f.statistics.has_value());
  EXPECT_EQ(f.statistics->message_count, 3U);
  EXPECT_EQ(f.statistics->message_start_time, 1'000'000'000U);
  EXPECT_EQ(f.statistics->message_end_time, 3'500'000'000U);
  EXPECT_EQ(f.statistics->channel_message_counts.at(0), 2U);
  EXPECT_EQ(f.statistics->channel_message_counts.at(1), 1U);
  // chunk_size 1 puts every message in a chunk of its own; the default one chunk for all.
  EXPECT_EQ(f.statistics->chunk_count, GetParam() == 0 ? 0U : GetParam() == 1 ? 3U : 1U);
  std::remove(path.c_str());
}

// Unchunked, one chunk per message, and the default chunk size.
INSTANTIATE_TEST_SUITE_P(Chunking, McapLayout, ::testing::Values(std::size_t{0}, std::size_t{1}, std::size_t{256 * 1024}));

TEST(Mcap, ChunkIndexesAndMessageIndexesPointAtTheirRecords) {
  const auto path = writeSample("indexed.mcap", 1);
  const std::string b = slurp(path);
  const std::size_t footer = b.size() - 8 - 29;
  const std::uint64_t summary_offset_start = le64(b, footer + 17);
  // Find the Chunk Index group through the summary offsets.
  std::uint64_t group_start = 0, group_length = 0;
  for (std::size_t pos = summary_offset_start; pos < footer; pos += 9 + le64(b, pos + 1)) {
    if (static_cast<unsigned char>(b[pos + 9]) == 0x08) {
      group_start = le64(b, pos + 10);
      group_length = le64(b, pos + 18);
    }
  }
  ASSERT_GT(group_length, 0U) << "no Chunk Index group in the summary offsets";
  int chunks = 0, indexed_messages = 0;
  for (std::size_t pos = group_start; pos < group_start + group_length; pos += 9 + le64(b, pos + 1)) {
    ASSERT_EQ(static_cast<unsigned char>(b[pos]), 0x08);
    std::size_t c = pos + 9;
    const std::uint64_t start_time = le64(b, c), end_time = le64(b, c + 8);
    const std::uint64_t chunk_offset = le64(b, c + 16), chunk_length = le64(b, c + 24);
    ASSERT_EQ(static_cast<unsigned char>(b[chunk_offset]), 0x06);
    EXPECT_EQ(chunk_length, 9 + le64(b, chunk_offset + 1));
    EXPECT_EQ(le64(b, chunk_offset + 9), start_time);
    EXPECT_EQ(le64(b, chunk_offset + 17), end_time);
    // Chunk: start, end, uncompressed_size, crc, compression "", records length, records.
    const std::size_t records = chunk_offset + 9 + 8 + 8 + 8 + 4 + 4 + 8;
    const std::uint32_t map_length = le32(b, c + 32);
    for (std::size_t m = c + 36; m < c + 36 + map_length; m += 10) {
      const std::uint64_t index_offset = le64(b, m + 2);
      ASSERT_EQ(static_cast<unsigned char>(b[index_offset]), 0x07);
      const std::uint32_t entries = le32(b, index_offset + 9 + 2);
      for (std::size_t e = index_offset + 15; e < index_offset + 15 + entries; e += 16) {
        const std::uint64_t log_time = le64(b, e), at = le64(b, e + 8);
        ASSERT_EQ(static_cast<unsigned char>(b[records + at]), 0x05);
        EXPECT_EQ(le64(b, records + at + 9 + 6), log_time);  // channel u16, sequence u32, log_time
        ++indexed_messages;
      }
    }
    ++chunks;
  }
  EXPECT_EQ(chunks, 3);
  EXPECT_EQ(indexed_messages, 3);
  std::remove(path.c_str());
}

TEST(Mcap, FileStartsWithMagicAndHeaderAndEndsWithFooterAndMagic) {
  const auto path = writeSample("bytes.mcap");
  const std::string b = slurp(path);
  ASSERT_GT(b.size(), 60U);
  const unsigned char magic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
  EXPECT_EQ(std::memcmp(b.data(), magic, 8), 0);
  EXPECT_EQ(std::memcmp(b.data() + b.size() - 8, magic, 8), 0);
  // Header: opcode 0x01, u64 length, profile "" (u32 0), library "rimp-test".
  EXPECT_EQ(static_cast<unsigned char>(b[8]), 0x01);
  EXPECT_EQ(le64(b, 9), 4U + 0U + 4U + 9U);
  EXPECT_EQ(le32(b, 17), 0U);
  EXPECT_EQ(le32(b, 21), 9U);
  EXPECT_EQ(b.substr(25, 9), "rimp-test");
  // The first data record follows the header: the Schema (opcode 0x03) with id 1.
  EXPECT_EQ(static_cast<unsigned char>(b[34]), 0x03);
  EXPECT_EQ(static_cast<unsigned char>(b[43]) | (static_cast<unsigned char>(b[44]) << 8), 1);
  // Footer: opcode 0x02, length 20, then summary_start, summary_offset_start, summary_crc.
  const std::size_t footer = b.size() - 8 - 29;
  EXPECT_EQ(static_cast<unsigned char>(b[footer]), 0x02);
  EXPECT_EQ(le64(b, footer + 1), 20U);
  const std::uint64_t summary_start = le64(b, footer + 9);
  const std::uint64_t summary_offset_start = le64(b, footer + 17);
  ASSERT_LT(summary_start, summary_offset_start);
  ASSERT_LT(summary_offset_start, footer);
  // The record just before the summary is DataEnd (0x0F, 4 bytes of CRC).
  EXPECT_EQ(static_cast<unsigned char>(b[summary_start - 13]), 0x0F);
  EXPECT_EQ(le64(b, summary_start - 12), 4U);
  // The summary begins with the repeated Schema; the summary offsets begin with 0x0E and point
  // at a group whose first record has the group's opcode.
  EXPECT_EQ(static_cast<unsigned char>(b[summary_start]), 0x03);
  EXPECT_EQ(static_cast<unsigned char>(b[summary_offset_start]), 0x0E);
  std::size_t pos = summary_offset_start;
  int groups = 0;
  while (pos < footer) {
    ASSERT_EQ(static_cast<unsigned char>(b[pos]), 0x0E);
    const auto group_op = static_cast<unsigned char>(b[pos + 9]);
    const auto group_start = le64(b, pos + 10);
    EXPECT_EQ(static_cast<unsigned char>(b[group_start]), group_op);
    pos += 9 + le64(b, pos + 1);
    ++groups;
  }
  EXPECT_EQ(groups, 3);  // schemas, channels, statistics
  // summary_crc covers the summary start up to and including summary_offset_start.
  EXPECT_EQ(le32(b, footer + 25), mc::crc32(b.data() + summary_start, footer + 25 - summary_start));
  std::remove(path.c_str());
}

TEST(Mcap, TruncatedFileIsRefusedWithAClearReason) {
  const auto path = writeSample("truncated.mcap");
  std::string b = slurp(path);
  b.resize(b.size() - 40);
  try {
    mc::readBytes(b, "cut.mcap");
    FAIL() << "a truncated file was accepted";
  } catch (const mc::McapError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.mcap"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(Mcap, TruncatedFileCanBeReadUpToItsLastCompleteRecordOnRequest) {
  const auto path = writeSample("partial.mcap");
  std::string b = slurp(path);
  // Cut inside the third message: the first two survive.
  const mc::File full = mc::readBytes(b, "full");
  std::size_t cut = b.find("bin");
  ASSERT_NE(cut, std::string::npos);
  b.resize(cut + 2);
  const mc::File f = mc::readBytes(b, "partial", true);
  EXPECT_TRUE(f.truncated);
  EXPECT_EQ(f.messages.size(), 2U);
  EXPECT_NE(f.truncation.find("declares"), std::string::npos) << f.truncation;
  EXPECT_EQ(full.messages.size(), 3U);
  std::remove(path.c_str());
}

TEST(Mcap, WrongMagicIsRefused) {
  const auto path = writeSample("magic.mcap");
  std::string b = slurp(path);
  b[1] = 'X';
  EXPECT_THROW(mc::readBytes(b, "bad"), mc::McapError);
  EXPECT_THROW(mc::readBytes("short", "short"), mc::McapError);
  std::remove(path.c_str());
}

TEST(Mcap, CorruptSummaryFailsTheCrc) {
  const auto path = writeSample("crc.mcap");
  std::string b = slurp(path);
  const std::size_t footer = b.size() - 8 - 29;
  const std::uint64_t summary_start = le64(b, footer + 9);
  // Flip a byte inside the repeated schema's name in the summary.
  b[summary_start + 9 + 2 + 4 + 3] ^= 0x20;
  try {
    mc::readBytes(b, "crc.mcap");
    FAIL() << "a corrupt summary was accepted";
  } catch (const mc::McapError& e) {
    EXPECT_NE(std::string(e.what()).find("CRC"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(Mcap, DataEndCarriesTheCrcOfEverythingBeforeIt) {
  const auto path = writeSample("datacrc.mcap");
  std::string b = slurp(path);
  const std::size_t footer = b.size() - 8 - 29;
  const std::size_t data_end = le64(b, footer + 9) - 13;
  ASSERT_EQ(static_cast<unsigned char>(b[data_end]), 0x0F);
  EXPECT_EQ(le32(b, data_end + 9), mc::crc32(b.data(), data_end));
  // One flipped bit in a message payload is caught.
  b[b.find("mean")] ^= 0x01;
  try {
    mc::readBytes(b, "flip.mcap");
    FAIL() << "a corrupt data section was accepted";
  } catch (const mc::McapError& e) {
    EXPECT_NE(std::string(e.what()).find("data section CRC"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(Mcap, RecordLengthPastTheEndIsRefusedWithItsOffset) {
  const auto path = writeSample("length.mcap");
  std::string b = slurp(path);
  // Make the first Schema claim an enormous length.
  b[34 + 8] = static_cast<char>(0x7F);
  try {
    mc::readBytes(b, "length.mcap");
    FAIL() << "an impossible record length was accepted";
  } catch (const mc::McapError& e) {
    EXPECT_NE(std::string(e.what()).find("byte 34"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Schema"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(Mcap, WriterRefusesUndeclaredChannelsAndSchemas) {
  const auto path = tempPath("refuse.mcap");
  mc::Writer w(path, {});
  EXPECT_THROW(w.addChannel(3, "t", "json"), mc::McapError);
  EXPECT_THROW(w.write(0, 1, 0, 0, "{}"), mc::McapError);
  w.close();
  EXPECT_THROW(w.addSchema("a", "jsonschema", "{}"), mc::McapError);
  EXPECT_NO_THROW(mc::readFile(path));
  std::remove(path.c_str());
}

TEST(Mcap, UnwritablePathIsAClearError) {
  try {
    mc::Writer w("/nonexistent-dir/x.mcap");
    FAIL();
  } catch (const mc::McapError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.mcap"), std::string::npos);
  }
}

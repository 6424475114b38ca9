// MCAP (https://mcap.dev/spec, major version 0) written and read by rimp itself.
//
// File layout written by Writer:
//   Magic Header [Schema Channel Message ...] DataEnd
//   Summary: Schema* Channel* Statistics   SummaryOffset* (one per group)   Footer Magic
// Every record is <opcode u8><content length u64 LE><content>; integers are little-endian,
// strings and byte arrays are prefixed with a u32 length, maps with a u32 byte length.
// With chunking on (the default), Messages go into uncompressed Chunks, each followed by its
// Message Index records, and the summary holds a Chunk Index per chunk, so indexed readers can
// seek by time and topic. Schemas and Channels stay in the data section, before any chunk that
// refers to them. The reader accepts both layouts (and uncompressed chunks from other writers).
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace rimp::mcap {

/// A file that cannot be written, or bytes that are not a well-formed MCAP file. The text
/// says which file, at which byte offset, and what was expected there.
class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The eight magic bytes that begin and end every MCAP file: 0x89 "MCAP" '0' "\r\n".
inline constexpr unsigned char kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

/// Record opcodes of the specification.
enum class Op : std::uint8_t {
  Header = 0x01,
  Footer = 0x02,
  Schema = 0x03,
  Channel = 0x04,
  Message = 0x05,
  Chunk = 0x06,
  MessageIndex = 0x07,
  ChunkIndex = 0x08,
  Attachment = 0x09,
  AttachmentIndex = 0x0A,
  Statistics = 0x0B,
  Metadata = 0x0C,
  MetadataIndex = 0x0D,
  SummaryOffset = 0x0E,
  DataEnd = 0x0F,
};

struct Schema {
  std::uint16_t id{0};  ///< > 0 (0 means "no schema" in a Channel)
  std::string name;
  std::string encoding;  ///< e.g. "jsonschema"
  std::string data;
};

struct Channel {
  std::uint16_t id{0};
  std::uint16_t schema_id{0};
  std::string topic;
  std::string message_encoding;  ///< e.g. "json"
  std::map<std::string, std::string> metadata;
};

struct Message {
  std::uint16_t channel_id{0};
  std::uint32_t sequence{0};
  std::uint64_t log_time{0};      ///< [ns]
  std::uint64_t publish_time{0};  ///< [ns]
  std::string data;
};

struct Statistics {
  std::uint64_t message_count{0};
  std::uint16_t schema_count{0};
  std::uint32_t channel_count{0};
  std::uint32_t attachment_count{0};
  std::uint32_t metadata_count{0};
  std::uint32_t chunk_count{0};
  std::uint64_t message_start_time{0};
  std::uint64_t message_end_time{0};
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct WriterOptions {
  std::string profile;             ///< Header profile ("" = none of the well-known ones)
  std::string library{"rimp"};     ///< Header library
  /// A chunk is written once its records reach this many bytes; 0 writes Messages directly into
  /// the data section (no chunks, no indexes). A killed writer loses at most one chunk.
  std::size_t chunk_size{256 * 1024};
};

/// Streams a file: records go to disk as they come (a chunk at a time), so a long recording
/// needs little memory. close() (or the destructor) writes the summary and footer; a file whose
/// writer was killed before that lacks its trailing magic, which the reader reports (or
/// tolerates, on request).
class Writer {
 public:
  /// Creates `path` and writes the magic and Header. Throws McapError when it cannot.
  explicit Writer(const std::string& path, WriterOptions options = {});
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Returns the new schema's id (1, 2, ...).
  std::uint16_t addSchema(const std::string& name, const std::string& encoding, const std::string& data);
  /// schema_id 0 = no schema; otherwise it must have been added. Returns the channel id (0, 1, ...).
  std::uint16_t addChannel(std::uint16_t schema_id, const std::string& topic,
                           const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata = {});
  /// Throws McapError for an unknown channel or after close().
  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
             std::uint64_t publish_time, const std::string& data);
  /// The same from a byte range (a raw CDR sample, without a copy into a string first).
  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
             std::uint64_t publish_time, const void* data, std::size_t size);
  /// Writes DataEnd, the summary, the summary offsets, the footer and the trailing magic.
  void close();
  bool closed() const { return file_ == nullptr; }
  const Statistics& statistics() const { return stats_; }

 private:
  struct ChunkIndex {
    std::uint64_t start_time{0}, end_time{0}, offset{0}, length{0};
    std::map<std::uint16_t, std::uint64_t> message_index_offsets;
    std::uint64_t message_index_length{0};
    std::uint64_t size{0};
  };
  void record(Op op, const std::string& content);
  void rawWrite(const void* data, std::size_t size);
  void flushChunk();

  WriterOptions options_;
  // The open chunk: its records, per-channel (log_time, offset in records), time range.
  std::string chunk_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::uint64_t chunk_start_{0}, chunk_end_{0};
  std::vector<ChunkIndex> chunks_;

  std::string path_;
  std::FILE* file_{nullptr};
  std::uint64_t offset_{0};
  std::uint32_t crc_{0};  // running CRC of the bytes written since the last reset
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  Statistics stats_;
};

/// Everything in a file, in data-section order.
struct File {
  std::string profile;
  std::string library;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::vector<Message> messages;
  std::optional<Statistics> statistics;  ///< from the summary, when present
  bool truncated{false};  ///< only with tolerate_truncation: the file ended early
  std::string truncation;  ///< what was wrong where, when truncated
};

/// Reads a whole file. Throws McapError (naming the file, byte offset and problem) for bad
/// magic, a record running past the end, a missing footer, malformed record content, a data
/// section or summary CRC mismatch, or a message on an undeclared channel. With tolerate_truncation, a file that
/// ends early (a recorder killed before close()) yields what was complete, with truncated set.
File readFile(const std::string& path, bool tolerate_truncation = false);
/// Same, from bytes in memory; `what` names them in messages.
File readBytes(const std::string& bytes, const std::string& what, bool tolerate_truncation = false);

/// What readStream saw besides the messages.
struct StreamInfo {
  std::string profile;
  std::string library;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  bool truncated{false};
  std::string truncation;
};

/// Reads a file front to back, one top-level record (at most a chunk) in memory at a time,
/// calling on_message for every message in file order; memory does not grow with the file.
/// Checks what readFile checks in the data section (record framing, chunk CRCs, the data
/// section CRC, messages on declared channels); the summary, which only repeats the data
/// section, is not read. With tolerate_truncation, a file that ends early yields what was
/// complete (truncated set) instead of an error.
StreamInfo readStream(const std::string& path, const std::function<void(const Channel&, const Message&)>& on_message,
                      bool tolerate_truncation = false);

/// CRC-32 (ISO-HDLC / zlib polynomial 0xEDB88320) as the specification requires; pass the
/// previous value to continue a running CRC.
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t previous = 0);

}  // namespace rimp::mcap

#include "rimp/mcap/mcap.hpp"

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

namespace rimp::mcap {
namespace {

std::array<std::uint32_t, 256> makeCrcTable() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1U) ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}

// Little-endian serialization of the specification's primitive types.
void putU8(std::string& out, std::uint8_t v) { out.push_back(static_cast<char>(v)); }
template <class T>
void putLe(std::string& out, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xFF));
}
void putString(std::string& out, const std::string& s) {
  putLe<std::uint32_t>(out, static_cast<std::uint32_t>(s.size()));
  out += s;
}

std::string hex(unsigned v) {
  std::ostringstream s;
  s << "0x" << std::hex << (v < 16 ? "0" : "") << v;
  return s.str();
}

/// Bounds-checked reading of one record's content; every failure names the field and offset.
class Cursor {
 public:
  Cursor(const std::string& bytes, std::size_t begin, std::size_t end, const std::string& what,
         const char* record)
      : bytes_(bytes), pos_(begin), end_(end), what_(what), record_(record) {}

  template <class T>
  T le(const char* field) {
    need(sizeof(T), field);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i)
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes_[pos_ + i])) << (8 * i);
    pos_ += sizeof(T);
    return static_cast<T>(v);
  }
  std::string str(const char* field) {
    const auto n = le<std::uint32_t>(field);
    return take(n, field);
  }
  std::string take(std::size_t n, const char* field) {
    need(n, field);
    std::string s = bytes_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::map<std::string, std::string> stringMap(const char* field) {
    const auto n = le<std::uint32_t>(field);
    need(n, field);
    Cursor inner(bytes_, pos_, pos_ + n, what_, record_);
    std::map<std::string, std::string> out;
    while (!inner.done()) {
      std::string key = inner.str(field);
      out[key] = inner.str(field);
    }
    pos_ += n;
    return out;
  }
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return end_ - pos_; }
  bool done() const { return pos_ >= end_; }
  [[noreturn]] void fail(const std::string& why) const {
    throw McapError(what_ + ": byte " + std::to_string(pos_) + ": " + record_ + " record: " + why);
  }

 private:
  void need(std::size_t n, const char* field) const {
    if (n > end_ - pos_)
      fail(std::string("field '") + field + "' needs " + std::to_string(n) + " bytes but only " +
           std::to_string(end_ - pos_) + " remain in the record");
  }
  const std::string& bytes_;
  std::size_t pos_;
  std::size_t end_;
  const std::string& what_;
  const char* record_;
};

const char* opName(std::uint8_t op) {
  switch (static_cast<Op>(op)) {
    case Op::Header: return "Header";
    case Op::Footer: return "Footer";
    case Op::Schema: return "Schema";
    case Op::Channel: return "Channel";
    case Op::Message: return "Message";
    case Op::Chunk: return "Chunk";
    case Op::MessageIndex: return "MessageIndex";
    case Op::ChunkIndex: return "ChunkIndex";
    case Op::Attachment: return "Attachment";
    case Op::AttachmentIndex: return "AttachmentIndex";
    case Op::Statistics: return "Statistics";
    case Op::Metadata: return "Metadata";
    case Op::MetadataIndex: return "MetadataIndex";
    case Op::SummaryOffset: return "SummaryOffset";
    case Op::DataEnd: return "DataEnd";
  }
  return "unknown";
}

struct Parser {
  const std::string& bytes;
  const std::string& what;
  File& file;
  bool in_summary{false};
  /// Streaming: where `bytes` starts in the file, and who gets each message (instead of
  /// file.messages).
  std::size_t base{0};
  const std::function<void(const Channel&, const Message&)>* on_message{nullptr};

  /// Parses records in [begin, end); returns the offset of the Footer record (or end).
  /// `chunk` is true inside a chunk's records, where only Schema/Channel/Message may appear.
  std::size_t records(std::size_t begin, std::size_t end, bool chunk) {
    std::size_t pos = begin;
    while (pos < end) {
      if (end - pos < 9) {
        throw McapError(what + ": byte " + std::to_string(pos) + ": truncated record header (" +
                        std::to_string(end - pos) + " of 9 bytes)");
      }
      const auto op = static_cast<std::uint8_t>(bytes[pos]);
      Cursor len(bytes, pos + 1, pos + 9, what, opName(op));
      const auto length = len.le<std::uint64_t>("record length");
      if (length > end - pos - 9) {
        throw McapError(what + ": byte " + std::to_string(pos) + ": " + opName(op) + " record (opcode " +
                        hex(op) + ") declares " + std::to_string(length) + " bytes but only " +
                        std::to_string(end - pos - 9) + " remain: the file is truncated or corrupt");
      }
      const std::size_t body = pos + 9;
      const std::size_t next = body + static_cast<std::size_t>(length);
      if (!chunk && op == static_cast<std::uint8_t>(Op::Footer)) return pos;
      Cursor c(bytes, body, next, what, opName(op));
      switch (static_cast<Op>(op)) {
        case Op::Header:
          if (pos + base != 8 || chunk) c.fail("a Header may only follow the leading magic");
          file.profile = c.str("profile");
          file.library = c.str("library");
          break;
        case Op::Schema: {
          Schema s;
          s.id = c.le<std::uint16_t>("id");
          s.name = c.str("name");
          s.encoding = c.str("encoding");
          s.data = c.str("data");
          if (s.id == 0) c.fail("schema id 0 is reserved");
          file.schemas[s.id] = std::move(s);
          break;
        }
        case Op::Channel: {
          Channel ch;
          ch.id = c.le<std::uint16_t>("id");
          ch.schema_id = c.le<std::uint16_t>("schema_id");
          ch.topic = c.str("topic");
          ch.message_encoding = c.str("message_encoding");
          ch.metadata = c.stringMap("metadata");
          if (ch.schema_id != 0 && file.schemas.count(ch.schema_id) == 0)
            c.fail("channel " + std::to_string(ch.id) + " refers to undeclared schema " + std::to_string(ch.schema_id));
          file.channels[ch.id] = std::move(ch);
          break;
        }
        case Op::Message: {
          if (in_summary) c.fail("Message records belong in the data section");
          Message m;
          m.channel_id = c.le<std::uint16_t>("channel_id");
          m.sequence = c.le<std::uint32_t>("sequence");
          m.log_time = c.le<std::uint64_t>("log_time");
          m.publish_time = c.le<std::uint64_t>("publish_time");
          m.data = c.take(c.remaining(), "data");
          if (file.channels.count(m.channel_id) == 0)
            throw McapError(what + ": byte " + std::to_string(pos) + ": Message on channel " +
                            std::to_string(m.channel_id) + ", which no Channel record declared before it");
          if (on_message != nullptr) {
            (*on_message)(file.channels.at(m.channel_id), m);
          } else {
            file.messages.push_back(std::move(m));
          }
          break;
        }
        case Op::Chunk: {
          if (chunk) c.fail("chunks do not nest");
          c.le<std::uint64_t>("message_start_time");
          c.le<std::uint64_t>("message_end_time");
          const auto uncompressed_size = c.le<std::uint64_t>("uncompressed_size");
          const auto uncompressed_crc = c.le<std::uint32_t>("uncompressed_crc");
          const std::string compression = c.str("compression");
          const auto size = c.le<std::uint64_t>("records length");
          if (!compression.empty()) c.fail("compression '" + compression + "' is not supported (only uncompressed chunks)");
          if (size > c.remaining() || size != uncompressed_size) c.fail("records length does not match the chunk");
          const std::size_t start = c.pos();
          if (uncompressed_crc != 0 && crc32(bytes.data() + start, size) != uncompressed_crc)
            c.fail("chunk CRC mismatch: the chunk is corrupt");
          records(start, start + static_cast<std::size_t>(size), true);
          break;
        }
        case Op::Statistics: {
          Statistics s;
          s.message_count = c.le<std::uint64_t>("message_count");
          s.schema_count = c.le<std::uint16_t>("schema_count");
          s.channel_count = c.le<std::uint32_t>("channel_count");
          s.attachment_count = c.le<std::uint32_t>("attachment_count");
          s.metadata_count = c.le<std::uint32_t>("metadata_count");
          s.chunk_count = c.le<std::uint32_t>("chunk_count");
          s.message_start_time = c.le<std::uint64_t>("message_start_time");
          s.message_end_time = c.le<std::uint64_t>("message_end_time");
          const auto n = c.le<std::uint32_t>("channel_message_counts");
          if (n % 10 != 0 || n > c.remaining()) c.fail("channel_message_counts has a bad length");
          for (std::uint32_t i = 0; i < n / 10; ++i) {
            const auto id = c.le<std::uint16_t>("channel_message_counts");
            s.channel_message_counts[id] = c.le<std::uint64_t>("channel_message_counts");
          }
          file.statistics = s;
          break;
        }
        case Op::DataEnd:
          if (chunk) c.fail("DataEnd inside a chunk");
          {
            const auto crc = c.le<std::uint32_t>("data_section_crc");
            if (crc != 0 && crc32(bytes.data(), pos) != crc)
              throw McapError(what + ": byte " + std::to_string(pos) +
                              ": data section CRC mismatch: the data section is corrupt");
          }
          in_summary = true;
          break;
        default:
          if (chunk && (op == static_cast<std::uint8_t>(Op::Header) || op == static_cast<std::uint8_t>(Op::DataEnd)))
            c.fail("not allowed inside a chunk");
          break;  // indexes, attachments, metadata, summary offsets, future records: skipped
      }
      pos = next;
    }
    return end;
  }
};

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t previous) {
  static const auto table = makeCrcTable();
  std::uint32_t c = previous ^ 0xFFFFFFFFU;
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) c = table[(c ^ p[i]) & 0xFFU] ^ (c >> 8);
  return c ^ 0xFFFFFFFFU;
}

// ---------------------------------------------------------------------------------------------

Writer::Writer(const std::string& path, WriterOptions options) : options_(std::move(options)), path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    throw McapError(path + ": cannot create the file: " + std::strerror(errno));
  }
  rawWrite(kMagic, sizeof(kMagic));
  std::string header;
  putString(header, options_.profile);
  putString(header, options_.library);
  record(Op::Header, header);
}

Writer::~Writer() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; close() explicitly to see the error.
  }
}

void Writer::rawWrite(const void* data, std::size_t size) {
  if (std::fwrite(data, 1, size, file_) != size) {
    throw McapError(path_ + ": write failed at byte " + std::to_string(offset_) + ": " + std::strerror(errno));
  }
  crc_ = crc32(data, size, crc_);
  offset_ += size;
}

void Writer::record(Op op, const std::string& content) {
  if (file_ == nullptr) throw McapError(path_ + ": the writer is closed");
  std::string head;
  putU8(head, static_cast<std::uint8_t>(op));
  putLe<std::uint64_t>(head, content.size());
  rawWrite(head.data(), head.size());
  rawWrite(content.data(), content.size());
}

namespace {
std::string schemaContent(const Schema& s) {
  std::string out;
  putLe<std::uint16_t>(out, s.id);
  putString(out, s.name);
  putString(out, s.encoding);
  putString(out, s.data);
  return out;
}
std::string channelContent(const Channel& ch) {
  std::string out;
  putLe<std::uint16_t>(out, ch.id);
  putLe<std::uint16_t>(out, ch.schema_id);
  putString(out, ch.topic);
  putString(out, ch.message_encoding);
  std::string map;
  for (const auto& [k, v] : ch.metadata) {
    putString(map, k);
    putString(map, v);
  }
  putString(out, map);  // a map is its u32 byte length followed by the entries
  return out;
}
}  // namespace

std::uint16_t Writer::addSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  if (schemas_.size() >= 0xFFFE) throw McapError(path_ + ": too many schemas");
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data};
  record(Op::Schema, schemaContent(s));
  schemas_.push_back(s);
  stats_.schema_count = static_cast<std::uint16_t>(schemas_.size());
  return s.id;
}

std::uint16_t Writer::addChannel(std::uint16_t schema_id, const std::string& topic,
                                 const std::string& message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  if (schema_id > schemas_.size()) {
    throw McapError(path_ + ": channel '" + topic + "' refers to schema " + std::to_string(schema_id) +
                    ", which was not added");
  }
  if (channels_.size() >= 0xFFFF) throw McapError(path_ + ": too many channels");
  Channel ch{static_cast<std::uint16_t>(channels_.size()), schema_id, topic, message_encoding, metadata};
  record(Op::Channel, channelContent(ch));
  channels_.push_back(ch);
  stats_.channel_count = static_cast<std::uint32_t>(channels_.size());
  return ch.id;
}

void Writer::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                   std::uint64_t publish_time, const std::string& data) {
  write(channel_id, sequence, log_time, publish_time, data.data(), data.size());
}

void Writer::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                   std::uint64_t publish_time, const void* data, std::size_t size) {
  if (channel_id >= channels_.size()) {
    throw McapError(path_ + ": message on channel " + std::to_string(channel_id) + ", which was not added");
  }
  if (file_ == nullptr) throw McapError(path_ + ": the writer is closed");
  // Straight into the open chunk (no intermediate copy): a recorder writes every sample.
  std::string direct;
  std::string& out = options_.chunk_size == 0 ? direct : chunk_;
  const std::size_t record_start = out.size();
  if (options_.chunk_size != 0) {
    if (chunk_.empty() || log_time < chunk_start_) chunk_start_ = log_time;
    if (chunk_.empty() || log_time > chunk_end_) chunk_end_ = log_time;
    chunk_index_[channel_id].emplace_back(log_time, record_start);
    putU8(out, static_cast<std::uint8_t>(Op::Message));
    putLe<std::uint64_t>(out, 22 + size);
  }
  putLe<std::uint16_t>(out, channel_id);
  putLe<std::uint32_t>(out, sequence);
  putLe<std::uint64_t>(out, log_time);
  putLe<std::uint64_t>(out, publish_time);
  out.append(static_cast<const char*>(data), size);  // runs to the end of the record, no length prefix
  if (options_.chunk_size == 0) {
    record(Op::Message, direct);
  } else if (chunk_.size() >= options_.chunk_size) {
    flushChunk();
  }
  if (stats_.message_count == 0 || log_time < stats_.message_start_time) stats_.message_start_time = log_time;
  if (stats_.message_count == 0 || log_time > stats_.message_end_time) stats_.message_end_time = log_time;
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
}

void Writer::flushChunk() {
  if (chunk_.empty()) return;
  ChunkIndex index;
  index.start_time = chunk_start_;
  index.end_time = chunk_end_;
  index.offset = offset_;
  index.size = chunk_.size();
  std::string c;
  putLe<std::uint64_t>(c, chunk_start_);
  putLe<std::uint64_t>(c, chunk_end_);
  putLe<std::uint64_t>(c, chunk_.size());  // uncompressed_size
  putLe<std::uint32_t>(c, crc32(chunk_.data(), chunk_.size()));
  putString(c, "");  // compression: none
  putLe<std::uint64_t>(c, chunk_.size());
  c += chunk_;
  record(Op::Chunk, c);
  index.length = offset_ - index.offset;
  // One Message Index per channel right after the chunk: (log_time, offset in the records).
  const std::uint64_t indexes_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    index.message_index_offsets[channel] = offset_;
    std::string m;
    putLe<std::uint16_t>(m, channel);
    putLe<std::uint32_t>(m, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [time, at] : entries) {
      putLe<std::uint64_t>(m, time);
      putLe<std::uint64_t>(m, at);
    }
    record(Op::MessageIndex, m);
  }
  index.message_index_length = offset_ - indexes_start;
  chunks_.push_back(std::move(index));
  ++stats_.chunk_count;
  chunk_.clear();
  chunk_index_.clear();
}

void Writer::close() {
  if (file_ == nullptr) return;
  flushChunk();
  // data_section_crc: CRC32 of every byte from the start of the file up to the DataEnd record.
  std::string data_end;
  putLe<std::uint32_t>(data_end, crc_);
  record(Op::DataEnd, data_end);

  const std::uint64_t summary_start = offset_;
  crc_ = 0;  // the summary CRC covers the summary, the summary offsets and the footer's first fields
  struct Group {
    Op op;
    std::uint64_t start;
    std::uint64_t length;
  };
  std::vector<Group> groups;
  auto group = [&](Op op, auto&& write_records) {
    const std::uint64_t start = offset_;
    write_records();
    if (offset_ > start) groups.push_back({op, start, offset_ - start});
  };
  group(Op::Schema, [&] { for (const auto& s : schemas_) record(Op::Schema, schemaContent(s)); });
  group(Op::Channel, [&] { for (const auto& ch : channels_) record(Op::Channel, channelContent(ch)); });
  group(Op::ChunkIndex, [&] {
    for (const auto& ci : chunks_) {
      std::string c;
      putLe<std::uint64_t>(c, ci.start_time);
      putLe<std::uint64_t>(c, ci.end_time);
      putLe<std::uint64_t>(c, ci.offset);
      putLe<std::uint64_t>(c, ci.length);
      std::string offsets;
      for (const auto& [channel, at] : ci.message_index_offsets) {
        putLe<std::uint16_t>(offsets, channel);
        putLe<std::uint64_t>(offsets, at);
      }
      putString(c, offsets);
      putLe<std::uint64_t>(c, ci.message_index_length);
      putString(c, "");       // compression
      putLe<std::uint64_t>(c, ci.size);  // compressed_size (= uncompressed: none)
      putLe<std::uint64_t>(c, ci.size);  // uncompressed_size
      record(Op::ChunkIndex, c);
    }
  });
  group(Op::Statistics, [&] {
    std::string s;
    putLe<std::uint64_t>(s, stats_.message_count);
    putLe<std::uint16_t>(s, stats_.schema_count);
    putLe<std::uint32_t>(s, stats_.channel_count);
    putLe<std::uint32_t>(s, stats_.attachment_count);
    putLe<std::uint32_t>(s, stats_.metadata_count);
    putLe<std::uint32_t>(s, stats_.chunk_count);
    putLe<std::uint64_t>(s, stats_.message_start_time);
    putLe<std::uint64_t>(s, stats_.message_end_time);
    std::string counts;
    for (const auto& [id, n] : stats_.channel_message_counts) {
      putLe<std::uint16_t>(counts, id);
      putLe<std::uint64_t>(counts, n);
    }
    putString(s, counts);
    record(Op::Statistics, s);
  });
  const std::uint64_t summary_offset_start = offset_;
  for (const auto& g : groups) {
    std::string so;
    putU8(so, static_cast<std::uint8_t>(g.op));
    putLe<std::uint64_t>(so, g.start);
    putLe<std::uint64_t>(so, g.length);
    record(Op::SummaryOffset, so);
  }
  // Footer: summary_start, summary_offset_start, summary_crc. The CRC runs up to and including
  // summary_offset_start, so the footer is written in two parts.
  std::string head;
  putU8(head, static_cast<std::uint8_t>(Op::Footer));
  putLe<std::uint64_t>(head, 20);
  putLe<std::uint64_t>(head, summary_start);
  putLe<std::uint64_t>(head, summary_offset_start);
  rawWrite(head.data(), head.size());
  std::string tail;
  putLe<std::uint32_t>(tail, crc_);
  rawWrite(tail.data(), tail.size());
  rawWrite(kMagic, sizeof(kMagic));
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) throw McapError(path_ + ": closing the file failed: " + std::strerror(errno));
}

// ---------------------------------------------------------------------------------------------

File readBytes(const std::string& bytes, const std::string& what, bool tolerate_truncation) {
  File file;
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 8) != 0) {
    throw McapError(what + ": not an MCAP file (the first 8 bytes are not the MCAP magic 0x89 'MCAP0' '\\r\\n')");
  }
  const std::size_t n = bytes.size();
  const bool has_trailer = n >= 8 + 9 + 20 + 8 && std::memcmp(bytes.data() + n - 8, kMagic, 8) == 0 &&
                           static_cast<std::uint8_t>(bytes[n - 8 - 29]) == static_cast<std::uint8_t>(Op::Footer);
  if (n < 9 || static_cast<std::uint8_t>(bytes[8]) != static_cast<std::uint8_t>(Op::Header)) {
    throw McapError(what + ": byte 8: expected a Header record (opcode 0x01) after the magic");
  }
  Parser parser{bytes, what, file};
  if (!has_trailer) {
    const std::string why = "the file ends without a Footer and the trailing magic (it is truncated, or its writer never closed it)";
    if (!tolerate_truncation) throw McapError(what + ": " + why);
    file.truncated = true;
    file.truncation = why;
    // Keep every complete record; stop at the first one that runs past the end.
    try {
      parser.records(8, n, false);
    } catch (const McapError& e) {
      file.truncation += std::string("; ") + e.what();
    }
    return file;
  }
  const std::size_t footer = n - 8 - 29;
  const std::size_t end = parser.records(8, n - 8, false);
  if (end != footer) {
    throw McapError(what + ": byte " + std::to_string(end) + ": the Footer record is not where the trailing magic says it should be");
  }
  Cursor c(bytes, footer + 9, footer + 29, what, "Footer");
  const auto summary_start = c.le<std::uint64_t>("summary_start");
  c.le<std::uint64_t>("summary_offset_start");
  const std::size_t crc_end = c.pos();
  const auto summary_crc = c.le<std::uint32_t>("summary_crc");
  if (summary_start > footer) {
    throw McapError(what + ": Footer: summary_start " + std::to_string(summary_start) + " lies past the footer");
  }
  if (summary_crc != 0 && summary_start != 0 &&
      crc32(bytes.data() + summary_start, crc_end - summary_start) != summary_crc) {
    throw McapError(what + ": summary CRC mismatch: the summary section is corrupt");
  }
  return file;
}

StreamInfo readStream(const std::string& path, const std::function<void(const Channel&, const Message&)>& on_message,
                      bool tolerate_truncation) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw McapError(path + ": cannot open: " + std::strerror(errno));
  auto readAt = [&](std::uint64_t at, std::size_t size, std::string& out) {
    out.resize(size);
    if (std::fseek(f.get(), static_cast<long>(at), SEEK_SET) != 0 ||
        (size > 0 && std::fread(out.data(), 1, size, f.get()) != size)) {
      throw McapError(path + ": byte " + std::to_string(at) + ": cannot read " + std::to_string(size) + " bytes");
    }
  };
  std::fseek(f.get(), 0, SEEK_END);
  const auto end = static_cast<std::uint64_t>(std::ftell(f.get()));
  std::string head;
  if (end < 8) throw McapError(path + ": not an MCAP file (shorter than the magic)");
  readAt(0, 8, head);
  if (std::memcmp(head.data(), kMagic, 8) != 0) {
    throw McapError(path + ": not an MCAP file (the first 8 bytes are not the MCAP magic 0x89 'MCAP0' '\\r\\n')");
  }
  StreamInfo info;
  bool has_trailer = false;
  if (end >= 8 + 9 + 20 + 8) {
    std::string tail;
    readAt(end - 8 - 29, 29 + 8, tail);
    has_trailer = std::memcmp(tail.data() + 29, kMagic, 8) == 0 &&
                  static_cast<std::uint8_t>(tail[0]) == static_cast<std::uint8_t>(Op::Footer);
  }
  if (!has_trailer) {
    const std::string why = "the file ends without a Footer and the trailing magic (it is truncated, or its writer never closed it)";
    if (!tolerate_truncation) throw McapError(path + ": " + why);
    info.truncated = true;
    info.truncation = why;
  }
  File file;  // schemas and channels so far; messages go to on_message
  std::uint32_t crc = crc32(head.data(), head.size());
  std::uint64_t pos = 8;
  std::string record;
  try {
    while (true) {
      if (pos == end) {
        if (!info.truncated) throw McapError(path + ": byte " + std::to_string(pos) + ": the file ends before DataEnd");
        break;
      }
      if (end - pos < 9) throw McapError(path + ": byte " + std::to_string(pos) + ": truncated record header");
      readAt(pos, 9, record);
      const auto op = static_cast<std::uint8_t>(record[0]);
      std::uint64_t length = 0;
      for (int i = 0; i < 8; ++i) length |= static_cast<std::uint64_t>(static_cast<unsigned char>(record[1 + i])) << (8 * i);
      if (length > end - pos - 9) {
        throw McapError(path + ": byte " + std::to_string(pos) + ": " + opName(op) + " record declares " +
                        std::to_string(length) + " bytes but only " + std::to_string(end - pos - 9) +
                        " remain: the file is truncated or corrupt");
      }
      if (pos == 8 && op != static_cast<std::uint8_t>(Op::Header)) {
        throw McapError(path + ": byte 8: expected a Header record (opcode 0x01) after the magic");
      }
      if (op == static_cast<std::uint8_t>(Op::DataEnd)) {
        // Everything a reader of the run needs is before it; the summary repeats it.
        std::string body;
        readAt(pos + 9, static_cast<std::size_t>(length), body);
        if (body.size() >= 4) {
          std::uint32_t want = 0;
          for (int i = 0; i < 4; ++i) want |= static_cast<std::uint32_t>(static_cast<unsigned char>(body[i])) << (8 * i);
          if (want != 0 && want != crc) {
            throw McapError(path + ": byte " + std::to_string(pos) + ": data section CRC mismatch: the data section is corrupt");
          }
        }
        break;
      }
      if (op == static_cast<std::uint8_t>(Op::Footer)) throw McapError(path + ": byte " + std::to_string(pos) + ": Footer before DataEnd");
      // One top-level record at a time (a chunk at most): memory stays flat in the file's size.
      readAt(pos, static_cast<std::size_t>(9 + length), record);
      crc = crc32(record.data(), record.size(), crc);
      const std::string what = path + " (record at byte " + std::to_string(pos) + ")";
      Parser parser{record, what, file};
      parser.base = static_cast<std::size_t>(pos);
      parser.on_message = &on_message;
      parser.records(0, record.size(), false);
      pos += 9 + length;
    }
  } catch (const McapError& e) {
    if (!info.truncated) throw;
    info.truncation += std::string("; ") + e.what();
  }
  info.profile = file.profile;
  info.library = file.library;
  info.schemas = std::move(file.schemas);
  info.channels = std::move(file.channels);
  return info;
}

File readFile(const std::string& path, bool tolerate_truncation) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw McapError(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  return readBytes(s.str(), path, tolerate_truncation);
}

}  // namespace rimp::mcap

// MCAP files: a writer for recordings and a streaming reader for replay and tests.
//
// Written from the MCAP specification (mcap.dev/spec); Debian ships no MCAP library.
// The writer puts Schema and Channel records in the data section as they are added
// and messages in uncompressed chunks (with a CRC), each chunk followed by its Message
// Index records; close() writes Data End and the summary (schemas, channels,
// statistics, chunk indexes, summary offsets) and the footer, so indexed readers
// (e.g. @mcap/core's McapIndexedReader) read it. Every chunk is flushed to the file
// when written, so after a crash the file is readable by a streaming reader up to the
// last complete chunk.
//
// The reader needs no summary: it walks the records in order, stops cleanly at the
// first incomplete or corrupt record, and says why (`stop_reason`). Chunks may be
// zstd-compressed (WriterOptions::compression; heed eval's trial logs are).
//
//   Writer w;
//   if (auto s = w.open("run.mcap"); !s) return fail(s.message());
//   auto s = w.add_schema("heed::msg::Event", "jsonschema", schema_text);
//   auto c = w.add_channel(s, "heed/Event", "json");
//   w.write(c, log_time_ns, publish_time_ns, json_text);
//   if (auto s = w.close(); !s) return fail(s.message());
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "heed/core/status.hpp"

namespace heed::mcap {

struct WriterOptions {
  std::size_t chunk_bytes = 512 * 1024;            // a chunk is written when this full
  std::int64_t chunk_duration_ns = 500'000'000;    // ... or when it spans this much log time
  std::string profile;                             // MCAP profile ("" = none)
  std::string library = "heed";                    // the writing library, in the header
  std::string compression;                         // chunk compression: "" (none) or "zstd"
  int zstd_level = 3;

  Status validate() const;
};

struct Schema {
  std::uint16_t id = 0;
  std::string name;
  std::string encoding;
  std::string data;
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;
  std::map<std::string, std::string> metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::int64_t log_time = 0;
  std::int64_t publish_time = 0;
  std::string data;
};

class Writer {
 public:
  Writer() = default;
  ~Writer();  // closes if still open (errors are lost: call close() to see them)
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  Status open(const std::filesystem::path& file, WriterOptions options = {});
  bool is_open() const { return out_.is_open(); }
  const std::filesystem::path& path() const { return path_; }

  // Ids start at 1.
  std::uint16_t add_schema(std::string name, std::string encoding, std::string data);
  std::uint16_t add_channel(std::uint16_t schema_id, std::string topic, std::string message_encoding,
                            std::map<std::string, std::string> metadata = {});
  // False when the file is not open or the channel unknown.
  [[nodiscard]] bool write(std::uint16_t channel_id, std::int64_t log_time, std::int64_t publish_time,
                           std::string_view data);
  // Writes the pending chunk now.
  void flush();
  // Writes the summary and footer and closes the file. The error if a write failed.
  Status close();

  std::int64_t message_count() const { return message_count_; }
  std::int64_t bytes_written() const { return offset_; }
  std::int64_t chunk_count() const { return static_cast<std::int64_t>(chunk_indexes_.size()); }

 private:
  struct ChunkIndex {
    std::int64_t start_time, end_time;
    std::uint64_t chunk_offset, chunk_length;
    std::map<std::uint16_t, std::uint64_t> message_index_offsets;
    std::uint64_t message_index_length;
    std::uint64_t records_size;
    std::uint64_t compressed_size;
    bool zstd;
  };
  void emit(const std::string& bytes);
  void flush_chunk();

  WriterOptions options_;
  std::filesystem::path path_;
  std::ofstream out_;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;  // running CRC state of the data section
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::map<std::uint16_t, std::uint32_t> sequence_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::string chunk_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::int64_t chunk_start_ = 0, chunk_end_ = 0;
  std::int64_t first_time_ = 0, last_time_ = 0;
  std::int64_t message_count_ = 0;
  std::vector<ChunkIndex> chunk_indexes_;
  bool failed_ = false;
};

// Streaming reader: messages in file order, chunks unpacked as they come.
class Reader {
 public:
  Status open(const std::filesystem::path& file);
  // The next message, or nullopt at the end of the data (clean or not: see below).
  std::optional<Message> next();

  const std::map<std::uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<std::uint16_t, Channel>& channels() const { return channels_; }
  // True once Data End was read (the file was closed by its writer).
  bool complete() const { return complete_; }
  // Why reading stopped before Data End ("" while reading or after a clean end).
  const std::string& stop_reason() const { return stop_reason_; }

 private:
  bool read_record(std::uint8_t& opcode, std::string& body);
  void handle(std::uint8_t opcode, std::string_view body, bool in_chunk);
  void stop(std::string reason);

  std::ifstream in_;
  std::uint64_t remaining_ = 0;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::vector<Message> pending_;
  std::size_t pending_next_ = 0;
  bool done_ = false;
  bool complete_ = false;
  std::string stop_reason_;
};

// CRC-32 (IEEE, as zlib) of `bytes`, continuing from `crc` (0 to start).
std::uint32_t crc32(std::string_view bytes, std::uint32_t crc = 0);

}  // namespace heed::mcap

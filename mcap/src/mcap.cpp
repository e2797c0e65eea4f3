// MCAP writer and streaming reader (see mcap.hpp). Little-endian throughout.
#include "heed/mcap/mcap.hpp"

#include <zstd.h>

#include <algorithm>
#include <array>

namespace heed::mcap {
namespace {

constexpr std::string_view kMagic{"\x89MCAP0\r\n", 8};

enum Op : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05,
  kChunk = 0x06, kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B,
  kSummaryOffset = 0x0E, kDataEnd = 0x0F
};

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}
constexpr auto kCrcTable = make_crc_table();

// Appends little-endian fields to a byte string.
struct Bytes {
  std::string s;
  Bytes& u8(std::uint8_t v) { s.push_back(static_cast<char>(v)); return *this; }
  template <class T> Bytes& le(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i) s.push_back(static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xff));
    return *this;
  }
  Bytes& u16(std::uint16_t v) { return le(v); }
  Bytes& u32(std::uint32_t v) { return le(v); }
  Bytes& u64(std::uint64_t v) { return le(v); }
  Bytes& str(std::string_view v) { u32(static_cast<std::uint32_t>(v.size())); s.append(v); return *this; }
  Bytes& raw(std::string_view v) { s.append(v); return *this; }
};

std::string record(std::uint8_t opcode, const std::string& body) {
  Bytes b;
  b.u8(opcode).u64(body.size()).raw(body);
  return std::move(b.s);
}

std::string schema_record(const Schema& s) {
  Bytes b;
  b.u16(s.id).str(s.name).str(s.encoding).str(s.data);
  return record(kSchema, b.s);
}

std::string channel_record(const Channel& c) {
  Bytes meta;
  for (const auto& [k, v] : c.metadata) meta.str(k).str(v);
  Bytes b;
  b.u16(c.id).u16(c.schema_id).str(c.topic).str(c.message_encoding).u32(static_cast<std::uint32_t>(meta.s.size())).raw(meta.s);
  return record(kChannel, b.s);
}

// Reads little-endian fields from a record body; `ok` turns false on overrun.
struct Cursor {
  std::string_view s;
  std::size_t at = 0;
  bool ok = true;
  bool need(std::size_t n) {
    if (!ok || s.size() - at < n) ok = false;
    return ok;
  }
  template <class T> T le() {
    if (!need(sizeof(T))) return T{};
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(s[at + i])) << (8 * i);
    at += sizeof(T);
    return static_cast<T>(v);
  }
  std::string_view bytes(std::size_t n) {
    if (!need(n)) return {};
    auto v = s.substr(at, n);
    at += n;
    return v;
  }
  std::string str() { return std::string(bytes(le<std::uint32_t>())); }
};

}  // namespace

std::uint32_t crc32(std::string_view bytes, std::uint32_t crc) {
  crc = ~crc;
  for (char ch : bytes) crc = kCrcTable[(crc ^ static_cast<unsigned char>(ch)) & 0xff] ^ (crc >> 8);
  return ~crc;
}

Status WriterOptions::validate() const {
  if (chunk_bytes < 1024) return Error{"chunk_bytes = " + std::to_string(chunk_bytes) + ": must be >= 1024"};
  if (chunk_duration_ns <= 0) return Error{"chunk_duration_ns must be > 0"};
  if (!compression.empty() && compression != "zstd")
    return Error{"compression = '" + compression + "': expected \"\" or zstd"};
  return {};
}

// --- writer ------------------------------------------------------------------------

Writer::~Writer() {
  if (out_.is_open()) (void)close();
}

Status Writer::open(const std::filesystem::path& file, WriterOptions options) {
  if (out_.is_open()) return Error{"already open: " + path_.string()};
  if (auto s = options.validate(); !s) return s;
  options_ = std::move(options);
  path_ = file;
  offset_ = 0;
  data_crc_ = 0;
  schemas_.clear();
  channels_.clear();
  sequence_.clear();
  channel_counts_.clear();
  chunk_.clear();
  chunk_index_.clear();
  chunk_start_ = chunk_end_ = first_time_ = last_time_ = 0;
  message_count_ = 0;
  chunk_indexes_.clear();
  failed_ = false;
  out_.open(file, std::ios::binary | std::ios::trunc);
  if (!out_) return Error{"cannot open " + file.string() + " for writing"};
  emit(std::string(kMagic));
  Bytes header;
  header.str(options_.profile).str(options_.library);
  emit(record(kHeader, header.s));
  out_.flush();
  return {};
}

void Writer::emit(const std::string& bytes) {
  out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out_) failed_ = true;
  offset_ += bytes.size();
  data_crc_ = crc32(bytes, data_crc_);
}

std::uint16_t Writer::add_schema(std::string name, std::string encoding, std::string data) {
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), std::move(name), std::move(encoding),
               std::move(data)};
  if (out_.is_open()) {
    emit(schema_record(s));
    out_.flush();
  }
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, std::string topic,
                                      std::string message_encoding,
                                      std::map<std::string, std::string> metadata) {
  Channel c{static_cast<std::uint16_t>(channels_.size() + 1), schema_id, std::move(topic),
                std::move(message_encoding), std::move(metadata)};
  if (out_.is_open()) {
    emit(channel_record(c));
    out_.flush();
  }
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

bool Writer::write(std::uint16_t channel_id, std::int64_t log_time, std::int64_t publish_time,
                       std::string_view data) {
  if (!out_.is_open() || channel_id == 0 || channel_id > channels_.size()) return false;
  if (chunk_.empty()) {
    chunk_start_ = chunk_end_ = log_time;
  }
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  if (message_count_ == 0) first_time_ = last_time_ = log_time;
  first_time_ = std::min(first_time_, log_time);
  last_time_ = std::max(last_time_, log_time);
  chunk_index_[channel_id].emplace_back(static_cast<std::uint64_t>(log_time), chunk_.size());
  Bytes body;
  body.u16(channel_id).u32(sequence_[channel_id]++).u64(static_cast<std::uint64_t>(log_time))
      .u64(static_cast<std::uint64_t>(publish_time)).raw(data);
  chunk_ += record(kMessage, body.s);
  ++channel_counts_[channel_id];
  ++message_count_;
  if (chunk_.size() >= options_.chunk_bytes || chunk_end_ - chunk_start_ >= options_.chunk_duration_ns)
    flush_chunk();
  return !failed_;
}

void Writer::flush() {
  if (out_.is_open()) flush_chunk();
}

void Writer::flush_chunk() {
  if (chunk_.empty()) return;
  ChunkIndex index{};
  index.start_time = chunk_start_;
  index.end_time = chunk_end_;
  index.chunk_offset = offset_;
  index.records_size = chunk_.size();
  std::string packed;
  if (options_.compression == "zstd") {
    packed.resize(ZSTD_compressBound(chunk_.size()));
    const auto n = ZSTD_compress(packed.data(), packed.size(), chunk_.data(), chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n)) {
      failed_ = true;
      packed.clear();
    } else {
      packed.resize(n);
    }
  }
  const bool compressed = !packed.empty();
  index.compressed_size = compressed ? packed.size() : chunk_.size();
  index.zstd = compressed;
  Bytes body;
  body.u64(static_cast<std::uint64_t>(chunk_start_)).u64(static_cast<std::uint64_t>(chunk_end_))
      .u64(chunk_.size()).u32(crc32(chunk_)).str(compressed ? "zstd" : "").u64(index.compressed_size)
      .raw(compressed ? packed : chunk_);
  const auto chunk_record = record(kChunk, body.s);
  index.chunk_length = chunk_record.size();
  emit(chunk_record);
  const auto index_start = offset_;
  for (auto& [channel, entries] : chunk_index_) {
    std::stable_sort(entries.begin(), entries.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    Bytes mi;
    mi.u16(channel).u32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [time, offset] : entries) mi.u64(time).u64(offset);
    index.message_index_offsets[channel] = offset_;
    emit(record(kMessageIndex, mi.s));
  }
  index.message_index_length = offset_ - index_start;
  chunk_indexes_.push_back(std::move(index));
  chunk_.clear();
  chunk_index_.clear();
  out_.flush();
}

Status Writer::close() {
  if (!out_.is_open()) return Error{"not open"};
  flush_chunk();
  Bytes data_end;
  data_end.u32(data_crc_);
  {
    const auto bytes = record(kDataEnd, data_end.s);
    out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    offset_ += bytes.size();
  }
  // The summary section, built in memory for its CRC.
  const std::uint64_t summary_start = offset_;
  std::string summary;
  Bytes offsets;
  auto group = [&](std::uint8_t opcode, const std::string& bytes) {
    if (bytes.empty()) return;
    offsets.u8(kSummaryOffset).u64(17).u8(opcode).u64(summary_start + summary.size()).u64(bytes.size());
    summary += bytes;
  };
  std::string schemas, channels, chunks;
  for (const auto& s : schemas_) schemas += schema_record(s);
  for (const auto& c : channels_) channels += channel_record(c);
  Bytes stats;
  Bytes counts;
  for (const auto& [channel, n] : channel_counts_) counts.u16(channel).u64(n);
  stats.u64(static_cast<std::uint64_t>(message_count_)).u16(static_cast<std::uint16_t>(schemas_.size()))
      .u32(static_cast<std::uint32_t>(channels_.size())).u32(0).u32(0)
      .u32(static_cast<std::uint32_t>(chunk_indexes_.size())).u64(static_cast<std::uint64_t>(first_time_))
      .u64(static_cast<std::uint64_t>(last_time_)).u32(static_cast<std::uint32_t>(counts.s.size())).raw(counts.s);
  for (const auto& ci : chunk_indexes_) {
    Bytes mio;
    for (const auto& [channel, off] : ci.message_index_offsets) mio.u16(channel).u64(off);
    Bytes b;
    b.u64(static_cast<std::uint64_t>(ci.start_time)).u64(static_cast<std::uint64_t>(ci.end_time))
        .u64(ci.chunk_offset).u64(ci.chunk_length).u32(static_cast<std::uint32_t>(mio.s.size())).raw(mio.s)
        .u64(ci.message_index_length).str(ci.zstd ? "zstd" : "").u64(ci.compressed_size).u64(ci.records_size);
    chunks += record(kChunkIndex, b.s);
  }
  group(kSchema, schemas);
  group(kChannel, channels);
  group(kStatistics, record(kStatistics, stats.s));
  group(kChunkIndex, chunks);
  const std::uint64_t summary_offset_start = summary_start + summary.size();
  summary += offsets.s;
  Bytes footer_fields;
  footer_fields.u8(kFooter).u64(20).u64(summary_start).u64(summary_offset_start);
  const auto summary_crc = crc32(footer_fields.s, crc32(summary));
  footer_fields.u32(summary_crc);
  const std::string tail = summary + footer_fields.s + std::string(kMagic);
  out_.write(tail.data(), static_cast<std::streamsize>(tail.size()));
  offset_ += tail.size();
  out_.flush();
  const bool ok = static_cast<bool>(out_) && !failed_;
  out_.close();
  if (!ok) return Error{"write to " + path_.string() + " failed"};
  return {};
}

// --- reader ------------------------------------------------------------------------

Status Reader::open(const std::filesystem::path& file) {
  in_.open(file, std::ios::binary);
  if (!in_) return Error{"cannot open " + file.string()};
  std::error_code ec;
  const auto size = std::filesystem::file_size(file, ec);
  if (ec) return Error{file.string() + ": " + ec.message()};
  std::string magic(8, '\0');
  in_.read(magic.data(), 8);
  if (!in_ || magic != kMagic) return Error{file.string() + ": not an MCAP file (bad magic)"};
  remaining_ = size - 8;
  return {};
}

void Reader::stop(std::string reason) {
  done_ = true;
  if (stop_reason_.empty()) stop_reason_ = std::move(reason);
}

bool Reader::read_record(std::uint8_t& opcode, std::string& body) {
  if (remaining_ == 0) {
    stop("file ends without Data End (truncated)");
    return false;
  }
  if (remaining_ < 9) {
    stop("truncated record header");
    return false;
  }
  char head[9];
  in_.read(head, 9);
  remaining_ -= 9;
  opcode = static_cast<std::uint8_t>(head[0]);
  std::uint64_t length = 0;
  for (int i = 0; i < 8; ++i) length |= static_cast<std::uint64_t>(static_cast<unsigned char>(head[1 + i])) << (8 * i);
  if (length > remaining_) {
    stop("truncated record (opcode " + std::to_string(opcode) + ", " + std::to_string(length) +
         " bytes, " + std::to_string(remaining_) + " left)");
    return false;
  }
  body.resize(length);
  in_.read(body.data(), static_cast<std::streamsize>(length));
  remaining_ -= length;
  if (!in_) {
    stop("read error");
    return false;
  }
  return true;
}

void Reader::handle(std::uint8_t opcode, std::string_view body, bool in_chunk) {
  Cursor c{body};
  switch (opcode) {
    case kSchema: {
      Schema s;
      s.id = c.le<std::uint16_t>();
      s.name = c.str();
      s.encoding = c.str();
      s.data = c.str();
      if (c.ok) schemas_[s.id] = std::move(s);
      break;
    }
    case kChannel: {
      Channel ch;
      ch.id = c.le<std::uint16_t>();
      ch.schema_id = c.le<std::uint16_t>();
      ch.topic = c.str();
      ch.message_encoding = c.str();
      Cursor meta{c.bytes(c.le<std::uint32_t>())};
      while (c.ok && meta.ok && meta.at < meta.s.size()) {
        auto k = meta.str();
        auto v = meta.str();
        if (meta.ok) ch.metadata[k] = v;
      }
      if (c.ok) channels_[ch.id] = std::move(ch);
      break;
    }
    case kMessage: {
      Message m;
      m.channel_id = c.le<std::uint16_t>();
      m.sequence = c.le<std::uint32_t>();
      m.log_time = static_cast<std::int64_t>(c.le<std::uint64_t>());
      m.publish_time = static_cast<std::int64_t>(c.le<std::uint64_t>());
      if (c.ok) {
        m.data = std::string(body.substr(c.at));
        pending_.push_back(std::move(m));
      }
      break;
    }
    case kChunk: {
      if (in_chunk) break;
      c.le<std::uint64_t>();
      c.le<std::uint64_t>();
      const auto uncompressed_size = c.le<std::uint64_t>();
      const auto crc = c.le<std::uint32_t>();
      const auto compression = c.str();
      auto records = c.bytes(static_cast<std::size_t>(c.le<std::uint64_t>()));
      if (!c.ok) return stop("malformed chunk");
      std::string unpacked;
      if (compression == "zstd") {
        if (uncompressed_size > (std::uint64_t{1} << 32)) return stop("zstd chunk too large");
        unpacked.resize(static_cast<std::size_t>(uncompressed_size));
        const auto n = ZSTD_decompress(unpacked.data(), unpacked.size(), records.data(), records.size());
        if (ZSTD_isError(n) || n != unpacked.size()) return stop("zstd chunk does not decompress");
        records = unpacked;
      } else if (!compression.empty()) {
        return stop("compressed chunks (" + compression + ") are not supported");
      }
      if (records.size() != uncompressed_size) return stop("chunk size mismatch");
      if (crc != 0 && crc32(records) != crc) return stop("chunk CRC mismatch");
      Cursor r{records};
      while (r.ok && r.at < records.size()) {
        const auto op = r.le<std::uint8_t>();
        const auto len = r.le<std::uint64_t>();
        const auto inner = r.bytes(static_cast<std::size_t>(len));
        if (!r.ok) return stop("malformed record inside a chunk");
        handle(op, inner, true);
      }
      break;
    }
    case kDataEnd:
      complete_ = true;
      done_ = true;
      break;
    default:
      break;  // header, indexes, attachments, metadata: not needed to replay
  }
  if (!c.ok && opcode != kMessage) stop("malformed record (opcode " + std::to_string(opcode) + ")");
}

std::optional<Message> Reader::next() {
  while (true) {
    if (pending_next_ < pending_.size()) return std::move(pending_[pending_next_++]);
    pending_.clear();
    pending_next_ = 0;
    if (done_ || !in_.is_open()) return std::nullopt;
    std::uint8_t opcode = 0;
    std::string body;
    if (!read_record(opcode, body)) continue;
    handle(opcode, body, false);
  }
}

}  // namespace heed::mcap

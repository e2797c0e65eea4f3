// MCAP: a written file reads back completely (schemas, channels, every message in
// order), and a file cut anywhere reads back up to its last complete chunk.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "heed/mcap/mcap.hpp"

using namespace heed;

namespace {

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("heed_mcap_" + std::to_string(::getpid()) + "_" + name);
}

struct Written {
  std::filesystem::path file;
  std::vector<mcap::Message> messages;
  std::int64_t chunks = 0;
};

Written write_sample(const std::string& name, int count) {
  Written w{temp_file(name), {}, 0};
  mcap::Writer writer;
  mcap::WriterOptions options;
  options.chunk_bytes = 4096;
  EXPECT_TRUE(writer.open(w.file, options).ok());
  const auto s1 = writer.add_schema("heed::msg::Event", "jsonschema", R"({"type":"object"})");
  const auto s2 = writer.add_schema("heed::msg::Clock", "jsonschema", R"({"type":"object"})");
  const auto c1 = writer.add_channel(s1, "heed/Event", "json");
  const auto c2 = writer.add_channel(s2, "heed/Clock", "json", {{"rate", "1000"}});
  for (int i = 0; i < count; ++i) {
    mcap::Message m;
    m.channel_id = i % 3 == 0 ? c1 : c2;
    m.log_time = 1'000'000'000LL + i * 1'000'000LL;
    m.publish_time = i;
    m.data = R"({"i":)" + std::to_string(i) + R"(,"pad":")" + std::string(static_cast<std::size_t>(i % 50), 'x') + "\"}";
    EXPECT_TRUE(writer.write(m.channel_id, m.log_time, m.publish_time, m.data));
    w.messages.push_back(m);
  }
  w.chunks = writer.chunk_count();
  EXPECT_TRUE(writer.close().ok());
  return w;
}

std::vector<mcap::Message> read_all(const std::filesystem::path& file, mcap::Reader& reader) {
  std::vector<mcap::Message> out;
  if (!reader.open(file).ok()) return out;
  while (auto m = reader.next()) out.push_back(std::move(*m));
  return out;
}

}  // namespace

TEST(Mcap, CrcMatchesTheStandardCheckValue) { EXPECT_EQ(mcap::crc32("123456789"), 0xCBF43926u); }

TEST(Mcap, WrittenFileReadsBackCompletely) {
  const auto w = write_sample("full.mcap", 2000);
  EXPECT_GT(w.chunks, 10);
  mcap::Reader reader;
  const auto got = read_all(w.file, reader);
  EXPECT_TRUE(reader.complete()) << reader.stop_reason();
  EXPECT_EQ(reader.stop_reason(), "");
  ASSERT_EQ(got.size(), w.messages.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].data, w.messages[i].data) << i;
    ASSERT_EQ(got[i].log_time, w.messages[i].log_time);
    ASSERT_EQ(got[i].publish_time, w.messages[i].publish_time);
    ASSERT_EQ(got[i].channel_id, w.messages[i].channel_id);
  }
  EXPECT_EQ(got[3].sequence, 1u);  // per-channel sequence numbers
  ASSERT_EQ(reader.schemas().size(), 2u);
  ASSERT_EQ(reader.channels().size(), 2u);
  EXPECT_EQ(reader.channels().at(2).topic, "heed/Clock");
  EXPECT_EQ(reader.channels().at(2).metadata.at("rate"), "1000");
  EXPECT_EQ(reader.schemas().at(1).name, "heed::msg::Event");
  // The file ends with the footer and the magic.
  std::ifstream in(w.file, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(bytes.substr(bytes.size() - 8), std::string("\x89MCAP0\r\n", 8));
  EXPECT_EQ(static_cast<unsigned char>(bytes[bytes.size() - 8 - 29]), 0x02u);  // footer opcode
  std::filesystem::remove(w.file);
}

TEST(Mcap, TruncatedFileReadsUpToTheLastCompleteChunk) {
  const auto w = write_sample("cut.mcap", 1500);
  std::ifstream in(w.file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const auto seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::size_t previous = 0;
  std::vector<std::size_t> cuts;
  for (int i = 0; i < 60; ++i) cuts.push_back(rng() % bytes.size());
  std::sort(cuts.begin(), cuts.end());
  const auto cut_file = temp_file("cut_part.mcap");
  for (const auto cut : cuts) {
    {
      std::ofstream out(cut_file, std::ios::binary | std::ios::trunc);
      out.write(bytes.data(), static_cast<std::streamsize>(cut));
    }
    mcap::Reader reader;
    const auto open_error = reader.open(cut_file);
    if (cut < 8) {
      EXPECT_FALSE(open_error.ok());
      continue;
    }
    ASSERT_TRUE(open_error.ok()) << open_error.message();
    std::vector<mcap::Message> got;
    while (auto m = reader.next()) got.push_back(std::move(*m));
    // A prefix of what was written, growing with the cut, whole chunks only.
    ASSERT_LE(got.size(), w.messages.size());
    for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i].data, w.messages[i].data) << "cut " << cut;
    EXPECT_GE(got.size(), previous) << "cut " << cut;
    previous = got.size();
    if (!reader.complete()) {
      EXPECT_NE(reader.stop_reason().find("truncated"), std::string::npos) << reader.stop_reason();
    }
  }
  // Cut inside the footer: the data section is whole, every message is there.
  {
    std::ofstream out(cut_file, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() - 5));
  }
  mcap::Reader reader;
  std::size_t n = 0;
  ASSERT_TRUE(reader.open(cut_file).ok());
  while (reader.next()) ++n;
  EXPECT_EQ(n, w.messages.size());
  EXPECT_TRUE(reader.complete());
  std::filesystem::remove(cut_file);
  std::filesystem::remove(w.file);
}

TEST(Mcap, NotAnMcapFileIsRefused) {
  const auto file = temp_file("bad.mcap");
  std::ofstream(file) << "hello, this is not mcap";
  mcap::Reader reader;
  const auto e = reader.open(file);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.message().find("bad magic"), std::string::npos);
  std::filesystem::remove(file);
}

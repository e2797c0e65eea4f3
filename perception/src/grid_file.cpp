#include "heed/perception/grid_file.hpp"

#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>
#include <vector>

namespace heed::perception {
namespace {

constexpr char kMagic[8] = {'H', 'E', 'E', 'D', 'G', 'R', 'I', 'D'};
// Sanity bounds so that a corrupt header cannot make us allocate gigabytes.
constexpr std::uint32_t kMaxText = 1u << 20;
constexpr std::size_t kMaxNodes = std::size_t{1} << 28;

class Writer {
 public:
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const char*>(p);
    data_.insert(data_.end(), c, c + n);
  }
  template <class T> void value(T v) { bytes(&v, sizeof v); }
  void text(const std::string& s) {
    value(static_cast<std::uint32_t>(s.size()));
    bytes(s.data(), s.size());
  }
  std::vector<char>& data() { return data_; }

 private:
  std::vector<char> data_;
};

class Reader {
 public:
  explicit Reader(const std::vector<char>& data) : data_(data) {}
  bool bytes(void* p, std::size_t n) {
    if (n > data_.size() - pos_) return false;
    std::memcpy(p, data_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  template <class T> bool value(T& v) { return bytes(&v, sizeof v); }
  bool text(std::string& s) {
    std::uint32_t n = 0;
    if (!value(n) || n > kMaxText || n > data_.size() - pos_) return false;
    s.assign(data_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  std::size_t position() const { return pos_; }

 private:
  const std::vector<char>& data_;
  std::size_t pos_ = 0;
};

// The first line on which two "key=value" texts differ, for the Stale message.
std::string first_difference(const std::string& stored, const std::string& expected) {
  std::istringstream a(stored), b(expected);
  std::string la, lb;
  while (true) {
    const bool ha = static_cast<bool>(std::getline(a, la));
    const bool hb = static_cast<bool>(std::getline(b, lb));
    if (!ha && !hb) return "(no line differs)";
    if (la != lb || ha != hb)
      return "file has '" + (ha ? la : std::string("<nothing>")) + "', now '" +
             (hb ? lb : std::string("<nothing>")) + "'";
  }
}

}  // namespace

const char* to_string(GridFileStatus status) {
  switch (status) {
    case GridFileStatus::Ok: return "ok";
    case GridFileStatus::Missing: return "missing";
    case GridFileStatus::Corrupt: return "corrupt";
    case GridFileStatus::WrongVersion: return "wrong version";
    case GridFileStatus::WrongKind: return "wrong kind";
    case GridFileStatus::Stale: return "stale";
    case GridFileStatus::IoError: return "i/o error";
  }
  return "?";
}

std::uint64_t fnv1a(const void* data, std::size_t size, std::uint64_t seed) {
  // Eight bytes at a time where possible (a 64-bit lane variant of FNV-1a): the
  // plain byte loop is four times slower on a 2 MB grid and this is load-time cost.
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t h = seed;
  std::size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, p + i, 8);
    h = (h ^ w) * 0x100000001b3ULL;
  }
  for (; i < size; ++i) h = (h ^ p[i]) * 0x100000001b3ULL;
  return h;
}

GridFileResult write_grid_file(const std::filesystem::path& file, const std::string& kind,
                               const std::string& parameters, const Grid3& grid,
                               const std::string& metadata) {
  Writer w;
  w.bytes(kMagic, sizeof kMagic);
  w.value(kGridFormatVersion);
  w.text(kind);
  w.text(parameters);
  w.text(metadata);
  const GridSpec& s = grid.spec();
  for (int a = 0; a < 3; ++a) w.value(s.origin[a]);
  w.value(s.resolution);
  for (int a = 0; a < 3; ++a) w.value(static_cast<std::int32_t>(s.size[static_cast<std::size_t>(a)]));
  w.bytes(grid.values().data(), grid.values().size_bytes());
  const std::uint64_t sum = fnv1a(w.data().data(), w.data().size());
  w.value(sum);

  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  // Write beside and rename, so a reader never sees half a file.
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return {GridFileStatus::IoError, file.string() + ": cannot write " + tmp.string()};
    out.write(w.data().data(), static_cast<std::streamsize>(w.data().size()));
    if (!out) return {GridFileStatus::IoError, tmp.string() + ": write failed"};
  }
  std::filesystem::rename(tmp, file, ec);
  if (ec) return {GridFileStatus::IoError, file.string() + ": rename failed: " + ec.message()};
  return {};
}

GridFileResult read_grid_file(const std::filesystem::path& file, const std::string& expected_kind,
                              const std::string& expected_parameters, GridFileContents& out) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    return {GridFileStatus::Missing, name + ": no such costmap file (run `heed costmaps build`)"};
  std::ifstream in(file, std::ios::binary);
  if (!in) return {GridFileStatus::IoError, name + ": cannot open"};
  std::vector<char> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto corrupt = [&](const std::string& what) {
    return GridFileResult{GridFileStatus::Corrupt, name + ": corrupt costmap file: " + what};
  };
  if (data.size() < sizeof kMagic + 4 + 8 || std::memcmp(data.data(), kMagic, sizeof kMagic) != 0)
    return corrupt("not a heed grid file (bad magic or too short)");
  std::uint64_t stored_sum = 0;
  std::memcpy(&stored_sum, data.data() + data.size() - 8, 8);
  const std::uint64_t sum = fnv1a(data.data(), data.size() - 8);

  Reader r(data);
  char magic[8];
  std::uint32_t version = 0;
  (void)r.bytes(magic, sizeof magic);
  (void)r.value(version);
  if (version != kGridFormatVersion)
    return {GridFileStatus::WrongVersion, name + ": costmap file format version " + std::to_string(version) +
                                              ", this build reads version " +
                                              std::to_string(kGridFormatVersion) + " (rebuild it)"};
  if (sum != stored_sum) return corrupt("checksum mismatch (damaged or truncated)");

  GridFileContents c;
  GridSpec s;
  std::array<std::int32_t, 3> size{};
  if (!r.text(c.kind) || !r.text(c.parameters) || !r.text(c.metadata)) return corrupt("bad header text");
  for (int a = 0; a < 3; ++a)
    if (!r.value(s.origin[a])) return corrupt("truncated header");
  if (!r.value(s.resolution)) return corrupt("truncated header");
  for (auto& n : size)
    if (!r.value(n) || n < 2) return corrupt("bad grid size");
  s.size = {size[0], size[1], size[2]};
  if (!(s.resolution > 0.0) || s.node_count() > kMaxNodes) return corrupt("bad grid dimensions");
  if (!expected_kind.empty() && c.kind != expected_kind)
    return {GridFileStatus::WrongKind, name + ": holds a '" + c.kind + "' grid, expected '" + expected_kind + "'"};
  if (!expected_parameters.empty() && c.parameters != expected_parameters)
    return {GridFileStatus::Stale, name + ": stale costmap (built with other parameters: " +
                                       first_difference(c.parameters, expected_parameters) + ")"};
  c.grid = Grid3(s);
  const std::size_t bytes = c.grid.values().size_bytes();
  if (r.position() + bytes + 8 != data.size()) return corrupt("size does not match the header");
  if (!r.bytes(c.grid.values().data(), bytes)) return corrupt("truncated values");
  out = std::move(c);
  return {};
}

}  // namespace heed::perception

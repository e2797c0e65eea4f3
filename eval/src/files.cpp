#include "files.hpp"

#include <fstream>
#include <system_error>

namespace heed::eval {

Status write_text(const std::filesystem::path& path, const std::string& text) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
  f.close();
  if (!f) return Error{"cannot write " + path.string()};
  return {};
}

}  // namespace heed::eval

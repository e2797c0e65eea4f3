// Writing the evaluation's text files (reports, CSV, scenarios).
#pragma once

#include <filesystem>
#include <string>

namespace heed::eval {

// Writes `text` to `path`, creating its folder; false if the file cannot be written.
[[nodiscard]] bool write_text(const std::filesystem::path& path, const std::string& text);

}  // namespace heed::eval

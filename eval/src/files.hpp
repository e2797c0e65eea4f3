// Writing the evaluation's text files (reports, CSV, scenarios).
#pragma once

#include <filesystem>
#include <string>

#include "heed/core/status.hpp"

namespace heed::eval {

// Writes `text` to `path`, creating its folder; the error names the file that could
// not be written.
Status write_text(const std::filesystem::path& path, const std::string& text);

}  // namespace heed::eval

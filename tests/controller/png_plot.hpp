// The docs' figures are drawn with heed's shared plotter (core/include/heed/core/
// png_canvas.hpp); these names keep the figure tools' spelling.
#pragma once

#include "heed/core/png_canvas.hpp"

namespace heed::test {
using png::Canvas;
using png::Panel;
using png::Rgb;
}  // namespace heed::test

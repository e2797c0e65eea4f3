// The 5×7 bitmap font of heed's shared plotter (core/include/heed/core/png_canvas.hpp)
// under the figure tools' spelling.
#pragma once

#include "png_plot.hpp"

namespace heed::test {
using png::draw_text;
using png::text_width;
}  // namespace heed::test

// Internal: PNG encoding with libpng, for the images (report.cpp), the atlas's 16-bit raster
// layers and the atlas page's height map (which need no OpenCV).
#pragma once

#include <png.h>

#include <vector>

namespace footholds::pipeline::detail {

/// A PNG from rows of samples (RGB, grey or grey + alpha), encoded by libpng.
/// @throws Error (internal) on failure.
std::vector<unsigned char> writePng(int width, int height, int bit_depth, int colour_type,
                                    std::vector<png_bytep>& rows, int transforms);

}  // namespace footholds::pipeline::detail

#include "pipeline/png.h"

#include <zlib.h>

#include <cstdint>
#include <vector>

#include "common/error.h"
#include "pipeline/report.h"

namespace footholds::pipeline {
namespace detail {
namespace {

/// libpng's write callback: appends to the vector (no C++ exception may cross libpng).
void appendPng(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png));
  try {
    out->insert(out->end(), data, data + n);
  } catch (...) {
    png_error(png, "out of memory");
  }
}

/// A PNG from rows of samples, encoded by libpng (OpenCV's imgcodecs would load some 140
/// shared libraries, ~0.2 s, for this one call: docs/ARCHITECTURE.md, "Start-up"). Fast
/// settings: these images are mostly flat colour, which run-length coding handles well.
}  // namespace

std::vector<unsigned char> writePng(int width, int height, int bit_depth, int colour_type,
                                    std::vector<png_bytep>& rows, int transforms) {
  std::vector<unsigned char> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  volatile bool ok = png && info;            // volatile: set again after setjmp returns
  if (ok && setjmp(png_jmpbuf(png)) == 0) {  // libpng reports errors by longjmp here
    png_set_write_fn(png, &out, appendPng, nullptr);
    png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
                 bit_depth, colour_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 1);
    png_set_compression_strategy(png, Z_RLE);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_rows(png, info, rows.data());
    png_write_png(png, info, transforms, nullptr);
  } else {
    ok = false;
  }
  png_destroy_write_struct(png ? &png : nullptr, info ? &info : nullptr);
  if (!ok || out.empty()) throw Error(ErrorKind::kInternal, "internal error: PNG encoding failed");
  return out;
}

}  // namespace detail

std::vector<unsigned char> encodeGray16(int width, int height,
                                        const std::vector<std::uint16_t>& cells) {
  FOOTHOLDS_REQUIRE(
      width > 0 && height > 0 &&
          cells.size() == static_cast<std::size_t>(width) * static_cast<std::size_t>(height),
      "a 16-bit image of width x height cells");
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  for (int v = 0; v < height; ++v)
    rows[static_cast<std::size_t>(v)] = reinterpret_cast<png_bytep>(const_cast<std::uint16_t*>(
        cells.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(width)));
  // PNG stores 16-bit samples big-endian: libpng swaps the host's little-endian ones.
  return detail::writePng(width, height, 16, PNG_COLOR_TYPE_GRAY, rows, PNG_TRANSFORM_SWAP_ENDIAN);
}

}  // namespace footholds::pipeline

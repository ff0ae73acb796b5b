#include "pipeline/png.h"

#include <libdeflate.h>

#include <cstdint>
#include <cstring>
#include <memory>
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

}  // namespace

/// A PNG from rows of samples: libpng writes the file (signature, header, chunks and their
/// CRCs), libdeflate (Debian's libdeflate) compresses the image data, about three times as fast
/// as zlib at its fastest level on these plots and to half the size (mostly flat colour, which
/// its level 2 codes well without a row filter). OpenCV's imgcodecs would load some 140 shared
/// libraries, ~0.2 s, for this one call: docs/ARCHITECTURE.md, "Start-up".
std::vector<unsigned char> writePng(int width, int height, int bit_depth, int colour_type,
                                    std::vector<png_bytep>& rows, int transforms) {
  FOOTHOLDS_REQUIRE(width > 0 && height > 0 && rows.size() == static_cast<std::size_t>(height),
                    "a PNG of width x height rows");
  const int channels = colour_type == PNG_COLOR_TYPE_RGB          ? 3
                       : colour_type == PNG_COLOR_TYPE_GRAY       ? 1
                       : colour_type == PNG_COLOR_TYPE_GRAY_ALPHA ? 2
                                                                  : 0;
  FOOTHOLDS_REQUIRE(channels > 0 && (bit_depth == 8 || bit_depth == 16),
                    "an 8- or 16-bit RGB, grey or grey + alpha PNG");
  FOOTHOLDS_REQUIRE(transforms == 0 ||
                        (transforms == PNG_TRANSFORM_BGR && channels == 3 && bit_depth == 8) ||
                        (transforms == PNG_TRANSFORM_SWAP_ENDIAN && bit_depth == 16),
                    "a PNG transform of BGR rows or little-endian samples");
  // The image data as PNG stores it: each row a filter byte (0, none), then its samples,
  // red first and 16-bit samples big-endian.
  const std::size_t row = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels) *
                          static_cast<std::size_t>(bit_depth / 8);
  std::vector<unsigned char> raw((row + 1) * static_cast<std::size_t>(height));
  for (std::size_t v = 0; v < rows.size(); ++v) {
    unsigned char* o = raw.data() + v * (row + 1);
    const unsigned char* in = rows[v];
    o[0] = 0;
    ++o;
    if (transforms == PNG_TRANSFORM_BGR) {
      for (std::size_t i = 0; i < row; i += 3)
        o[i] = in[i + 2], o[i + 1] = in[i + 1], o[i + 2] = in[i];
    } else if (transforms == PNG_TRANSFORM_SWAP_ENDIAN) {
      for (std::size_t i = 0; i < row; i += 2) o[i] = in[i + 1], o[i + 1] = in[i];
    } else {
      std::memcpy(o, in, row);
    }
  }
  std::unique_ptr<libdeflate_compressor, void (*)(libdeflate_compressor*)> z(
      libdeflate_alloc_compressor(2), libdeflate_free_compressor);
  if (!z) throw Error(ErrorKind::kInternal, "internal error: PNG encoding failed (no compressor)");
  std::vector<unsigned char> idat(libdeflate_zlib_compress_bound(z.get(), raw.size()));
  const std::size_t packed =
      libdeflate_zlib_compress(z.get(), raw.data(), raw.size(), idat.data(), idat.size());
  if (packed == 0 || packed > 0x7fffffffu)
    throw Error(ErrorKind::kInternal, "internal error: PNG encoding failed (image data)");
  std::vector<unsigned char> out;
  out.reserve(packed + 128);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  volatile bool ok = png && info;            // volatile: set again after setjmp returns
  if (ok && setjmp(png_jmpbuf(png)) == 0) {  // libpng reports errors by longjmp here
    png_set_write_fn(png, &out, appendPng, nullptr);
    png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
                 bit_depth, colour_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);  // signature, IHDR
    png_write_chunk(png, reinterpret_cast<png_const_bytep>("IDAT"), idat.data(), packed);
    png_write_chunk(png, reinterpret_cast<png_const_bytep>("IEND"), nullptr, 0);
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

#include "fssim/render/image.hpp"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "fssim/util/atomic_file.hpp"

namespace fssim {

namespace {

void checkImage(const Image& img) {
  if (img.width <= 0 || img.height <= 0 ||
      img.rgb.size() != static_cast<std::size_t>(img.width) * img.height * 3)
    throw std::invalid_argument("image has inconsistent size");
}

// libpng reports errors by longjmp to the setjmp in the function that drives it; the message is
// kept in the error pointer's buffer. The setjmp functions below hold no C++ objects with
// destructors, so the jump skips nothing.
struct PngError {
  char message[256] = "";
};
[[noreturn]] void pngError(png_structp png, png_const_charp msg) {
  auto* e = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(e->message, sizeof(e->message), "%s", msg);
  png_longjmp(png, 1);
}
void pngWarning(png_structp, png_const_charp) {}

void appendBytes(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  out->append(reinterpret_cast<const char*>(data), n);
}
void noFlush(png_structp) {}

struct ReadCursor {
  const std::string* bytes;
  std::size_t pos;
};
void readBytes(png_structp png, png_bytep data, png_size_t n) {
  auto* c = static_cast<ReadCursor*>(png_get_io_ptr(png));
  if (c->pos + n > c->bytes->size()) png_error(png, "truncated PNG");
  std::memcpy(data, c->bytes->data() + c->pos, n);
  c->pos += n;
}

bool writeRows(png_structp png, png_infop info, const Image* img, int compression,
               std::string* out) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_write_fn(png, out, appendBytes, noFlush);
  png_set_compression_level(png, compression);
  png_set_IHDR(png, info, static_cast<png_uint_32>(img->width),
               static_cast<png_uint_32>(img->height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < img->height; ++y) png_write_row(png, img->pixel(0, y));
  png_write_end(png, nullptr);
  return true;
}

// Reads the header; false on error. Sets *width, *height; strips alpha.
bool readHeader(png_structp png, png_infop info, ReadCursor* cursor, int* width, int* height) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_read_fn(png, cursor, readBytes);
  png_read_info(png, info);
  const int bit_depth = png_get_bit_depth(png, info);
  const int color = png_get_color_type(png, info);
  if (bit_depth != 8 || (color != PNG_COLOR_TYPE_RGB && color != PNG_COLOR_TYPE_RGBA))
    png_error(png, "only 8-bit RGB/RGBA PNGs are read");
  if (color == PNG_COLOR_TYPE_RGBA) png_set_strip_alpha(png);
  png_read_update_info(png, info);
  *width = static_cast<int>(png_get_image_width(png, info));
  *height = static_cast<int>(png_get_image_height(png, info));
  return true;
}

bool readRows(png_structp png, png_infop info, Image* img) {
  if (setjmp(png_jmpbuf(png))) return false;
  for (int y = 0; y < img->height; ++y) png_read_row(png, img->pixel(0, y), nullptr);
  png_read_end(png, info);
  return true;
}

}  // namespace

std::string encodePng(const Image& img, int compression) {
  checkImage(img);
  std::string out;
  PngError err;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, pngError, pngWarning);
  if (!png) throw std::runtime_error("libpng: out of memory");
  png_infop info = png_create_info_struct(png);
  const bool ok = info && writeRows(png, info, &img, compression, &out);
  png_destroy_write_struct(&png, &info);
  if (!ok) throw std::runtime_error(std::string("PNG encoding failed: ") + err.message);
  return out;
}

void writePng(const std::filesystem::path& path, const Image& img, int compression) {
  writeFileAtomic(path, encodePng(img, compression));
}

Image readPng(const std::filesystem::path& path) {
  const std::string bytes = readFile(path);
  if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8))
    throw std::runtime_error(path.string() + " is not a PNG file");
  PngError err;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, pngError, pngWarning);
  if (!png) throw std::runtime_error("libpng: out of memory");
  png_infop info = png_create_info_struct(png);
  ReadCursor cursor{&bytes, 0};
  int w = 0, h = 0;
  bool ok = info && readHeader(png, info, &cursor, &w, &h);
  Image img;
  if (ok) {
    img = Image(w, h);
    ok = readRows(png, info, &img);
  }
  png_destroy_read_struct(&png, &info, nullptr);
  if (!ok) throw std::runtime_error(path.string() + ": " + err.message);
  return img;
}

}  // namespace fssim

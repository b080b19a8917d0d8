#include <png.h>

#include <cstdio>
#include <filesystem>

#include "atomic_file.hpp"
#include "partix/core/error.hpp"
#include "partix/io/render.hpp"

namespace partix {

// libpng's simplified API: no setjmp in our code.
void write_png(const Image& image, const std::string& path) {
  const std::string tmp = path + ".tmp";
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  const bool ok = png_image_write_to_file(&png, tmp.c_str(), 0, image.rgb.data(), 0, nullptr) != 0;
  const std::string why = ok ? "" : png.message;
  png_image_free(&png);
  if (!ok) {
    std::remove(tmp.c_str());
    throw OutputError(path + ": cannot write the PNG (" + why + ")");
  }
  detail::commit_temporary(tmp, path);
}

}  // namespace partix

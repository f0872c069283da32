#include "pingpose/common/image.hpp"

namespace pingpose {

std::string_view pixelFormatName(PixelFormat f) {
  switch (f) {
    case PixelFormat::kRggb:
      return "rggb";
    case PixelFormat::kBggr:
      return "bggr";
    case PixelFormat::kGrbg:
      return "grbg";
    case PixelFormat::kGbrg:
      return "gbrg";
    case PixelFormat::kBgr:
      return "bgr";
  }
  return "?";
}

std::optional<PixelFormat> parsePixelFormat(std::string_view n) {
  if (n == "rggb") return PixelFormat::kRggb;
  if (n == "bggr") return PixelFormat::kBggr;
  if (n == "grbg") return PixelFormat::kGrbg;
  if (n == "gbrg") return PixelFormat::kGbrg;
  if (n == "bgr") return PixelFormat::kBgr;
  return std::nullopt;
}

std::optional<std::string> ImageView::validate() const {
  if (data == nullptr) return std::string("image has no data");
  if (width < 4 || height < 4) return std::string("image smaller than 4 x 4 pixels");
  if (stride_bytes < width * channels()) return std::string("image stride shorter than a row");
  return std::nullopt;
}

}  // namespace pingpose

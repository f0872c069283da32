#pragma once
// Non-owning views of 8-bit camera images: raw Bayer mosaics or interleaved BGR.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace pingpose {

// Bayer orders are named by the 2 x 2 cell at the top-left of the image, row by row
// (docs/frames.md): kRggb means pixel (0,0) red, (0,1) and (1,0) green, (1,1) blue.
enum class PixelFormat : std::uint8_t { kRggb, kBggr, kGrbg, kGbrg, kBgr };

std::string_view pixelFormatName(PixelFormat f);
// Parses "rggb", "bggr", "grbg", "gbrg" or "bgr".
std::optional<PixelFormat> parsePixelFormat(std::string_view name);
inline bool isBayer(PixelFormat f) {
  return f != PixelFormat::kBgr;
}

// Colour channel (0 = B, 1 = G, 2 = R) of Bayer pixel (x, y) for a given order.
inline int bayerChannel(PixelFormat f, int x, int y) {
  const int cell = ((y & 1) << 1) | (x & 1);  // 0 TL, 1 TR, 2 BL, 3 BR
  switch (f) {
    case PixelFormat::kRggb:
      return cell == 0 ? 2 : (cell == 3 ? 0 : 1);
    case PixelFormat::kBggr:
      return cell == 0 ? 0 : (cell == 3 ? 2 : 1);
    case PixelFormat::kGrbg:
      return cell == 1 ? 2 : (cell == 2 ? 0 : 1);
    case PixelFormat::kGbrg:
      return cell == 1 ? 0 : (cell == 2 ? 2 : 1);
    case PixelFormat::kBgr:
      break;
  }
  return -1;
}

struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int stride_bytes = 0;  // bytes from one row to the next
  PixelFormat format = PixelFormat::kRggb;

  int channels() const { return isBayer(format) ? 1 : 3; }
  const std::uint8_t* row(int y) const {
    return data + static_cast<std::ptrdiff_t>(y) * stride_bytes;
  }
  // Empty when the view is usable.
  std::optional<std::string> validate() const;
};

}  // namespace pingpose

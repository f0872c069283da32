#pragma once
// The sRGB transfer curve (IEC 61966-2-1), internal to the renderer: the renders are sRGB-encoded
// 8-bit images, and light is added and blurred in linear light.
#include <algorithm>
#include <cmath>

namespace pingpose::sim {

// Linear light in [0, 1] (clamped) to the encoded value in [0, 1].
inline double srgbEncode(double lin) {
  lin = std::clamp(lin, 0.0, 1.0);
  return lin <= 0.0031308 ? 12.92 * lin : 1.055 * std::pow(lin, 1.0 / 2.4) - 0.055;
}
// Encoded value in [0, 1] to linear light.
inline double srgbDecode(double v) {
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

}  // namespace pingpose::sim

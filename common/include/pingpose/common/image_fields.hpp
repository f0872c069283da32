#pragma once
// The configuration spelling of a pixel format, for the visitFields() lists.
#include "pingpose/common/image.hpp"

namespace pingpose {

template <class V>
void visitPixelFormat(V& v, const char* key, PixelFormat& f) {
  v.enumeration(key, f,
                {{"rggb", PixelFormat::kRggb},
                 {"bggr", PixelFormat::kBggr},
                 {"grbg", PixelFormat::kGrbg},
                 {"gbrg", PixelFormat::kGbrg},
                 {"bgr", PixelFormat::kBgr}});
}

}  // namespace pingpose

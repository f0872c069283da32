#pragma once
// OpenCV helpers for camera images (image.hpp names the formats).
#include "pingpose/common/image.hpp"

namespace pingpose {

// The cv::cvtColor code (cv::COLOR_Bayer??2BGR) that demosaics a raw image of the given Bayer
// order (tested against rendered truth); -1 for kBgr.
int bayerToBgrCode(PixelFormat format);

}  // namespace pingpose

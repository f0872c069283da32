#include "pingpose/common/image_cv.hpp"

#include <opencv2/imgproc.hpp>

namespace pingpose {

int bayerToBgrCode(PixelFormat format) {
  // OpenCV names a Bayer pattern by the second row's second and third pixels.
  switch (format) {
    case PixelFormat::kRggb:
      return cv::COLOR_BayerBG2BGR;
    case PixelFormat::kBggr:
      return cv::COLOR_BayerRG2BGR;
    case PixelFormat::kGrbg:
      return cv::COLOR_BayerGB2BGR;
    case PixelFormat::kGbrg:
      return cv::COLOR_BayerGR2BGR;
    case PixelFormat::kBgr:
      break;
  }
  return -1;
}

}  // namespace pingpose

#pragma once
// Reading a camera frame from an image file for the command-line tools (pingpose-estimate,
// pingpose-calibrate-colour): one set of checks and messages (docs/estimate-tool.md).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "pingpose/common/camera.hpp"

namespace pingpose::tools {

// Reads path into *img as 8-bit single-channel (raw Bayer) or BGR (BGRA loses its alpha) of
// the camera's size (any size when camera is null). Empty on success; otherwise the problem,
// without the path.
inline std::string readFrameFile(const std::string& path, const CameraModel* camera, cv::Mat* img) {
  *img = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (img->empty()) return "cannot read image (missing file or unsupported format)";
  if (img->depth() != CV_8U) return "unsupported pixel depth (8-bit images only)";
  if (img->channels() == 4) cv::cvtColor(*img, *img, cv::COLOR_BGRA2BGR);
  if (img->channels() != 1 && img->channels() != 3)
    return "unsupported channel count " + std::to_string(img->channels());
  if (camera && (img->cols != camera->width_px || img->rows != camera->height_px))
    return "image is " + std::to_string(img->cols) + "x" + std::to_string(img->rows) +
           " but the camera calibration is " + std::to_string(camera->width_px) + "x" +
           std::to_string(camera->height_px);
  return {};
}

}  // namespace pingpose::tools

#pragma once
// The agent's real camera sources: V4L2 devices, GStreamer pipelines, video files (through
// OpenCV's VideoCapture) and image sequences. The simulator's camera is in sim_world.hpp.
#include <memory>
#include <string>
#include <vector>

#include "pingpose/agent/core_config.hpp"
#include "pingpose/agent/interfaces.hpp"
#include "pingpose/common/result.hpp"

namespace pingpose::agent {

// The source camera.source names (v4l2:DEVICE, gstreamer:PIPELINE, video:FILE or
// images:DIR; not sim, which the agent's runtime builds), with camera.format for
// single-channel frames, camera.rate_hz and, for v4l2, the manual controls: what the agent
// and the tools that take frames from "the agent's camera" open.
Result<std::unique_ptr<CameraSource>> makeCameraSource(const CameraSection& camera,
                                                       const Clock* clock);

// One VideoCapture property to set on a V4L2 camera, and the configuration key it comes from.
struct CaptureProperty {
  int id = 0;  // cv::CAP_PROP_*
  double value = 0.0;
  const char* key = "";
};
// The properties the manual controls map to, in the order they are set (automatic mode off
// before the manual value): exposure_us -> CAP_PROP_AUTO_EXPOSURE 1 (V4L2's manual mode) and
// CAP_PROP_EXPOSURE in V4L2's 100 us units; gain -> CAP_PROP_GAIN; white_balance_k ->
// CAP_PROP_AUTO_WB 0 and CAP_PROP_WB_TEMPERATURE. Empty when every control is 0.
std::vector<CaptureProperty> v4l2Properties(const CameraSection& camera);

// A camera through OpenCV's VideoCapture: a V4L2 device, a GStreamer pipeline or a video
// file. 3- and 4-channel frames are BGR(A), single-channel ones raw Bayer in the given order
// (a GStreamer pipeline ending in GRAY8, a V4L2 camera in raw mode); a live camera's are
// stamped with the clock at arrival, a file's k-th frame at k / rate_hz (the file is paced
// like an image sequence).
// properties: set after opening (v4l2Properties); one the camera refuses is an error naming
// its key.
Result<std::unique_ptr<CameraSource>> makeVideoCaptureSource(
    const std::string& spec, PixelFormat bayer, const Clock* clock, double rate_hz,
    const std::vector<CaptureProperty>& properties = {});
// An image sequence: the image files of a directory in name order. Single-channel images
// are raw Bayer in the given order, 3-channel ones BGR; frame k is stamped k / rate_hz.
Result<std::unique_ptr<CameraSource>> makeImageSequenceSource(const std::string& dir,
                                                              PixelFormat bayer, double rate_hz);

}  // namespace pingpose::agent

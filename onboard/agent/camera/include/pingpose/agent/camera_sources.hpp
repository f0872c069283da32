#pragma once
// The agent's real camera sources: V4L2 devices, GStreamer pipelines, video files (through
// OpenCV's VideoCapture) and image sequences. The simulator's camera is in sim_world.hpp.
#include <memory>
#include <string>

#include "pingpose/agent/interfaces.hpp"
#include "pingpose/common/result.hpp"

namespace pingpose::agent {

// The source a camera.source spec names (v4l2:DEVICE, gstreamer:PIPELINE, video:FILE or
// images:DIR; not sim, which the agent's runtime builds): what the agent and the tools that
// take frames from "the agent's camera" open. bayer: the order of single-channel frames.
Result<std::unique_ptr<CameraSource>> makeCameraSource(const std::string& spec, PixelFormat bayer,
                                                       const Clock* clock, double rate_hz);

// A camera through OpenCV's VideoCapture: a V4L2 device, a GStreamer pipeline or a video
// file. 3- and 4-channel frames are BGR(A), single-channel ones raw Bayer in the given order
// (a GStreamer pipeline ending in GRAY8, a V4L2 camera in raw mode); a live camera's are
// stamped with the clock at arrival, a file's k-th frame at k / rate_hz (the file is paced
// like an image sequence).
Result<std::unique_ptr<CameraSource>> makeVideoCaptureSource(const std::string& spec,
                                                             PixelFormat bayer, const Clock* clock,
                                                             double rate_hz);
// An image sequence: the image files of a directory in name order. Single-channel images
// are raw Bayer in the given order, 3-channel ones BGR; frame k is stamped k / rate_hz.
Result<std::unique_ptr<CameraSource>> makeImageSequenceSource(const std::string& dir,
                                                              PixelFormat bayer, double rate_hz);

}  // namespace pingpose::agent

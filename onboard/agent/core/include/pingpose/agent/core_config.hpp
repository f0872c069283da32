#pragma once
// What the agent core (camera -> estimator -> state estimate -> flight manager -> vehicle
// link) is configured with. No simulator, link or file-format types: the agent application
// (config.hpp) reads these fields from its YAML together with its own sections.
#include <optional>
#include <string>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/flight_volume.hpp"
#include "pingpose/common/image.hpp"
#include "pingpose/common/pattern.hpp"
#include "pingpose/control/envelope.hpp"
#include "pingpose/control/flight_manager.hpp"
#include "pingpose/estimator/estimator.hpp"
#include "pingpose/estimator/pose_filter.hpp"

namespace pingpose::agent {

struct CameraSection {
  std::string calibration_file;  // empty: the default rig
  // sim | v4l2:DEVICE | gstreamer:PIPELINE | video:FILE | images:DIR
  std::string source = "sim";
  PixelFormat format = PixelFormat::kRggb;  // for single-channel frames of real sources
  double rate_hz = 60.0;                    // frame rate = control rate
  // Real time: sleep until this long before each frame time, then spin to it, so the OS's
  // wake-up latency (ms on a VM) does not become loop jitter. 0: sleep only.
  double spin_wait_us = 1000.0;
  // v4l2 sources only: manual exposure time, sensor gain (the driver's units) and white
  // balance (kelvin); 0 leaves the camera's own, usually automatic, setting. The paper's
  // balls need a short exposure (no motion blur at 60 Hz); docs/hardware.md.
  double exposure_us = 0.0;
  double gain = 0.0;
  double white_balance_k = 0.0;
};

struct AgentCoreConfig {
  CameraSection camera;
  std::string pattern_file;  // empty: resources/patterns/default.yaml
  EstimatorConfig estimator;
  PoseFilterConfig filter;
  PositionControllerConfig control;
  FlightManagerConfig flight;
  // flight.envelope.*: set-points, take-offs and landings that would lose the pattern are
  // refused (docs/envelope.md).
  bool envelope_enabled = true;
  EnvelopeConfig envelope;
  // Where set-points may lie (the file's link.bounds.volume): the link refuses set-points
  // outside it and the envelope suggests in-view set-points inside it.
  FlightVolume setpoint_volume;

  // Loaded from the files named above (or the defaults).
  CameraModel camera_model = CameraModel::defaultVga();
  Pattern pattern;

  // The rules of these fields alone; names the key.
  std::optional<std::string> validate() const;
};

}  // namespace pingpose::agent

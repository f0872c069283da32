#pragma once
// The agent's whole configuration: one YAML file (resources/config/default.yaml, documented
// key by key in docs/config.md) plus KEY=VALUE overrides from the command line. Keys are the
// struct field names below, SI units (the suffix says which).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/pattern.hpp"
#include "pingpose/common/result.hpp"
#include "pingpose/control/envelope.hpp"
#include "pingpose/control/flight_manager.hpp"
#include "pingpose/estimator/estimator.hpp"
#include "pingpose/estimator/pose_filter.hpp"
#include "pingpose/protocol/validate.hpp"
#include "pingpose/sim/quadrotor.hpp"
#include "pingpose/sim/renderer.hpp"

namespace pingpose::agent {

enum class ClockMode { kLockstep, kRealtime };

struct CameraSection {
  std::string calibration_file;  // empty: the default rig
  // sim | v4l2:DEVICE | gstreamer:PIPELINE | video:FILE | images:DIR
  std::string source = "sim";
  PixelFormat format = PixelFormat::kRggb;  // for single-channel frames of real sources
  double rate_hz = 60.0;
  // Real time: sleep until this long before each frame time, then spin to it, so the OS's
  // wake-up latency (ms on a VM) does not become loop jitter. 0: sleep only.
  double spin_wait_us = 1000.0;
};

struct SimSection {
  std::uint64_t seed = 1;
  Eigen::Vector3d start_position_world_m{1.6, 0.0, 0.05};
  double start_yaw_rad = 3.14159265358979323846;
  int latency_frames = 1;     // frames between exposure and delivery to the estimator
  double exposure_s = 0.004;  // shutter time; motion blur over it
  sim::QuadrotorParams vehicle;
  sim::WindParams wind;
  // Motion blur on by default in the simulator (the renderer's own default is off).
  sim::RenderConfig render = [] {
    sim::RenderConfig r;
    r.motion_blur_samples = 3;
    return r;
  }();
};

struct LinkOptions {
  std::string listen = "0.0.0.0:14650";  // HOST:PORT; port 0 picks a free one
  std::string key_file;                  // empty: protocol::defaultKeyPath()
  double thumbnail_rate_hz = 10.0;       // 0: none
  int thumbnail_width_px = 160, thumbnail_height_px = 120;
  int jpeg_quality = 70;
  protocol::CommandBounds bounds;
  std::optional<std::string> validate() const;
};

// Parses "HOST:PORT" (also "[v6]:PORT"). Empty on error.
std::optional<std::pair<std::string, std::uint16_t>> parseHostPort(const std::string& s);

struct AgentConfig {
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
  std::string vehicle = "sim";  // sim | none
  ClockMode clock = ClockMode::kLockstep;
  SimSection sim;
  LinkOptions link;

  // Loaded from the files named above (or the defaults).
  CameraModel camera_model = CameraModel::defaultVga();
  Pattern pattern;

  std::optional<std::string> validate() const;
};

// Reads the YAML file (empty path: built-in defaults only), applies the overrides
// ("control.roll.kp=0.8"), loads the camera and pattern files, validates. Errors name the
// file and the key.
Result<AgentConfig> loadAgentConfig(const std::string& path,
                                    const std::vector<std::string>& overrides = {});

// The configuration as YAML in the layout loadAgentConfig() reads (every key), followed by a
// `resolved:` section with the camera model and pattern the agent loaded (ground stations
// draw the visible region from them; loadAgentConfig() ignores the section). For get_config
// and diagnostics.
std::string dumpAgentConfig(const AgentConfig& config);

// resources/config/default.yaml in the source tree.
std::string defaultConfigPath();

}  // namespace pingpose::agent

#pragma once
// The built-in simulator's section of the agent configuration (sim.*).
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "pingpose/sim/quadrotor.hpp"
#include "pingpose/sim/renderer.hpp"
#include "pingpose/sim/wind.hpp"

namespace pingpose::agent {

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
  // The rules of sim.* given the camera's frame rate; names the key.
  std::optional<std::string> validate(double camera_rate_hz) const;
};

}  // namespace pingpose::agent

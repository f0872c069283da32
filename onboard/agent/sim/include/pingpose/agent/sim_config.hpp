#pragma once
// The built-in simulator's section of the agent configuration (sim.*).
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "pingpose/common/config_range.hpp"
#include "pingpose/sim/dynamics_fields.hpp"
#include "pingpose/sim/quadrotor.hpp"
#include "pingpose/sim/render_fields.hpp"
#include "pingpose/sim/renderer.hpp"
#include "pingpose/sim/wind.hpp"

namespace pingpose::agent {

// sim.autopilot: the simulated vehicle behind a MAVLink endpoint (sim_autopilot.hpp), for
// vehicle.type mavlink with camera.source sim.
struct SimAutopilotSection {
  std::string type = "none";        // none | px4 | ardupilot
  double heading_offset_rad = 0.3;  // its north from W's +X (a magnetometer heading)
  double hover_thrust = 0.5;        // normalised thrust that holds the weight
  std::string refuse_arm_reason;    // non-empty: it refuses to arm, with this text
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
  SimAutopilotSection autopilot;
  // The rules of sim.* given the camera's frame rate; names the full key.
  std::optional<std::string> validate(double camera_rate_hz) const;
};

// The sim section's fields with their allowed values (YAML section sim).
template <class V>
void visitFields(V& v, SimSection& s) {
  v.u64("seed", s.seed);
  v.vec3("start_position_world_m", s.start_position_world_m);
  v.number("start_yaw_rad", s.start_yaw_rad, Range::closed(-10.0, 10.0));
  v.integer("latency_frames", s.latency_frames, IntRange{0, 10});
  // Also shorter than the frame period (validate()).
  v.number("exposure_s", s.exposure_s, Range::closedOpen(0.0, 1.0));
  auto vehicle = v.child("vehicle");
  visitFields(vehicle, s.vehicle);
  auto wind = v.child("wind");
  visitFields(wind, s.wind);
  auto render = v.child("render");
  visitFields(render, s.render);
  auto ap = v.child("autopilot");
  ap.text("type", s.autopilot.type);
  ap.number("heading_offset_rad", s.autopilot.heading_offset_rad, Range::closed(-10.0, 10.0));
  ap.number("hover_thrust", s.autopilot.hover_thrust, Range::open(0.0, 1.0));
  ap.text("refuse_arm_reason", s.autopilot.refuse_arm_reason);
}

}  // namespace pingpose::agent

#pragma once
// The visibility envelope as the ground station draws it (docs/envelope.md): where the camera
// keeps all four balls in view, built from the agent's configuration (get_config) exactly as
// the agent builds the envelope it checks set-points with, so what the trajectory views shade
// and the warnings of the set-point editor are the agent's verdicts.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "pingpose/common/result.hpp"
#include "pingpose/control/envelope.hpp"
#include "pingpose/gs/reprojection.hpp"
#include "pingpose/protocol/messages.hpp"

namespace pingpose::gs {

struct EnvelopeModel {
  // Camera and pattern (resolved:), mount, pattern origin.
  RigModel rig;
  // flight.envelope.{margin_px, tilt_margin_rad, move_tilt_rad, position_tolerance_m,
  // max_distance_m, path_step_m}.
  EnvelopeConfig config;
  // flight.envelope.enabled: the agent refuses what checkMove refuses.
  bool enabled = true;
  // flight.{setpoint_speed_xy_m_s, takeoff_rate_m_s, landing_rate_m_s,
  // setpoint_yaw_rate_rad_s}; with flight.yaw_towards_pattern, the face point (the centre of
  // the balls in W, as the agent's).
  SlewRates rates;
  // link.flight_volume.*; and the volume with z within [min_takeoff_height_m, max_height_m]
  // (flight.*), where the agent's refusals look for suggestions.
  Eigen::AlignedBox3d flight_volume;
  Eigen::AlignedBox3d suggestion_box;

  EnvelopeModel();
  VisibilityEnvelope envelope() const;
  // flight.yaw_towards_pattern: the agent ignores set-point yaws and faces the pattern.
  bool facesPattern() const { return rates.face_point_world_m.has_value(); }
  // The heading the agent gives a set-point at p asked with yaw_rad (FlightManager::
  // headingFor): facing the pattern in that mode, else yaw_rad.
  double headingAt(const Eigen::Vector3d& p, double yaw_rad) const;
};

// From the agent's get_config YAML; absent keys keep the agent's built-in defaults. Errors
// name the key.
Result<EnvelopeModel> envelopeFromAgentConfig(const std::string& yaml);

// A set-point of the flight manager: position in W (m) and yaw (rad).
struct SetpointPose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0;
};
// The agent's current set-point, from its state message.
SetpointPose setpointOf(const protocol::StateMessage& state);

// What the trajectory views shade: margins (px) over a regular grid, row-major
// (margin_px[j * a.count + i] at (a.at(i), b.at(j))). Top view: a = x, b = y at the set-point's
// height; side view: a = x, b = z at the set-point's y. Both at the set-point's yaw, or, when
// the agent faces the pattern, at each grid point's heading towards it.
struct VisibilityGrid {
  GridAxis a, b;
  double fixed = 0;  // the set-point's z (top) or y (side)
  double yaw_rad = 0;
  bool facing = false;  // yaw_rad unused: every point faces the pattern
  std::vector<float> margin_px;
  // The margin at the grid point nearest to (a, b); NaN outside the grid.
  double marginAt(double a_value, double b_value) const;
};

// The grid over the flight volume grown by 0.5 m on every side (x from at least 0.5 m behind
// the pattern), cells at most cell_m apart.
VisibilityGrid topViewGrid(const EnvelopeModel& model, const VisibilityEnvelope& envelope,
                           const SetpointPose& setpoint, double cell_m = 0.04);
VisibilityGrid sideViewGrid(const EnvelopeModel& model, const VisibilityEnvelope& envelope,
                            const SetpointPose& setpoint, double cell_m = 0.04);

// The agent's verdict on moving its set-point from `from` to `to`: empty when it would accept
// it, else the envelope's reason (VisibilityEnvelope::checkMove with the agent's slew rates,
// to's yaw as the agent sets it: headingAt).
std::optional<std::string> checkTarget(const EnvelopeModel& model,
                                       const VisibilityEnvelope& envelope, const SetpointPose& from,
                                       const SetpointPose& to);

}  // namespace pingpose::gs

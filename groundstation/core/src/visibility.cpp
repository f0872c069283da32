#include "pingpose/gs/visibility.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "pingpose/control/flight_manager.hpp"
#include "pingpose/protocol/validate.hpp"

namespace pingpose::gs {

namespace {

// Reads node[key] as a number into *out when present; the error names path + key.
void number(const YAML::Node& node, const char* key, const std::string& path, double* out) {
  if (!node || !node[key]) return;
  try {
    *out = node[key].as<double>();
  } catch (const YAML::Exception&) {
    throw std::runtime_error(path + key + ": not a number");
  }
  if (!std::isfinite(*out)) throw std::runtime_error(path + key + ": not finite");
}

Eigen::AlignedBox3d suggestionBox(const Eigen::AlignedBox3d& volume, double min_takeoff_height_m,
                                  double max_height_m) {
  // As the agent's EnvelopeGuard: the flight volume, z capped by the take-off and height
  // limits of the flight manager.
  Eigen::Vector3d lo = volume.min(), hi = volume.max();
  lo.z() = std::max(lo.z(), min_takeoff_height_m);
  hi.z() = std::min(hi.z(), max_height_m);
  return Eigen::AlignedBox3d(lo, hi);
}

Eigen::AlignedBox3d box(const protocol::FlightVolume& v) {
  return Eigen::AlignedBox3d(Eigen::Vector3d(v.x_min_m, v.y_min_m, v.z_min_m),
                             Eigen::Vector3d(v.x_max_m, v.y_max_m, v.z_max_m));
}

GridAxis axis(double min, double max, double cell_m) {
  GridAxis a;
  a.min = min;
  a.max = max;
  a.count = std::max(2, static_cast<int>(std::ceil((max - min) / cell_m)) + 1);
  return a;
}

}  // namespace

EnvelopeModel::EnvelopeModel() {
  const FlightManagerConfig f;
  flight_volume = box(protocol::FlightVolume{});
  suggestion_box = suggestionBox(flight_volume, f.min_takeoff_height_m, f.max_height_m);
  rates.speed_xy_m_s = f.setpoint_speed_xy_m_s;
  rates.climb_rate_m_s = f.takeoff_rate_m_s;
  rates.descent_rate_m_s = f.landing_rate_m_s;
  rates.yaw_rate_rad_s = f.setpoint_yaw_rate_rad_s;
}

SetpointPose setpointOf(const protocol::StateMessage& s) {
  return {
      Eigen::Vector3d(s.setpoint_position_m[0], s.setpoint_position_m[1], s.setpoint_position_m[2]),
      s.setpoint_yaw_rad};
}

double EnvelopeModel::headingAt(const Eigen::Vector3d& p, double yaw_rad) const {
  if (!rates.face_point_world_m) return wrapAngle(yaw_rad);  // as the flight manager
  const Eigen::Vector2d& f = *rates.face_point_world_m;
  return std::atan2(f.y() - p.y(), f.x() - p.x());
}

VisibilityEnvelope EnvelopeModel::envelope() const {
  return VisibilityEnvelope(rig.camera, rig.mount, rig.pattern, rig.placement, config,
                            suggestion_box);
}

Result<EnvelopeModel> envelopeFromAgentConfig(const std::string& yaml) {
  using R = Result<EnvelopeModel>;
  EnvelopeModel m;
  auto rig = rigFromAgentConfig(yaml);
  if (!rig) return R::failure(rig.error());
  m.rig = rig.value();
  try {
    const YAML::Node root = YAML::Load(yaml);
    const YAML::Node flight = root["flight"];
    const FlightManagerConfig defaults;
    double min_takeoff = defaults.min_takeoff_height_m, max_height = defaults.max_height_m;
    if (flight) {
      number(flight, "setpoint_speed_xy_m_s", "flight.", &m.rates.speed_xy_m_s);
      number(flight, "takeoff_rate_m_s", "flight.", &m.rates.climb_rate_m_s);
      number(flight, "landing_rate_m_s", "flight.", &m.rates.descent_rate_m_s);
      number(flight, "setpoint_yaw_rate_rad_s", "flight.", &m.rates.yaw_rate_rad_s);
      number(flight, "min_takeoff_height_m", "flight.", &min_takeoff);
      number(flight, "max_height_m", "flight.", &max_height);
      if (flight["yaw_towards_pattern"]) {
        bool facing = false;
        try {
          facing = flight["yaw_towards_pattern"].as<bool>();
        } catch (const YAML::Exception&) {
          throw std::runtime_error("flight.yaw_towards_pattern: expected true or false");
        }
        if (facing) {
          // As the agent: the centre of the balls in the world.
          Eigen::Vector3d sum = Eigen::Vector3d::Zero();
          for (const auto& b : m.rig.markersWorld()) sum += b;
          m.rates.face_point_world_m = Eigen::Vector2d((sum / 4.0).head<2>());
        }
      }
      if (const YAML::Node e = flight["envelope"]) {
        if (e["enabled"]) {
          try {
            m.enabled = e["enabled"].as<bool>();
          } catch (const YAML::Exception&) {
            throw std::runtime_error("flight.envelope.enabled: expected true or false");
          }
        }
        const std::string p = "flight.envelope.";
        number(e, "margin_px", p, &m.config.margin_px);
        number(e, "tilt_margin_rad", p, &m.config.tilt_margin_rad);
        number(e, "move_tilt_rad", p, &m.config.move_tilt_rad);
        number(e, "position_tolerance_m", p, &m.config.position_tolerance_m);
        number(e, "vertical_tolerance_m", p, &m.config.vertical_tolerance_m);
        number(e, "max_distance_m", p, &m.config.max_distance_m);
        number(e, "path_step_m", p, &m.config.path_step_m);
      }
    }
    protocol::FlightVolume v;
    if (const YAML::Node link = root["link"]) {
      const YAML::Node vol = link["flight_volume"];
      const std::string p = "link.flight_volume.";
      number(vol, "x_min_m", p, &v.x_min_m);
      number(vol, "x_max_m", p, &v.x_max_m);
      number(vol, "y_min_m", p, &v.y_min_m);
      number(vol, "y_max_m", p, &v.y_max_m);
      number(vol, "z_min_m", p, &v.z_min_m);
      number(vol, "z_max_m", p, &v.z_max_m);
    }
    if (auto e = v.validate()) throw std::runtime_error("link." + *e);
    m.flight_volume = box(v);
    m.suggestion_box = suggestionBox(m.flight_volume, min_takeoff, max_height);
  } catch (const YAML::Exception& e) {
    return R::failure(std::string("agent configuration: ") + e.what());
  } catch (const std::runtime_error& e) {
    return R::failure(std::string("agent configuration: ") + e.what());
  }
  if (auto e = m.config.validate()) return R::failure("agent configuration: " + *e);
  return m;
}

double VisibilityGrid::marginAt(double a_value, double b_value) const {
  const auto index = [](const GridAxis& g, double v) {
    if (g.count < 2) return std::abs(v - g.min) < 1e-9 ? 0 : -1;
    const double f = (v - g.min) / (g.max - g.min) * (g.count - 1);
    const long i = std::lround(f);
    return f < -0.5 || f > g.count - 0.5 ? -1
                                         : static_cast<int>(std::clamp<long>(i, 0, g.count - 1));
  };
  const int i = index(a, a_value), j = index(b, b_value);
  if (i < 0 || j < 0 || margin_px.size() != static_cast<std::size_t>(a.count) * b.count)
    return std::numeric_limits<double>::quiet_NaN();
  return margin_px[static_cast<std::size_t>(j) * a.count + i];
}

namespace {
// x: the flight volume and the pattern, grown by 0.5 m.
GridAxis xAxis(const EnvelopeModel& model, double cell_m) {
  double x_min = model.flight_volume.min().x();
  for (const auto& m : model.rig.markersWorld()) x_min = std::min(x_min, m.x());
  return axis(x_min - 0.5, model.flight_volume.max().x() + 0.5, cell_m);
}

}  // namespace

VisibilityGrid topViewGrid(const EnvelopeModel& model, const VisibilityEnvelope& envelope,
                           const SetpointPose& setpoint, double cell_m) {
  VisibilityGrid g;
  g.a = xAxis(model, cell_m);
  g.b = axis(model.flight_volume.min().y() - 0.5, model.flight_volume.max().y() + 0.5, cell_m);
  g.fixed = setpoint.position_m.z();
  g.yaw_rad = setpoint.yaw_rad;
  g.facing = model.facesPattern();
  envelope.topView(g.a, g.b, g.fixed, g.yaw_rad, &g.margin_px, model.rates.face_point_world_m);
  return g;
}

VisibilityGrid sideViewGrid(const EnvelopeModel& model, const VisibilityEnvelope& envelope,
                            const SetpointPose& setpoint, double cell_m) {
  VisibilityGrid g;
  g.a = xAxis(model, cell_m);
  g.b = axis(std::max(0.0, model.flight_volume.min().z() - 0.5),
             model.flight_volume.max().z() + 0.5, cell_m);
  g.fixed = setpoint.position_m.y();
  g.yaw_rad = setpoint.yaw_rad;
  g.facing = model.facesPattern();
  envelope.sideView(g.a, g.b, g.fixed, g.yaw_rad, &g.margin_px, model.rates.face_point_world_m);
  return g;
}

std::optional<std::string> checkTarget(const EnvelopeModel& model,
                                       const VisibilityEnvelope& envelope, const SetpointPose& from,
                                       const SetpointPose& to) {
  return envelope.checkMove(from.position_m, from.yaw_rad, to.position_m,
                            model.headingAt(to.position_m, to.yaw_rad), model.rates);
}

}  // namespace pingpose::gs

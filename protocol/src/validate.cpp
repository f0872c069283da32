#include "pingpose/protocol/validate.hpp"

#include "pingpose/common/range_check.hpp"

#include <cmath>

namespace pingpose::protocol {

std::optional<std::string> CommandBounds::validate() const {
  if (auto e = volume.validate()) return e;
  if (!(take_off_min_m >= 0 && take_off_min_m < volume.z_max_m))
    return "bounds.take_off_min_m must be in [0, flight_volume.z_max_m)";
  return CommandLimits::validate();
}

std::optional<std::string> CommandLimits::validate() const {
  if (!(gain_max > 0 && std::isfinite(gain_max))) return "bounds.gain_max must be positive";
  if (!(output_limit_max > 0)) return "bounds.output_limit_max must be positive";
  if (!(thumbnail_rate_max_hz > 0 && std::isfinite(thumbnail_rate_max_hz)))
    return "bounds.thumbnail_rate_max_hz must be positive";
  if (thumbnail_width_max_px < 16 || thumbnail_height_max_px < 12)
    return "bounds.thumbnail_width_max_px/height_max_px too small (min 16 x 12)";
  return std::nullopt;
}

std::optional<std::string> checkCommand(const Command& command, const CommandBounds& b) {
  return std::visit(
      [&](const auto& c) -> std::optional<std::string> {
        using T = std::decay_t<decltype(c)>;
        const FlightVolume& v = b.volume;
        if constexpr (std::is_same_v<T, TakeOffCmd>) {
          return rangeError("take_off", "height_m", c.height_m, b.take_off_min_m, v.z_max_m);
        } else if constexpr (std::is_same_v<T, SetSetpointCmd>) {
          if (auto e = rangeError("set_setpoint", "x_m", c.x_m, v.x_min_m, v.x_max_m)) return e;
          if (auto e = rangeError("set_setpoint", "y_m", c.y_m, v.y_min_m, v.y_max_m)) return e;
          if (auto e = rangeError("set_setpoint", "z_m", c.z_m, v.z_min_m, v.z_max_m)) return e;
          return rangeError("set_setpoint", "yaw_rad", c.yaw_rad, -2 * M_PI, 2 * M_PI);
        } else if constexpr (std::is_same_v<T, SetGainsCmd>) {
          if (auto e = rangeError("set_gains", "kp", c.kp, 0, b.gain_max)) return e;
          if (auto e = rangeError("set_gains", "ki", c.ki, 0, b.gain_max)) return e;
          if (auto e = rangeError("set_gains", "kd", c.kd, 0, b.gain_max)) return e;
          if (!c.limits_given) return std::nullopt;
          const double L = b.output_limit_max;
          if (auto e = rangeError("set_gains", "output_min", c.output_min, -L, L)) return e;
          if (auto e = rangeError("set_gains", "output_max", c.output_max, -L, L)) return e;
          if (auto e = rangeError("set_gains", "integral_limit", c.integral_limit, 0, L)) return e;
          if (!(c.output_min < c.output_max))
            return std::string("set_gains: output_min must be below output_max");
          return std::nullopt;
        } else if constexpr (std::is_same_v<T, SetThumbnailsCmd>) {
          if (auto e =
                  rangeError("set_thumbnails", "rate_hz", c.rate_hz, 0, b.thumbnail_rate_max_hz))
            return e;
          if (auto e = rangeError("set_thumbnails", "width_px", c.width_px, 16,
                                  b.thumbnail_width_max_px))
            return e;
          return rangeError("set_thumbnails", "height_px", c.height_px, 12,
                            b.thumbnail_height_max_px);
        } else if constexpr (std::is_same_v<T, SetColourThresholdsCmd>) {
          const char* n = "set_colour_thresholds";
          if (auto e = rangeError(n, "hue_min_deg", c.hue_min_deg, -180, 360)) return e;
          if (auto e = rangeError(n, "hue_max_deg", c.hue_max_deg, -180, 360)) return e;
          if (!(c.hue_min_deg < c.hue_max_deg && c.hue_max_deg - c.hue_min_deg <= 360))
            return std::string(n) + ": need hue_min_deg < hue_max_deg within 360 degrees";
          if (auto e = rangeError(n, "min_saturation", c.min_saturation, 0, 1)) return e;
          return rangeError(n, "min_value", c.min_value, 0, 1);
        } else {
          return std::nullopt;
        }
      },
      command.body);
}

}  // namespace pingpose::protocol

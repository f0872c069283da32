#include "pingpose/common/flight_volume.hpp"

#include <cmath>

namespace pingpose {

std::optional<std::string> FlightVolume::validate() const {
  for (double v : {x_min_m, x_max_m, y_min_m, y_max_m, z_min_m, z_max_m})
    if (!std::isfinite(v)) return "flight_volume: every bound must be finite";
  if (!(x_min_m < x_max_m)) return "flight_volume.x_min_m: must be below x_max_m";
  if (!(y_min_m < y_max_m)) return "flight_volume.y_min_m: must be below y_max_m";
  if (!(z_min_m < z_max_m)) return "flight_volume.z_min_m: must be below z_max_m";
  return std::nullopt;
}

}  // namespace pingpose

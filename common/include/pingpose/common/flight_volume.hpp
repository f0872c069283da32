#pragma once
// The box in the world frame W where set-points may lie: the link refuses set-points outside
// it, and the visibility envelope suggests in-view set-points only inside it.
#include <optional>
#include <string>

namespace pingpose {

// Axis-aligned, metres, W frame (docs/frames.md).
struct FlightVolume {
  double x_min_m = 0.3, x_max_m = 5.0;
  double y_min_m = -3.0, y_max_m = 3.0;
  double z_min_m = 0.0, z_max_m = 3.0;
  std::optional<std::string> validate() const;
};

}  // namespace pingpose

#pragma once
// The marker pattern: four balls L, M, R, S in the pattern frame P (docs/frames.md), metres.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>

#include "pingpose/common/result.hpp"

namespace pingpose {

enum class MarkerId : int { L = 0, M = 1, R = 2, S = 3 };
inline constexpr std::array<const char*, 4> kMarkerNames = {"L", "M", "R", "S"};

struct Pattern {
  double ball_diameter_m = 0.040;
  // Ball centres in P, indexed by MarkerId.
  std::array<Eigen::Vector3d, 4> markers_m{
      Eigen::Vector3d(0.0, -0.20, 0.0), Eigen::Vector3d(0.15, 0.0, 0.0),
      Eigen::Vector3d(0.0, 0.20, 0.0), Eigen::Vector3d(0.15, 0.30, 0.0)};
  // Largest in-plane rotation of the image (vehicle roll plus mount error) under which the
  // image sort order must not change; used by validate().
  double sort_margin_rad = 0.35;

  const Eigen::Vector3d& marker(MarkerId id) const { return markers_m[static_cast<int>(id)]; }

  // Empty when usable by the paper's P3P: all four present and finite, coplanar, M on the
  // perpendicular bisector of LR and off the LR line, and an unambiguous order along the
  // sort axis (LR direction). The message names the marker or key.
  std::optional<std::string> validate() const;

  // The frame the paper's P3P works in: origin at the midpoint of L and R, +y towards R,
  // +x towards M in the pattern plane, +z = x × y. Identity for the default pattern.
  Eigen::Isometry3d T_pattern_canonical() const;

  // Marker indices sorted by their coordinate along the sort axis (canonical +y): the order
  // in which the image points appear along the matching image axis.
  std::array<int, 4> sortOrder() const;
};

// Reads a pattern YAML file (ball_diameter, markers: {L, M, R, S: [x, y, z]}) and validates
// it. Errors name the file and the key.
Result<Pattern> loadPatternFile(const std::string& path);

// Path of resources/patterns/default.yaml in the source tree (compiled in).
std::string defaultPatternPath();
std::string resourceDir();

}  // namespace pingpose

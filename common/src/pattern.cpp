#include "pingpose/common/pattern.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "pingpose/common/yaml_io.hpp"

namespace pingpose {

std::string resourceDir() {
  return PINGPOSE_RESOURCE_DIR;
}
std::string defaultPatternPath() {
  return resourceDir() + "/patterns/default.yaml";
}

Eigen::Isometry3d Pattern::T_pattern_canonical() const {
  const Eigen::Vector3d& L = marker(MarkerId::L);
  const Eigen::Vector3d& R = marker(MarkerId::R);
  const Eigen::Vector3d origin = 0.5 * (L + R);
  const Eigen::Vector3d ey = (R - L).normalized();
  Eigen::Vector3d ex = marker(MarkerId::M) - origin;
  ex = (ex - ex.dot(ey) * ey).normalized();
  Eigen::Matrix3d rot;
  rot.col(0) = ex;
  rot.col(1) = ey;
  rot.col(2) = ex.cross(ey);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rot;
  T.translation() = origin;
  return T;
}

std::array<int, 4> Pattern::sortOrder() const {
  const Eigen::Isometry3d T_canonical_pattern = T_pattern_canonical().inverse();
  std::array<double, 4> y{};
  for (int i = 0; i < 4; ++i) y[i] = (T_canonical_pattern * markers_m[i]).y();
  std::array<int, 4> order{0, 1, 2, 3};
  std::sort(order.begin(), order.end(), [&](int a, int b) { return y[a] < y[b]; });
  return order;
}

std::optional<std::string> Pattern::validate() const {
  if (!(std::isfinite(ball_diameter_m) && ball_diameter_m > 0 && ball_diameter_m < 1.0))
    return std::string("ball_diameter: must be in (0, 1) m");
  for (int i = 0; i < 4; ++i)
    if (!markers_m[i].allFinite())
      return std::string("markers.") + kMarkerNames[i] + ": not finite";
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
      if ((markers_m[i] - markers_m[j]).norm() < ball_diameter_m)
        return std::string("markers.") + kMarkerNames[i] + " and markers." + kMarkerNames[j] +
               ": closer than one ball diameter (balls overlap)";
  const Eigen::Vector3d& L = marker(MarkerId::L);
  const Eigen::Vector3d& M = marker(MarkerId::M);
  const Eigen::Vector3d& R = marker(MarkerId::R);
  const Eigen::Vector3d& S = marker(MarkerId::S);
  const Eigen::Vector3d normal = (R - L).cross(M - L);
  if (normal.norm() < 1e-6 * (R - L).squaredNorm())
    return std::string("markers.M: lies on the line through L and R");
  // S may stand off the plane of L, M, R (a pattern without the planar ambiguity,
  // docs/pattern-build.md), but not so far that it leaves the pattern's footprint's scale.
  const double off_plane = std::abs((S - L).dot(normal.normalized()));
  if (off_plane > (R - L).norm())
    return "markers.S: " + std::to_string(off_plane * 1000.0) +
           " mm off the plane of L, M, R (at most |LR|)";
  const double asym = std::abs((M - L).norm() - (M - R).norm());
  if (asym > 5e-4)
    return "markers.M: not on the perpendicular bisector of LR (|ML| - |MR| = " +
           std::to_string(asym * 1000.0) + " mm); the paper's P3P needs it";
  // The image sort must give the same order for in-plane rotations up to sort_margin_rad.
  const Eigen::Isometry3d T_canonical_pattern = T_pattern_canonical().inverse();
  const std::array<int, 4> order = sortOrder();
  const double c = std::cos(sort_margin_rad), s = std::sin(sort_margin_rad);
  for (int k = 0; k + 1 < 4; ++k) {
    const Eigen::Vector3d a = T_canonical_pattern * markers_m[order[k]];
    const Eigen::Vector3d b = T_canonical_pattern * markers_m[order[k + 1]];
    const double margin = (b.y() - a.y()) * c - std::abs(b.x() - a.x()) * s;
    if (margin < ball_diameter_m)
      return std::string("markers.") + kMarkerNames[order[k]] + " and markers." +
             kMarkerNames[order[k + 1]] +
             ": order along the LR axis is ambiguous (separation along LR too small for the "
             "image sort under roll)";
  }
  return std::nullopt;
}

Result<Pattern> loadPatternFile(const std::string& path) {
  using R = Result<Pattern>;
  auto root = loadYamlFile(path);
  if (!root) return R::failure(root.error());
  Pattern p;
  auto d = readNumber(root.value(), "ball_diameter", path);
  if (!d) return R::failure(d.error());
  p.ball_diameter_m = d.value();
  const YAML::Node markers = root.value()["markers"];
  if (!markers || !markers.IsMap()) return R::failure(path + ": missing key 'markers'");
  for (int i = 0; i < 4; ++i) {
    auto v = readNumberList(markers, kMarkerNames[i], path + ": markers");
    if (!v) return R::failure(v.error());
    if (v->size() != 3)
      return R::failure(path + ": markers." + kMarkerNames[i] +
                        " must be 3 numbers [x, y, z], has " + std::to_string(v->size()));
    p.markers_m[i] = Eigen::Vector3d(v.value()[0], v.value()[1], v.value()[2]);
  }
  for (const auto& kv : markers) {
    const std::string key = kv.first.as<std::string>();
    if (key != "L" && key != "M" && key != "R" && key != "S")
      return R::failure(path + ": markers." + key + ": unknown marker (expected L, M, R, S)");
  }
  if (auto err = p.validate()) return R::failure(path + ": " + *err);
  return p;
}

}  // namespace pingpose

#include "pingpose/common/camera.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "pingpose/common/yaml_io.hpp"

namespace pingpose {

CameraModel CameraModel::defaultVga() {
  return withOpeningAngle(640, 480, 48.0 * M_PI / 180.0);
}

CameraModel CameraModel::withOpeningAngle(int width_px, int height_px, double fov_rad) {
  CameraModel c;
  c.width_px = width_px;
  c.height_px = height_px;
  c.fx_px = c.fy_px = 0.5 * width_px / std::tan(0.5 * fov_rad);
  c.cx_px = 0.5 * (width_px - 1);
  c.cy_px = 0.5 * (height_px - 1);
  return c;
}

bool CameraModel::hasDistortion() const {
  for (double d : distortion)
    if (d != 0.0) return true;
  return false;
}

std::optional<std::string> CameraModel::validate() const {
  if (width_px <= 0 || width_px > 16384) return "image_width must be in 1..16384";
  if (height_px <= 0 || height_px > 16384) return "image_height must be in 1..16384";
  if (!(std::isfinite(fx_px) && fx_px > 0)) return "camera_matrix: fx must be positive";
  if (!(std::isfinite(fy_px) && fy_px > 0)) return "camera_matrix: fy must be positive";
  if (!std::isfinite(cx_px) || !std::isfinite(cy_px))
    return "camera_matrix: principal point is not finite";
  for (double d : distortion)
    if (!std::isfinite(d)) return "distortion_coefficients: not finite";
  if (num_distortion != 0 && num_distortion != 4 && num_distortion != 5 && num_distortion != 8)
    return "distortion_coefficients: expected 4, 5 or 8 coefficients";
  return std::nullopt;
}

Eigen::Vector2d CameraModel::distortNormalized(const Eigen::Vector2d& xy) const {
  const double x = xy.x(), y = xy.y();
  const auto& k = distortion;
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial =
      (1.0 + k[0] * r2 + k[1] * r4 + k[4] * r6) / (1.0 + k[5] * r2 + k[6] * r4 + k[7] * r6);
  const double xd = x * radial + 2.0 * k[2] * x * y + k[3] * (r2 + 2.0 * x * x);
  const double yd = y * radial + k[2] * (r2 + 2.0 * y * y) + 2.0 * k[3] * x * y;
  return pixelOfNormalized({xd, yd});
}

Eigen::Vector2d CameraModel::undistortPixel(const Eigen::Vector2d& uv) const {
  Eigen::Vector2d xy = normalizedOfPixel(uv);
  if (!hasDistortion()) return xy;
  // Newton's method on distort(xy) = uv with a finite-difference Jacobian: robust for the
  // strong barrel distortion of wide lenses where the fixed-point iteration stalls.
  const double h = 1e-7;
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector2d f = distortNormalized(xy) - uv;
    if (f.squaredNorm() < 1e-24) break;
    Eigen::Matrix2d J;
    J.col(0) = (distortNormalized(xy + Eigen::Vector2d(h, 0)) -
                distortNormalized(xy - Eigen::Vector2d(h, 0))) /
               (2 * h);
    J.col(1) = (distortNormalized(xy + Eigen::Vector2d(0, h)) -
                distortNormalized(xy - Eigen::Vector2d(0, h))) /
               (2 * h);
    const double det = J.determinant();
    if (!(std::abs(det) > 1e-12)) break;
    xy -= J.inverse() * f;
    if (!xy.allFinite()) return normalizedOfPixel(uv);
  }
  return xy;
}

bool CameraModel::project(const Eigen::Vector3d& p, Eigen::Vector2d* uv) const {
  if (!(p.z() > 1e-9)) return false;
  const Eigen::Vector2d xy(p.x() / p.z(), p.y() / p.z());
  *uv = hasDistortion() ? distortNormalized(xy) : pixelOfNormalized(xy);
  return uv->allFinite();
}

Eigen::Vector3d CameraModel::bearing(const Eigen::Vector2d& uv) const {
  const Eigen::Vector2d xy = undistortPixel(uv);
  return Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
}

Result<CameraModel> loadCameraFile(const std::string& path) {
  using R = Result<CameraModel>;
  auto root = loadYamlFile(path);
  if (!root) return R::failure(root.error());
  const YAML::Node& n = root.value();
  CameraModel cam;
  auto w = readNumber(n, "image_width", path);
  if (!w) return R::failure(w.error());
  auto h = readNumber(n, "image_height", path);
  if (!h) return R::failure(h.error());
  cam.width_px = static_cast<int>(w.value());
  cam.height_px = static_cast<int>(h.value());

  const YAML::Node K = n["camera_matrix"];
  if (!K || !K.IsMap()) return R::failure(path + ": missing key 'camera_matrix' (with 'data')");
  auto kd = readNumberList(K, "data", path + ": camera_matrix");
  if (!kd) return R::failure(kd.error());
  if (kd->size() != 9)
    return R::failure(path + ": camera_matrix.data must hold 9 numbers, has " +
                      std::to_string(kd->size()));
  const auto& k = kd.value();
  cam.fx_px = k[0];
  cam.cx_px = k[2];
  cam.fy_px = k[4];
  cam.cy_px = k[5];
  if (k[1] != 0.0 || k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0)
    return R::failure(path + ": camera_matrix.data is not of the form [fx 0 cx 0 fy cy 0 0 1]");

  if (const YAML::Node model = n["distortion_model"]) {
    const std::string m = model.IsScalar() ? model.Scalar() : "";
    if (m != "plumb_bob" && m != "rational_polynomial")
      return R::failure(path + ": distortion_model '" + m +
                        "' is not supported (plumb_bob or rational_polynomial)");
  }
  if (const YAML::Node D = n["distortion_coefficients"]) {
    if (!D.IsMap()) return R::failure(path + ": distortion_coefficients must have 'data'");
    auto dd = readNumberList(D, "data", path + ": distortion_coefficients");
    if (!dd) return R::failure(dd.error());
    const std::size_t nd = dd->size();
    if (nd != 0 && nd != 4 && nd != 5 && nd != 8)
      return R::failure(path + ": distortion_coefficients.data must hold 4, 5 or 8 numbers, has " +
                        std::to_string(nd));
    for (std::size_t i = 0; i < nd; ++i) cam.distortion[i] = dd.value()[i];
    cam.num_distortion = static_cast<int>(nd);
  }
  if (auto err = cam.validate()) return R::failure(path + ": " + *err);
  return cam;
}

}  // namespace pingpose

#include "pingpose/eval/accuracy.hpp"

#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <vector>

namespace pingpose::eval {

namespace {

void accumulate(std::vector<double>& v, AxisStats* s) {
  if (v.empty()) return;
  double sum = 0, mx = 0;
  for (double x : v) {
    sum += x;
    mx = std::max(mx, x);
  }
  const double mean = sum / v.size();
  double var = 0;
  for (double x : v) var += (x - mean) * (x - mean);
  s->mean = mean;
  s->stddev = v.size() > 1 ? std::sqrt(var / (v.size() - 1)) : 0.0;
  s->max = mx;
}

}  // namespace

bool samplePose(const OperatingRange& r, const CameraModel& camera, const Pattern& pattern,
                const CameraMount& mount, const PatternPlacement& placement, std::mt19937_64* rng,
                Eigen::Isometry3d* T_world_body, Eigen::Isometry3d* T_camera_pattern) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uniform = [&](double a, double b) { return a + (b - a) * u01(*rng); };
  const double radius_m = 0.5 * pattern.ball_diameter_m;
  for (int attempt = 0; attempt < 1000; ++attempt) {
    // One draw per statement, z, y, x as the x86-64 build has always drawn them: the order of
    // function arguments is unspecified (GCC: last to first on x86-64, first to last on aarch64).
    const double pz = uniform(r.height_min_m, r.height_max_m);
    const double py = uniform(-r.lateral_max_m, r.lateral_max_m);
    const double px = uniform(r.distance_min_m, r.distance_max_m);
    const Eigen::Vector3d p(px, py, pz);
    const double yaw = kPi + uniform(-r.yaw_max_rad, r.yaw_max_rad);
    const double roll = uniform(-r.tilt_max_rad, r.tilt_max_rad);
    const double pitch = uniform(-r.tilt_max_rad, r.tilt_max_rad);
    const Eigen::Isometry3d Twb = makeT_world_body(p, roll, pitch, yaw);
    const Eigen::Isometry3d Tcp = sim::cameraFromVehicle(Twb, mount, placement);
    bool in_view = true;
    for (const auto& m : pattern.markers_m) {
      const Eigen::Vector3d pc = Tcp * m;
      Eigen::Vector2d uv;
      if (!camera.project(pc, &uv)) {
        in_view = false;
        break;
      }
      const double margin = r.image_margin_px + camera.fx_px * radius_m / pc.z();
      if (uv.x() < margin || uv.y() < margin || uv.x() > camera.width_px - 1 - margin ||
          uv.y() > camera.height_px - 1 - margin) {
        in_view = false;
        break;
      }
    }
    if (!in_view) continue;
    *T_world_body = Twb;
    *T_camera_pattern = Tcp;
    return true;
  }
  return false;
}

AccuracyReport measureAccuracy(const CameraModel& camera, const Pattern& pattern,
                               const EstimatorConfig& config, const AccuracyOptions& options) {
  AccuracyReport rep;
  sim::Renderer renderer(camera, pattern, options.render);
  Estimator estimator(camera, pattern, config);
  std::mt19937_64 rng(options.seed);
  std::array<std::vector<double>, 6> errs, errs_all;
  std::vector<double> centre_errs;
  cv::Mat image;
  sim::RenderTruth truth;
  double detect_sum = 0, pose_sum = 0;
  for (int i = 0; i < options.frames; ++i) {
    Eigen::Isometry3d Twb, Tcp;
    if (!samplePose(options.range, camera, pattern, config.mount, config.placement, &rng, &Twb,
                    &Tcp))
      continue;
    renderer.render(Tcp, options.seed * 1000003ULL + i, &image, &truth);
    ImageView view{image.data, image.cols, image.rows, static_cast<int>(image.step[0]),
                   options.render.format};
    const Estimate& e = estimator.process(view);
    ++rep.frames;
    detect_sum += e.detect_us;
    pose_sum += e.pose_us;
    if (!e.found) continue;
    ++rep.found;
    const Eigen::Vector3d dp = e.T_world_body.translation() - Twb.translation();
    const Eigen::Vector3d rpy_est = rollPitchYaw(e.T_world_body.linear());
    const Eigen::Vector3d rpy_true = rollPitchYaw(Twb.linear());
    std::array<double, 6> err;
    for (int k = 0; k < 3; ++k) err[k] = std::abs(dp[k]);
    for (int k = 0; k < 3; ++k) err[3 + k] = std::abs(wrapAngle(rpy_est[k] - rpy_true[k]));
    for (int k = 0; k < 6; ++k) errs_all[k].push_back(err[k]);
    if (dp.norm() > 0.1) {
      ++rep.wrong;
      continue;
    }
    for (int k = 0; k < 6; ++k) errs[k].push_back(err[k]);
    for (int m = 0; m < 4; ++m)
      centre_errs.push_back((e.pose.image_px[m] - truth.marker_px[m]).norm());
  }
  for (int k = 0; k < 6; ++k) accumulate(errs[k], &rep.error[k]);
  for (int k = 0; k < 6; ++k) accumulate(errs_all[k], &rep.error_all[k]);
  accumulate(centre_errs, &rep.centre_error_px);
  if (rep.frames > 0) {
    rep.mean_detect_us = detect_sum / rep.frames;
    rep.mean_pose_us = pose_sum / rep.frames;
  }
  return rep;
}

std::string AccuracyReport::markdownHeader() {
  return "| configuration | frames | found | wrong | x cm | y cm | z cm | roll deg | pitch deg | "
         "yaw deg | centre px | x / y / z cm, all found |\n"
         "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
}

std::string AccuracyReport::markdownRow(const std::string& label) const {
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "| %s | %d | %.1f %% | %d | %.2f ± %.2f | %.2f ± %.2f | %.2f ± %.2f | %.3f ± %.3f | "
      "%.3f ± %.3f | %.3f ± %.3f | %.3f | %.2f / %.2f / %.2f |\n",
      label.c_str(), frames, frames ? 100.0 * found / frames : 0.0, wrong, 100 * error[0].mean,
      100 * error[0].stddev, 100 * error[1].mean, 100 * error[1].stddev, 100 * error[2].mean,
      100 * error[2].stddev, radToDeg(error[3].mean), radToDeg(error[3].stddev),
      radToDeg(error[4].mean), radToDeg(error[4].stddev), radToDeg(error[5].mean),
      radToDeg(error[5].stddev), centre_error_px.mean, 100 * error_all[0].mean,
      100 * error_all[1].mean, 100 * error_all[2].mean);
  return buf;
}

}  // namespace pingpose::eval

#include "pingpose/eval/accuracy.hpp"

#include <algorithm>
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

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

void placeDistractors(int n, const CameraModel& camera, const Eigen::Isometry3d& T_camera_pattern,
                      const sim::RenderTruth& truth, std::uint64_t seed,
                      std::vector<sim::Distractor>* out) {
  out->clear();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Eigen::Isometry3d T_pattern_camera = T_camera_pattern.inverse(Eigen::Isometry);
  const double diameters[] = {0.04, 0.04, 0.03, 0.05, 0.06, 0.02};
  for (int tries = 0; tries < 50 * n && static_cast<int>(out->size()) < n; ++tries) {
    const double u = u01(rng) * (camera.width_px - 1), v = u01(rng) * (camera.height_px - 1);
    const double range = 0.4 + 4.6 * u01(rng);
    const double diameter = diameters[static_cast<std::size_t>(u01(rng) * 6) % 6];
    const Eigen::Vector2d xy = camera.normalizedOfPixel(Eigen::Vector2d(u, v));
    const Eigen::Vector3d c = range * Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
    const double r_px = camera.fx_px * 0.5 * diameter / c.z();
    bool clear = true;
    for (int m = 0; m < 4; ++m)
      clear = clear && (Eigen::Vector2d(u, v) - truth.marker_px[m]).norm() >
                           r_px + truth.marker_radius_px[m] + 2.0;
    if (!clear) continue;
    sim::Distractor d;
    d.centre_pattern_m = T_pattern_camera * c;
    d.diameter_m = diameter;
    // Orange of slightly different hues and brightness, all inside the ball thresholds.
    d.bgr = Eigen::Vector3d(0.02, 0.22 + 0.16 * u01(rng), 0.8 + 0.15 * u01(rng));
    out->push_back(d);
  }
}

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
  sim::RenderConfig render_config = options.render;
  Estimator estimator(camera, pattern, config);
  std::vector<double> times, position_errs;
  double candidates_sum = 0, subsets_sum = 0;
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
    const std::uint64_t frame_seed = options.seed * 1000003ULL + i;
    if (options.distractor_balls > 0) {
      placeDistractors(options.distractor_balls, camera, Tcp, renderer.truthFor(Tcp),
                       frame_seed ^ 0xD1B54A32D192ED03ULL, &render_config.distractors);
      renderer.setConfig(render_config);
    }
    renderer.render(Tcp, frame_seed, &image, &truth);
    ImageView view{image.data, image.cols, image.rows, static_cast<int>(image.step[0]),
                   options.render.format};
    const Estimate& e = estimator.process(view);
    ++rep.frames;
    detect_sum += e.detect_us;
    pose_sum += e.pose_us;
    times.push_back(e.detect_us + e.pose_us);
    candidates_sum += e.detection.num_candidates;
    subsets_sum += e.subsets_solved;
    if (!e.found) continue;
    ++rep.found;
    const Eigen::Vector3d dp = e.T_world_body.translation() - Twb.translation();
    const Eigen::Vector3d rpy_est = rollPitchYaw(e.T_world_body.linear());
    const Eigen::Vector3d rpy_true = rollPitchYaw(Twb.linear());
    std::array<double, 6> err;
    for (int k = 0; k < 3; ++k) err[k] = std::abs(dp[k]);
    for (int k = 0; k < 3; ++k) err[3 + k] = std::abs(wrapAngle(rpy_est[k] - rpy_true[k]));
    for (int k = 0; k < 6; ++k) errs_all[k].push_back(err[k]);
    position_errs.push_back(dp.norm());
    const Eigen::AngleAxisd rotation_error(e.T_world_body.linear().transpose() * Twb.linear());
    if (dp.norm() > 0.1 || std::abs(rotation_error.angle()) > degToRad(5.0)) ++rep.gross;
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
    rep.mean_candidates = candidates_sum / rep.frames;
    rep.mean_subsets = subsets_sum / rep.frames;
  }
  rep.position_error_p99_m = percentile(position_errs, 0.99);
  rep.time_median_us = percentile(times, 0.5);
  rep.time_p99_us = percentile(times, 0.99);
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

namespace pingpose::eval {

std::string AccuracyReport::selectionHeader() {
  return "| configuration | frames | found | gross (> 10 cm or 5°) | p99 position error cm | "
         "candidates | subsets | time median µs | time p99 µs |\n"
         "|---|---|---|---|---|---|---|---|---|\n";
}

std::string AccuracyReport::selectionRow(const std::string& label) const {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "| %s | %d | %.1f %% | %d (%.2f %%) | %.2f | %.1f | %.1f | %.0f | %.0f |\n",
                label.c_str(), frames, frames ? 100.0 * found / frames : 0.0, gross,
                found ? 100.0 * gross / found : 0.0, 100 * position_error_p99_m, mean_candidates,
                mean_subsets, time_median_us, time_p99_us);
  return buf;
}

}  // namespace pingpose::eval

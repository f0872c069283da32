// pingpose-sequence-demo: renders a flight-like camera sequence (take-off, hover with
// manoeuvres, landing) of the default rig and runs the estimator on every frame, printing
// poses against truth and the per-stage timing. Until the closed loop lands this is the
// project's main job.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "pingpose/estimator/estimator.hpp"
#include "pingpose/sim/renderer.hpp"

namespace {

using namespace pingpose;

// A scripted trajectory: 2 s take-off to the paper's hover point, 8 s of manoeuvres
// (circles, yaw swings, tilts as a flying vehicle has), 2 s landing.
Eigen::Isometry3d trajectory(double t, double* phase_height) {
  const Eigen::Vector3d hover(1.6, 0.0, 0.8);
  Eigen::Vector3d p = hover;
  double yaw = kPi, roll = 0, pitch = 0;
  if (t < 2.0) {
    p.z() = 0.15 + (0.8 - 0.15) * (t / 2.0);
  } else if (t < 10.0) {
    const double s = t - 2.0;
    p.x() += 0.5 * std::sin(0.8 * s);
    p.y() += 0.6 * std::sin(0.5 * s);
    p.z() += 0.3 * std::sin(1.1 * s);
    yaw += 0.35 * std::sin(0.9 * s);
    roll = 0.12 * std::sin(1.7 * s);
    pitch = 0.10 * std::cos(1.3 * s);
  } else {
    p.z() = 0.8 - (0.8 - 0.15) * std::min(1.0, (t - 10.0) / 2.0);
  }
  *phase_height = p.z();
  return makeT_world_body(p, roll, pitch, yaw);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const int every = argc > 1 ? std::max(1, std::atoi(argv[1])) : 30;
  const CameraModel camera = CameraModel::defaultVga();
  const Pattern pattern;
  EstimatorConfig config;
  sim::RenderConfig render_config;
  render_config.motion_blur_samples = 3;
  sim::Renderer renderer(camera, pattern, render_config);
  Estimator estimator(camera, pattern, config);

  const double fps = 60.0, duration_s = 12.0, exposure_s = 0.004;
  std::vector<double> detect_us, pose_us, err_cm;
  int found = 0, frames = 0;
  cv::Mat image;
  sim::RenderTruth truth;
  std::printf("pingpose estimator demo: %g s rendered flight at %g fps, VGA rggb, default rig\n",
              duration_s, fps);
  std::printf("%6s %8s %26s %26s %6s %8s\n", "t s", "found", "estimate x y z (m) yaw", "truth",
              "conf", "time us");
  for (int i = 0; i < static_cast<int>(duration_s * fps); ++i) {
    const double t = i / fps;
    double h;
    const Eigen::Isometry3d open = trajectory(t, &h), close = trajectory(t + exposure_s, &h);
    renderer.render(sim::cameraFromVehicle(open), sim::cameraFromVehicle(close), 1000 + i, &image,
                    &truth);
    const ImageView view{image.data, image.cols, image.rows, static_cast<int>(image.step[0]),
                         render_config.format};
    const Estimate& e = estimator.process(view);
    ++frames;
    detect_us.push_back(e.detect_us);
    pose_us.push_back(e.pose_us);
    const Eigen::Isometry3d truth_body = trajectory(t + 0.5 * exposure_s, &h);
    if (e.found) {
      ++found;
      err_cm.push_back(100.0 * (e.T_world_body.translation() - truth_body.translation()).norm());
    }
    if (i % every == 0) {
      const Eigen::Vector3d pe = e.T_world_body.translation(), pt = truth_body.translation();
      const double ye = rollPitchYaw(e.T_world_body.linear())[2];
      const double yt = rollPitchYaw(truth_body.linear())[2];
      if (e.found)
        std::printf("%6.2f %8s %6.3f %6.3f %6.3f %6.1f %6.3f %6.3f %6.3f %6.1f %6.3f %8.1f\n", t,
                    "yes", pe.x(), pe.y(), pe.z(), radToDeg(ye), pt.x(), pt.y(), pt.z(),
                    radToDeg(yt), e.confidence, e.detect_us + e.pose_us);
      else
        std::printf("%6.2f %8s %-26s %6.3f %6.3f %6.3f %6.1f %6s %8.1f\n", t, "no", e.reason,
                    pt.x(), pt.y(), pt.z(), radToDeg(yt), "-", e.detect_us + e.pose_us);
    }
  }
  std::printf("\nframes %d, found %d (%.1f %%); position error median %.2f cm, max %.2f cm\n",
              frames, found, 100.0 * found / frames, median(err_cm),
              err_cm.empty() ? 0.0 : *std::max_element(err_cm.begin(), err_cm.end()));
  std::printf(
      "timing per frame: detection median %.1f us, pose median %.2f us (paper: 9 ms + 6 "
      "ms on a 600 MHz Cortex-A8)\n",
      median(detect_us), median(pose_us));
  return found > frames / 2 ? 0 : 1;
}

// The estimator's benchmarks with their baselines, measured in the same run on the same
// inputs (docs/benchmarks.md; run with scripts/bench.sh):
//   detection on rendered VGA / 720p / 1080p raw frames, and a plain OpenCV pipeline;
//   the paper's P3P, the full P4P, and cv::solvePnP (P3P, AP3P, IPPE, SQPNP) on the same points;
//   detection + pose against AprilTag 3 (tag36h11) detection + estimate_tag_pose.
// Error counters (pos_err_mm) are means over the same inputs.
#include <apriltag/apriltag.h>
#include <apriltag/apriltag_pose.h>
#include <apriltag/tag36h11.h>
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "pingpose/common/image_cv.hpp"
#include "pingpose/eval/accuracy.hpp"
#include "pingpose/pose/p3p.hpp"

namespace {

using namespace pingpose;

struct Frame {
  CameraModel camera;
  cv::Mat raw;
  sim::RenderTruth truth;
};

// The pattern at the paper's hover point (1.6 m in front, 0.8 m high) at a given resolution
// with the rig's 48 deg opening angle across the long side. The camera is mounted upright, so
// the short side of a 16:9 frame spans the pattern's width: at 1.6 m it sees only +-0.40 m and
// S (0.30 m out) falls on the border, so 16:9 frames are rendered from 2.2 m (+-0.55 m).
double hoverDistance(int width, int height) {
  return width * 3 == height * 4 ? 1.6 : 2.2;
}
Eigen::Isometry3d hoverPose(int width, int height) {
  return makeT_world_body({hoverDistance(width, height), 0.0, 0.8}, 0.02, -0.03, kPi + 0.05);
}

const Frame& hoverFrame(int width, int height) {
  static std::vector<std::pair<int, Frame>> cache;
  for (auto& [w, f] : cache)
    if (w == width) return f;
  Frame f;
  f.camera = CameraModel::withOpeningAngle(width, height, degToRad(48.0));
  sim::Renderer renderer(f.camera, Pattern{}, sim::RenderConfig{});
  renderer.render(sim::cameraFromVehicle(hoverPose(width, height)), 42, &f.raw, &f.truth);
  cache.emplace_back(width, std::move(f));
  return cache.back().second;
}

ImageView viewOf(const cv::Mat& m, PixelFormat f) {
  return ImageView{m.data, m.cols, m.rows, static_cast<int>(m.step[0]), f};
}

int heightFor(int width) {
  return width == 640 ? 480 : width * 9 / 16;
}

void BM_Detect(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0));
  const Frame& f = hoverFrame(w, heightFor(w));
  MarkerDetector detector(DetectorConfig{}, f.camera);
  DetectionResult result;
  const ImageView view = viewOf(f.raw, PixelFormat::kRggb);
  for (auto _ : state) {
    detector.detect(view, &result);
    benchmark::DoNotOptimize(result.num_markers);
  }
  state.counters["markers"] = result.num_markers;
  state.counters["regions"] = result.regions;
  state.counters["circular"] = result.circular_regions;
}
BENCHMARK(BM_Detect)->Arg(640)->Arg(1280)->Arg(1920)->Unit(benchmark::kMicrosecond);

// The pipeline a user would write with OpenCV alone.
struct OpenCvPipeline {
  cv::Mat bgr, hsv, mask;
  std::vector<std::vector<cv::Point>> contours;
  std::vector<std::pair<double, cv::Point2f>> circles;
  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> image;
  cv::Mat K, rvec, tvec;
  OpenCvPipeline(const CameraModel& c) {
    K = (cv::Mat_<double>(3, 3) << c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1);
    for (const auto& m : Pattern{}.markers_m) object.emplace_back(m.x(), m.y(), m.z());
  }
  bool run(const cv::Mat& raw) {
    cv::cvtColor(raw, bgr, bayerToBgrCode(PixelFormat::kRggb));
    cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
    cv::inRange(hsv, cv::Scalar(3, 110, 50), cv::Scalar(22, 255, 255), mask);
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    circles.clear();
    for (const auto& c : contours) {
      if (c.size() < 8) continue;
      cv::Point2f centre;
      float radius;
      cv::minEnclosingCircle(c, centre, radius);
      circles.emplace_back(cv::contourArea(c), centre);
    }
    if (circles.size() < 4) return false;
    std::partial_sort(circles.begin(), circles.begin() + 4, circles.end(),
                      [](const auto& a, const auto& b) { return a.first > b.first; });
    image.clear();
    for (int i = 0; i < 4; ++i) image.push_back(circles[i].second);
    // Sort along image v (the default mount's sort axis): L, M, R, S.
    std::sort(image.begin(), image.end(), [](auto& a, auto& b) { return a.y < b.y; });
    return cv::solvePnP(object, image, K, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE);
  }
};

void BM_OpenCvPipeline(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0));
  const Frame& f = hoverFrame(w, heightFor(w));
  OpenCvPipeline pipeline(f.camera);
  bool ok = false;
  for (auto _ : state) {
    ok = pipeline.run(f.raw);
    benchmark::DoNotOptimize(ok);
  }
  state.counters["found"] = ok;
}
BENCHMARK(BM_OpenCvPipeline)->Arg(640)->Arg(1280)->Arg(1920)->Unit(benchmark::kMicrosecond);

// 256 exact-correspondence problems over the operating range, with 0.3 px pixel noise.
struct PointSet {
  std::array<Eigen::Vector2d, 4> px;  // L, M, R, S
  Eigen::Isometry3d T_pattern_camera;
};
const std::vector<PointSet>& pointSets() {
  static std::vector<PointSet> sets = [] {
    std::vector<PointSet> out;
    const CameraModel cam = CameraModel::defaultVga();
    const Pattern pattern;
    std::mt19937_64 rng(11);
    std::normal_distribution<double> noise(0.0, 0.3);
    for (int i = 0; i < 256; ++i) {
      Eigen::Isometry3d Twb, Tcp;
      if (!eval::samplePose(eval::OperatingRange{}, cam, pattern, CameraMount{}, PatternPlacement{},
                            &rng, &Twb, &Tcp))
        continue;
      PointSet s;
      for (int m = 0; m < 4; ++m) {
        cam.project(Tcp * pattern.markers_m[m], &s.px[m]);
        s.px[m] += Eigen::Vector2d(noise(rng), noise(rng));
      }
      s.T_pattern_camera = Tcp.inverse();
      out.push_back(s);
    }
    return out;
  }();
  return sets;
}

void BM_P3P(benchmark::State& state) {
  const CameraModel cam = CameraModel::defaultVga();
  const auto& sets = pointSets();
  std::vector<std::array<Eigen::Vector3d, 3>> bearings;
  for (const auto& s : sets)
    bearings.push_back({cam.bearing(s.px[0]), cam.bearing(s.px[1]), cam.bearing(s.px[2])});
  std::array<P3PSolution, 4> sol;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& b = bearings[i++ % bearings.size()];
    benchmark::DoNotOptimize(solveP3P(b[0], b[1], b[2], 0.20, 0.15, &sol));
  }
}
BENCHMARK(BM_P3P);

void BM_P4P(benchmark::State& state) {
  const CameraModel cam = CameraModel::defaultVga();
  PoseSolver solver(cam, Pattern{}, PoseConfig{});
  const auto& sets = pointSets();
  std::size_t i = 0;
  double err = 0;
  int n = 0;
  for (auto _ : state) {
    const auto& s = sets[i++ % sets.size()];
    const PoseEstimate e = solver.solve(s.px);
    benchmark::DoNotOptimize(e.confidence);
    if (n < static_cast<int>(sets.size())) {
      err += (e.T_pattern_camera.translation() - s.T_pattern_camera.translation()).norm();
      ++n;
    }
  }
  state.counters["pos_err_mm"] = n ? 1000.0 * err / n : 0.0;
}
BENCHMARK(BM_P4P);

void BM_SolvePnP(benchmark::State& state) {
  const int method = static_cast<int>(state.range(0));
  const CameraModel cam = CameraModel::defaultVga();
  const cv::Mat K =
      (cv::Mat_<double>(3, 3) << cam.fx_px, 0, cam.cx_px, 0, cam.fy_px, cam.cy_px, 0, 0, 1);
  std::vector<cv::Point3d> object;
  for (const auto& m : Pattern{}.markers_m) object.emplace_back(m.x(), m.y(), m.z());
  const auto& sets = pointSets();
  std::vector<std::vector<cv::Point2d>> images;
  for (const auto& s : sets) {
    std::vector<cv::Point2d> im;
    for (const auto& p : s.px) im.emplace_back(p.x(), p.y());
    images.push_back(im);
  }
  cv::Mat rvec, tvec, R;
  std::size_t i = 0;
  double err = 0;
  int n = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % sets.size();
    const bool ok = cv::solvePnP(object, images[k], K, cv::noArray(), rvec, tvec, false, method);
    benchmark::DoNotOptimize(ok);
    if (n < static_cast<int>(sets.size())) {
      state.PauseTiming();
      if (ok) {
        cv::Rodrigues(rvec, R);
        Eigen::Matrix3d Re;
        Eigen::Vector3d te;
        for (int r = 0; r < 3; ++r) {
          te[r] = tvec.at<double>(r);
          for (int c = 0; c < 3; ++c) Re(r, c) = R.at<double>(r, c);
        }
        const Eigen::Vector3d position = -Re.transpose() * te;  // camera centre in P
        err += std::min(1.0, (position - sets[k].T_pattern_camera.translation()).norm());
      } else {
        err += 1.0;
      }
      ++n;
      state.ResumeTiming();
    }
  }
  state.counters["pos_err_mm"] = n ? 1000.0 * err / n : 0.0;
}
BENCHMARK(BM_SolvePnP)
    ->ArgName("method")
    ->Arg(cv::SOLVEPNP_P3P)
    ->Arg(cv::SOLVEPNP_AP3P)
    ->Arg(cv::SOLVEPNP_IPPE)
    ->Arg(cv::SOLVEPNP_SQPNP);

void BM_DetectAndPose(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0));
  const Frame& f = hoverFrame(w, heightFor(w));
  Estimator estimator(f.camera, Pattern{}, EstimatorConfig{});
  const ImageView view = viewOf(f.raw, PixelFormat::kRggb);
  const Estimate* e = nullptr;
  for (auto _ : state) {
    e = &estimator.process(view);
    benchmark::DoNotOptimize(e->found);
  }
  state.counters["found"] = e && e->found;
  if (e && !e->found) state.SetLabel(e->reason);
}
BENCHMARK(BM_DetectAndPose)->Arg(640)->Arg(1920)->Unit(benchmark::kMicrosecond);

// AprilTag 3: one 0.16 m tag36h11 where the pattern hangs, seen from the same pose, pasted
// into the same rendered frame (grey, which AprilTag takes; the conversion is not timed).
struct AprilTagScene {
  cv::Mat grey;
  apriltag_family_t* family = nullptr;
  apriltag_detector_t* detector = nullptr;
  apriltag_detection_info_t info{};
};
AprilTagScene* aprilTagScene(int width) {
  static std::vector<std::pair<int, AprilTagScene*>> cache;
  for (auto& [w, s] : cache)
    if (w == width) return s;
  auto* s = new AprilTagScene;  // lives for the process, like the benchmark registry
  const Frame& f = hoverFrame(width, heightFor(width));
  cv::cvtColor(f.raw, s->grey, cv::COLOR_BayerBG2GRAY);
  s->family = tag36h11_create();
  image_u8_t* tag = apriltag_to_image(s->family, 0);
  cv::Mat tag_img(tag->height, tag->width, CV_8UC1, tag->buf, tag->stride);
  const double tag_size_m = 0.16;  // black square edge; the tag image has a 1-cell white border
  const int cells = tag->width;    // 10 for tag36h11 including the white border
  const double cell_m = tag_size_m / (cells - 2);
  const double half = 0.5 * cells * cell_m;
  const Eigen::Isometry3d Tcp = sim::cameraFromVehicle(hoverPose(width, heightFor(width)));
  std::vector<cv::Point2f> src = {
      {0, 0}, {float(cells), 0}, {float(cells), float(cells)}, {0, float(cells)}};
  std::vector<cv::Point2f> dst;
  for (const auto& c : src) {
    // Tag image x along pattern +y, image y along pattern +x (down in the world).
    const Eigen::Vector3d p(-half + c.y * cell_m, -half + c.x * cell_m, 0.0);
    Eigen::Vector2d uv;
    f.camera.project(Tcp * p, &uv);
    dst.emplace_back(uv.x() + 0.5, uv.y() + 0.5);
  }
  const cv::Mat H = cv::getPerspectiveTransform(src, dst);
  cv::Mat warped, mask;
  cv::Mat tag_f;
  tag_img.convertTo(tag_f, CV_8U);
  cv::warpPerspective(tag_f, warped, H, s->grey.size(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
  cv::warpPerspective(cv::Mat(cells, cells, CV_8UC1, cv::Scalar(255)), mask, H, s->grey.size(),
                      cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
  warped.copyTo(s->grey, mask);
  image_u8_destroy(tag);
  s->detector = apriltag_detector_create();
  apriltag_detector_add_family(s->detector, s->family);
  s->detector->nthreads = 1;  // the estimator is single-threaded too
  s->info.tagsize = tag_size_m;
  s->info.fx = f.camera.fx_px;
  s->info.fy = f.camera.fy_px;
  s->info.cx = f.camera.cx_px;
  s->info.cy = f.camera.cy_px;
  cache.emplace_back(width, s);
  return s;
}

void BM_AprilTag(benchmark::State& state) {
  AprilTagScene* s = aprilTagScene(static_cast<int>(state.range(0)));
  image_u8_t im{s->grey.cols, s->grey.rows, static_cast<int32_t>(s->grey.step[0]), s->grey.data};
  int found = 0;
  for (auto _ : state) {
    zarray_t* detections = apriltag_detector_detect(s->detector, &im);
    found = zarray_size(detections);
    for (int i = 0; i < found; ++i) {
      apriltag_detection_t* det;
      zarray_get(detections, i, &det);
      s->info.det = det;
      apriltag_pose_t pose;
      benchmark::DoNotOptimize(estimate_tag_pose(&s->info, &pose));
      // Debian's libapriltag does not export matd_destroy; a matd_t is one calloc'd block.
      free(pose.R);
      free(pose.t);
    }
    apriltag_detections_destroy(detections);
  }
  state.counters["tags"] = found;
}
BENCHMARK(BM_AprilTag)->Arg(640)->Arg(1920)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

// The estimator's benchmarks with their baselines, measured in the same run on the same
// inputs (docs/benchmarks.md; run with scripts/bench.sh):
//   detection on rendered VGA / 720p / 1080p raw frames, and a plain OpenCV pipeline;
//   the paper's P3P, the full P4P, and cv::solvePnP (P3P, AP3P, IPPE, SQPNP) on the same
//   10 000 distinct point sets, exact and noisy, with the fraction each solves validly;
//   detection + pose against AprilTag 3 (tag36h11) detection + estimate_tag_pose.
// Validity counters (valid, pos_err_mm) are over all of the same inputs, computed untimed.
#include <apriltag/apriltag.h>
#include <apriltag/apriltag_pose.h>
#include <apriltag/tag36h11.h>
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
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

// The pose benchmarks' problems: kNumProblems distinct poses drawn over the operating range
// (seeded), the four markers projected exactly (noise_mpx 0) or with Gaussian pixel noise of
// noise_mpx / 1000 px per axis. Made once, outside the timed loops, and cycled in order: a few
// hundred repeated problems let the branch predictor learn the sequence and flatter every
// solver with data-dependent branches (ours most), so there are more than it can learn.
constexpr int kNumProblems = 10000;
constexpr int kNoiseMpx = 300;  // 0.3 px, about twice the detector's centre error far out

struct PoseProblems {
  std::vector<std::array<Eigen::Vector2d, 4>> px;  // L, M, R, S
  std::vector<Eigen::Vector3d> position_m;         // truth: the camera centre in P
};

const PoseProblems& poseProblems(int noise_mpx) {
  static std::vector<std::pair<int, PoseProblems>> cache;
  for (const auto& [n, p] : cache)
    if (n == noise_mpx) return p;
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  // The same poses for every noise level: the pose stream and the noise stream are apart.
  std::mt19937_64 pose_rng(11), noise_rng(12);
  std::normal_distribution<double> noise(0.0, 1e-3 * noise_mpx);
  PoseProblems out;
  while (static_cast<int>(out.px.size()) < kNumProblems) {
    Eigen::Isometry3d Twb, Tcp;
    if (!eval::samplePose(eval::OperatingRange{}, cam, pattern, CameraMount{}, PatternPlacement{},
                          &pose_rng, &Twb, &Tcp))
      continue;
    std::array<Eigen::Vector2d, 4> px;
    for (int m = 0; m < 4; ++m) {
      cam.project(Tcp * pattern.markers_m[m], &px[m]);
      if (noise_mpx > 0) px[m] += Eigen::Vector2d(noise(noise_rng), noise(noise_rng));
    }
    out.px.push_back(px);
    out.position_m.push_back(Tcp.inverse(Eigen::Isometry).translation());
  }
  cache.emplace_back(noise_mpx, std::move(out));
  return cache.back().second;
}

// A solution is valid when its camera centre is within this of the truth: on exact data a
// correct solver is off by ~1e-9 m, so 1 mm separates round-off from a wrong pose; under
// 0.3 px noise, 10 cm is the accuracy sweep's "wrong" threshold (beyond the noise's spread,
// a different least-squares optimum or a solver failure).
double validTolerance(int noise_mpx) {
  return noise_mpx == 0 ? 1e-3 : 0.1;
}

// Validity over all problems, computed once per solver and noise level (the solvers are
// deterministic) before the timed loop: the fraction of problems with a valid solution and
// the mean position error, each capped at 1 m (no solution counts 1 m), and the fraction of
// gross errors (over 10 cm or no solution).
struct Validity {
  double valid = 0, pos_err_mm = 0, gross = 0;
};
template <class ErrorOf>  // ErrorOf(k): position error (m) of problem k, infinite if none
Validity validity(const std::string& key, int noise_mpx, ErrorOf error_of) {
  static std::vector<std::pair<std::string, Validity>> cache;
  for (const auto& [k, v] : cache)
    if (k == key) return v;
  const double tol = validTolerance(noise_mpx);
  int valid = 0, gross = 0;
  double err = 0;
  for (int k = 0; k < kNumProblems; ++k) {
    const double e = error_of(k);
    valid += e <= tol;
    gross += !(e <= 0.1);
    err += std::min(1.0, e);
  }
  const Validity v{static_cast<double>(valid) / kNumProblems, 1000.0 * err / kNumProblems,
                   static_cast<double>(gross) / kNumProblems};
  cache.emplace_back(key, v);
  return v;
}

void setValidity(benchmark::State& state, const Validity& v) {
  state.counters["valid"] = v.valid;
  state.counters["pos_err_mm"] = v.pos_err_mm;
  state.counters["gross"] = v.gross;
}

// The paper's P3P on L, M, R alone: valid when any of its solutions is (S, which picks one,
// is the P4P's part).
void BM_P3P(benchmark::State& state) {
  const int noise_mpx = static_cast<int>(state.range(0));
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  const Eigen::Isometry3d T_canonical_pattern = pattern.T_pattern_canonical().inverse();
  const double half_base = 0.5 * (pattern.marker(MarkerId::R) - pattern.marker(MarkerId::L)).norm();
  const double offset = (T_canonical_pattern * pattern.marker(MarkerId::M)).x();
  const PoseProblems& problems = poseProblems(noise_mpx);
  std::vector<std::array<Eigen::Vector3d, 3>> bearings;
  for (const auto& px : problems.px)
    bearings.push_back({cam.bearing(px[0]), cam.bearing(px[1]), cam.bearing(px[2])});
  std::array<P3PSolution, 4> sol;
  setValidity(state, validity("P3P/" + std::to_string(noise_mpx), noise_mpx, [&](int k) {
                const auto& b = bearings[k];
                const int n = solveP3P(b[0], b[1], b[2], half_base, offset, &sol);
                const Eigen::Vector3d truth = T_canonical_pattern * problems.position_m[k];
                double best = std::numeric_limits<double>::infinity();
                for (int j = 0; j < n; ++j)
                  best = std::min(best, (sol[j].position_canonical_m - truth).norm());
                return best;
              }));
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& b = bearings[i];
    benchmark::DoNotOptimize(solveP3P(b[0], b[1], b[2], half_base, offset, &sol));
    if (++i == bearings.size()) i = 0;
  }
}
BENCHMARK(BM_P3P)->ArgName("noise_mpx")->Arg(0)->Arg(kNoiseMpx);

void BM_P4P(benchmark::State& state) {
  const int noise_mpx = static_cast<int>(state.range(0));
  PoseSolver solver(CameraModel::defaultVga(), Pattern{}, PoseConfig{});
  const PoseProblems& problems = poseProblems(noise_mpx);
  setValidity(state, validity("P4P/" + std::to_string(noise_mpx), noise_mpx, [&](int k) {
                const PoseEstimate e = solver.solve(problems.px[k]);
                return e.valid ? (e.T_pattern_camera.translation() - problems.position_m[k]).norm()
                               : std::numeric_limits<double>::infinity();
              }));
  std::size_t i = 0;
  for (auto _ : state) {
    const PoseEstimate e = solver.solve(problems.px[i]);
    benchmark::DoNotOptimize(e.confidence);
    if (++i == problems.px.size()) i = 0;
  }
}
BENCHMARK(BM_P4P)->ArgName("noise_mpx")->Arg(0)->Arg(kNoiseMpx);

// cv::solvePnP on the same four points. OpenCV 4.6's SOLVEPNP_P3P gives gross errors on a
// few per cent of exact problems here (its validity counter says how many), so it is no
// strong baseline on its own; SQPnP and IPPE are.
void BM_SolvePnP(benchmark::State& state) {
  const int method = static_cast<int>(state.range(0));
  const int noise_mpx = static_cast<int>(state.range(1));
  const CameraModel cam = CameraModel::defaultVga();
  const cv::Mat K =
      (cv::Mat_<double>(3, 3) << cam.fx_px, 0, cam.cx_px, 0, cam.fy_px, cam.cy_px, 0, 0, 1);
  std::vector<cv::Point3d> object;
  for (const auto& m : Pattern{}.markers_m) object.emplace_back(m.x(), m.y(), m.z());
  const PoseProblems& problems = poseProblems(noise_mpx);
  std::vector<std::vector<cv::Point2d>> images;
  for (const auto& px : problems.px) {
    std::vector<cv::Point2d> im;
    for (const auto& p : px) im.emplace_back(p.x(), p.y());
    images.push_back(im);
  }
  cv::Mat rvec, tvec, R;
  const std::string key = "SolvePnP/" + std::to_string(method) + "/" + std::to_string(noise_mpx);
  setValidity(state, validity(key, noise_mpx, [&](int k) {
                if (!cv::solvePnP(object, images[k], K, cv::noArray(), rvec, tvec, false, method))
                  return std::numeric_limits<double>::infinity();
                cv::Rodrigues(rvec, R);
                Eigen::Matrix3d Re;
                Eigen::Vector3d te;
                for (int r = 0; r < 3; ++r) {
                  te[r] = tvec.at<double>(r);
                  for (int c = 0; c < 3; ++c) Re(r, c) = R.at<double>(r, c);
                }
                const Eigen::Vector3d position = -Re.transpose() * te;  // camera centre in P
                const double e = (position - problems.position_m[k]).norm();
                return std::isfinite(e) ? e : std::numeric_limits<double>::infinity();
              }));
  std::size_t i = 0;
  for (auto _ : state) {
    const bool ok = cv::solvePnP(object, images[i], K, cv::noArray(), rvec, tvec, false, method);
    benchmark::DoNotOptimize(ok);
    if (++i == images.size()) i = 0;
  }
}
BENCHMARK(BM_SolvePnP)
    ->ArgNames({"method", "noise_mpx"})
    ->ArgsProduct({{cv::SOLVEPNP_P3P, cv::SOLVEPNP_AP3P, cv::SOLVEPNP_IPPE, cv::SOLVEPNP_SQPNP},
                   {0, kNoiseMpx}});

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

// Marker selection (issue 14): detection + pose per VGA frame over 32 poses of the operating
// range with n loose orange spheres in view (eval::placeDistractors), in the geometric search
// (mode 0) or the paper's four largest regions (mode 1). Counters: per-frame thread CPU time,
// median and 99th percentile over every frame processed, circular candidates and 4-subsets
// solved per frame, and the fraction found.
struct ClutterSet {
  CameraModel camera = CameraModel::defaultVga();
  std::vector<cv::Mat> frames;
};
const ClutterSet& clutterSet(int balls) {
  static std::vector<std::pair<int, ClutterSet>> cache;
  for (auto& [n, s] : cache)
    if (n == balls) return s;
  ClutterSet set;
  std::mt19937_64 rng(14);
  sim::RenderConfig rc;
  sim::Renderer renderer(set.camera, Pattern{}, rc);
  for (int i = 0; i < 32; ++i) {
    Eigen::Isometry3d Twb, Tcp;
    if (!eval::samplePose(eval::OperatingRange{}, set.camera, Pattern{}, CameraMount{},
                          PatternPlacement{}, &rng, &Twb, &Tcp))
      continue;
    eval::placeDistractors(balls, set.camera, Tcp, renderer.truthFor(Tcp), 1000 + i,
                           &rc.distractors);
    renderer.setConfig(rc);
    cv::Mat img;
    renderer.render(Tcp, 77 + i, &img, nullptr);
    set.frames.push_back(img);
  }
  cache.emplace_back(balls, std::move(set));
  return cache.back().second;
}

double threadCpuUs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

void BM_SelectInClutter(benchmark::State& state) {
  const ClutterSet& set = clutterSet(static_cast<int>(state.range(1)));
  EstimatorConfig config;
  config.selection.mode = state.range(0) == 0 ? SelectionMode::kGeometry : SelectionMode::kPaper;
  Estimator estimator(set.camera, Pattern{}, config);
  std::vector<double> times;
  double candidates = 0, subsets = 0, found = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    const cv::Mat& img = set.frames[k++ % set.frames.size()];
    const double t0 = threadCpuUs();
    const Estimate& e = estimator.process(viewOf(img, PixelFormat::kRggb));
    times.push_back(threadCpuUs() - t0);
    benchmark::DoNotOptimize(e.found);
    candidates += e.detection.num_candidates;
    subsets += e.subsets_solved;
    found += e.found;
  }
  const double n = static_cast<double>(times.size());
  std::sort(times.begin(), times.end());
  state.counters["cpu_median_us"] = times[times.size() / 2];
  state.counters["cpu_p99_us"] =
      times[std::min(times.size() - 1, static_cast<std::size_t>(0.99 * n))];
  state.counters["candidates"] = candidates / n;
  state.counters["subsets"] = subsets / n;
  state.counters["found"] = found / n;
}
BENCHMARK(BM_SelectInClutter)
    ->ArgNames({"paper", "balls"})
    ->ArgsProduct({{0, 1}, {0, 30, 100}})
    ->Unit(benchmark::kMicrosecond);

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

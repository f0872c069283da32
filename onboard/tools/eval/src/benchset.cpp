#include "pingpose/eval/benchset.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace pingpose::eval {

namespace {

// opencv-doc's sample data (installed by scripts/install-deps.sh).
constexpr const char* kOpenCvDataDir = "/usr/share/doc/opencv-doc/examples/data";
// Photographs only (no drawings, charts or text), chosen for what an indoor lab may have
// behind the pattern: orange and red things, skin, brick, foliage, yellow.
constexpr const char* kDefaultPhotos[] = {
    "fruits.jpg",       "orange.jpg",    "apple.jpg",        "baboon.jpg",       "building.jpg",
    "home.jpg",         "messi5.jpg",    "starry_night.jpg", "aloeL.jpg",        "leuvenA.jpg",
    "ela_original.jpg", "graf1.png",     "board.jpg",        "rubberwhale1.png", "smarties.png",
    "squirrel_cls.jpg", "butterfly.jpg", "basketball1.png",  "chicky_512.png",   "aero1.jpg",
    "HappyFish.jpg",    "stuff.jpg",     "box_in_scene.png",
};

std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::uint64_t hashName(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

// The sensor of the raw conditions: channel cross-talk unlike the renderer's ideal filters
// (each output row sums to 1, so grey stays grey).
Eigen::Matrix3d sensorResponse() {
  Eigen::Matrix3d m;
  m << 0.80, 0.17, 0.03,  // B
      0.07, 0.78, 0.15,   // G
      0.02, 0.18, 0.80;   // R
  return m;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const double f = pos - i;
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

}  // namespace

std::vector<std::string> defaultPhotoPaths() {
  std::vector<std::string> out;
  for (const char* name : kDefaultPhotos) out.push_back(std::string(kOpenCvDataDir) + "/" + name);
  return out;
}

Result<std::vector<Photo>> loadPhotos(const std::vector<std::string>& paths) {
  using R = Result<std::vector<Photo>>;
  if (paths.empty())
    return R::failure(std::string("no photographs: install opencv-doc (") + kOpenCvDataDir +
                      ") or name image files");
  std::vector<Photo> out;
  for (const std::string& p : paths) {
    cv::Mat img = cv::imread(p, cv::IMREAD_COLOR);
    if (img.empty())
      return R::failure(p + ": cannot read image (missing file or unsupported format; the " +
                        "default photographs come with Debian's opencv-doc)");
    if (img.cols < 64 || img.rows < 64)
      return R::failure(p + ": image is " + std::to_string(img.cols) + "x" +
                        std::to_string(img.rows) + ", at least 64x64 needed");
    out.push_back({std::filesystem::path(p).filename().string(),
                   std::make_shared<const cv::Mat>(std::move(img))});
  }
  return out;
}

Pattern customPattern() {
  Pattern p;
  p.ball_diameter_m = 0.050;
  p.markers_m = {Eigen::Vector3d(0.0, -0.15, 0.0), Eigen::Vector3d(0.20, 0.0, 0.0),
                 Eigen::Vector3d(0.0, 0.15, 0.0), Eigen::Vector3d(0.10, 0.28, 0.0)};
  return p;
}

CameraModel distortedCamera() {
  CameraModel c = CameraModel::defaultVga();
  c.distortion = {-0.30, 0.11, 0.0008, -0.0006, -0.015, 0, 0, 0};
  c.num_distortion = 5;
  return c;
}

std::vector<BenchCondition> standardConditions() {
  std::vector<BenchCondition> out;
  auto add = [&out](std::string name, std::string description) -> BenchCondition& {
    BenchCondition c;
    c.name = std::move(name);
    c.description = std::move(description);
    out.push_back(c);
    return out.back();
  };
  add("png", "BGR, lossless (PNG)");
  for (PixelFormat f :
       {PixelFormat::kRggb, PixelFormat::kBggr, PixelFormat::kGrbg, PixelFormat::kGbrg}) {
    BenchCondition& c = add("raw-" + std::string(pixelFormatName(f)),
                            "raw " + std::string(pixelFormatName(f)) + ", other sensor response");
    c.effects.output = sim::CameraOutput::kRaw;
    c.effects.bayer = f;
    c.effects.colour_response = sensorResponse();
  }
  {
    BenchCondition& c = add("debayered", "camera's own demosaicing (rggb, edge-aware), BGR");
    c.effects.output = sim::CameraOutput::kDebayered;
    c.effects.colour_response = sensorResponse();
  }
  for (int q : {95, 80, 70}) {
    BenchCondition& c = add("jpeg-" + std::to_string(q), "BGR, JPEG quality " + std::to_string(q));
    c.effects.jpeg_quality = q;
  }
  {
    BenchCondition& c = add("phone-jpeg", "demosaiced by the camera, then JPEG 85");
    c.effects.output = sim::CameraOutput::kDebayered;
    c.effects.colour_response = sensorResponse();
    c.effects.jpeg_quality = 85;
  }
  add("wb-warm", "white balance off: R x1.3, B x0.7").effects.white_balance_bgr = {0.7, 1.0, 1.3};
  add("wb-cool", "white balance off: R x0.75, B x1.35").effects.white_balance_bgr = {1.35, 1.0,
                                                                                     0.75};
  add("under", "under-exposed x0.3").effects.exposure_gain = 0.3;
  add("over", "over-exposed x2.5 (lit side clipped)").effects.exposure_gain = 2.5;
  add("defocus", "defocus, Gaussian sigma 1.5 px").effects.defocus_sigma_px = 1.5;
  add("motion", "motion blur, 4-16 px per exposure").motion_blur = true;
  add("distortion", "lens distortion k1 -0.30 (calibrated)").distorted_lens = true;
  add("custom-pattern", "other geometry: 50 mm balls, 0.43 x 0.20 m").custom_pattern = true;
  {
    BenchCondition& c = add("distractors", "a fifth orange ball and 3 orange patches");
    c.loose_balls = 1;
    c.orange_patches = 3;
  }
  add("no-pattern", "photographs, no pattern (must give no pose)").pattern = false;
  {
    BenchCondition& c = add("no-pattern-balls", "no pattern, 3 loose orange balls, JPEG 80");
    c.pattern = false;
    c.loose_balls = 3;
    c.effects.jpeg_quality = 80;
  }
  return out;
}

BenchSet::BenchSet(std::vector<Photo> photos, std::uint64_t seed)
    : photos_(std::move(photos)),
      seed_(seed),
      plain_camera_(CameraModel::defaultVga()),
      distorted_camera_(distortedCamera()),
      custom_pattern_(customPattern()) {
  assert(!photos_.empty());
}

const CameraModel& BenchSet::camera(const BenchCondition& c) const {
  return c.distorted_lens ? distorted_camera_ : plain_camera_;
}
const Pattern& BenchSet::pattern(const BenchCondition& c) const {
  return c.custom_pattern ? custom_pattern_ : default_pattern_;
}

BenchFrame BenchSet::frame(const BenchCondition& c, int index) {
  std::mt19937_64 rng(mix(seed_ ^ mix(hashName(c.name)) ^ mix(0x1000000ull + index)));
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uniform = [&](double a, double b) { return a + (b - a) * u01(rng); };
  const CameraModel& cam = camera(c);
  const Pattern& pat = pattern(c);

  // Scene: a cropped, maybe mirrored photograph on the wall, another on the floor.
  auto crop = [&](const Photo& p) {
    const cv::Mat& src = *p.bgr;
    const double s = uniform(0.5, 1.0);
    const int w = std::max(32, static_cast<int>(src.cols * s));
    const int h = std::max(32, static_cast<int>(src.rows * s));
    const int x = static_cast<int>(uniform(0, src.cols - w));
    const int y = static_cast<int>(uniform(0, src.rows - h));
    cv::Mat out = src(cv::Rect(x, y, w, h)).clone();
    if (u01(rng) < 0.5) cv::flip(out, out, 1);
    return std::make_shared<const cv::Mat>(std::move(out));
  };
  const std::size_t wall_i = static_cast<std::size_t>(u01(rng) * photos_.size()) % photos_.size();
  const std::size_t floor_i = static_cast<std::size_t>(u01(rng) * photos_.size()) % photos_.size();
  sim::RenderConfig rc;
  rc.format = PixelFormat::kBgr;
  rc.noise = false;  // added by the camera effects, after the optics
  rc.ball_bgr = c.ball_bgr;
  rc.show_pattern = c.pattern;
  rc.wall_photo = crop(photos_[wall_i]);
  rc.floor_photo = crop(photos_[floor_i]);
  rc.wall_distance_m = uniform(0.3, 2.0);
  rc.floor_distance_m = uniform(0.8, 1.6);
  rc.exposure_scale = uniform(0.8, 1.2);
  rc.ambient = uniform(0.25, 0.45);
  rc.diffuse = 1.0 - rc.ambient;
  rc.light_dir_pattern = {uniform(-0.8, 0.2), uniform(-0.5, 0.5), uniform(0.5, 1.0)};
  for (int i = 0; i < c.loose_balls; ++i) {
    sim::Distractor d;
    d.diameter_m = pat.ball_diameter_m;
    d.bgr = c.ball_bgr;
    // Near the pattern, off every ball (at least three diameters from each).
    for (int t = 0; t < 100; ++t) {
      d.centre_pattern_m = {uniform(-0.35, 0.5), uniform(-0.55, 0.65), uniform(-0.1, 0.3)};
      bool clear = true;
      for (const Eigen::Vector3d& m : pat.markers_m)
        clear = clear && (m - d.centre_pattern_m).norm() > 3.0 * pat.ball_diameter_m;
      if (clear) break;
    }
    rc.distractors.push_back(d);
  }
  for (int i = 0; i < c.orange_patches; ++i) {
    sim::ClutterPatch p;
    p.centre_wall_m = {uniform(-1.0, 1.0), uniform(-1.2, 1.2)};
    p.size_m = {uniform(0.04, 0.3), uniform(0.04, 0.3)};
    p.bgr = {uniform(0.0, 0.05), uniform(0.15, 0.45), uniform(0.7, 0.95)};
    rc.clutter_patches.push_back(p);
  }
  if (c.motion_blur) rc.motion_blur_samples = 24;

  // Pose: the camera at a distance and off-axis angle, aimed near the pattern's centre,
  // upright as the default rig's camera is (the sort order of the image holds), rolled a
  // little; every ball inside the image.
  const PatternPlacement placement;
  const CameraMount mount;
  const Eigen::Matrix3d R_cp0 =
      (makeT_world_body(Eigen::Vector3d::Zero(), 0, 0, kPi) * mount.T_body_camera())
          .linear()
          .transpose() *
      placement.T_world_pattern().linear();
  const Eigen::Vector3d down_p = R_cp0.transpose() * Eigen::Vector3d::UnitY();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& m : pat.markers_m) centre += 0.25 * m;
  Eigen::Isometry3d T_cp = Eigen::Isometry3d::Identity();
  double dist = 0;
  for (int attempt = 0; attempt < 1000; ++attempt) {
    dist = uniform(c.distance_min_m, c.distance_max_m);
    const double theta = std::acos(uniform(std::cos(c.off_axis_max_rad), 1.0));
    const double phi = uniform(0.0, 2.0 * kPi);
    const Eigen::Vector3d o =
        dist * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                               std::cos(theta));
    const Eigen::Vector3d target =
        centre + Eigen::Vector3d(uniform(-0.25, 0.25), uniform(-0.3, 0.3), 0.0) * dist / 2.0;
    const Eigen::Vector3d z = (target - o).normalized();
    const Eigen::Vector3d y = (down_p - down_p.dot(z) * z).normalized();
    const Eigen::Vector3d x = y.cross(z);
    Eigen::Matrix3d R_pc;
    R_pc << x, y, z;
    R_pc = R_pc * Eigen::AngleAxisd(uniform(-0.17, 0.17), Eigen::Vector3d::UnitZ()).matrix();
    Eigen::Isometry3d T_pc = Eigen::Isometry3d::Identity();
    T_pc.linear() = R_pc;
    T_pc.translation() = o;
    const Eigen::Isometry3d cand = T_pc.inverse();
    bool in_view = true;
    for (const Eigen::Vector3d& m : pat.markers_m) {
      const Eigen::Vector3d pc = cand * m;
      Eigen::Vector2d uv;
      const double margin = 4.0 + cam.fx_px * 0.5 * pat.ball_diameter_m / std::max(pc.z(), 1e-3);
      if (!cam.project(pc, &uv) || uv.x() < margin || uv.y() < margin ||
          uv.x() > cam.width_px - 1 - margin || uv.y() > cam.height_px - 1 - margin) {
        in_view = false;
        break;
      }
    }
    if (!in_view) continue;
    T_cp = cand;
    break;
  }
  Eigen::Isometry3d T_open = T_cp, T_close = T_cp;
  if (c.motion_blur) {
    // Camera motion over the exposure: a translation and a rotation in random directions,
    // 4-16 px of image motion at the pattern.
    const double px = uniform(4.0, 16.0);
    const Eigen::Vector3d dir =
        Eigen::Vector3d(uniform(-1, 1), uniform(-1, 1), uniform(-0.3, 0.3)).normalized();
    const double shift_m = 0.5 * px * dist / cam.fx_px;
    Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
    d.translation() = shift_m * dir;
    T_open = d * T_cp;
    T_close = d.inverse() * T_cp;
  }

  auto key = std::make_pair(c.distorted_lens, c.custom_pattern);
  auto& renderer = renderers_[key];
  if (!renderer)
    renderer = std::make_unique<sim::Renderer>(cam, pat, rc);
  else
    renderer->setConfig(rc);
  cv::Mat clean;
  sim::RenderTruth truth;
  renderer->render(T_open, T_close, 0, &clean, &truth);

  BenchFrame f;
  sim::applyCameraEffects(clean, c.effects, mix(rng()), &f.image);
  f.format = c.effects.outputFormat();
  f.has_pattern = c.pattern;
  f.T_camera_pattern = truth.T_camera_pattern;
  f.distance_m = dist;
  f.photo = photos_[wall_i].name;
  return f;
}

ConditionReport runCondition(BenchSet* set, const BenchCondition& c, const EstimatorConfig& config,
                             int frames) {
  ConditionReport rep;
  rep.name = c.name;
  Estimator estimator(set->camera(c), set->pattern(c), config);
  std::array<std::vector<double>, 6> errs;
  std::vector<double> times;
  for (int i = 0; i < frames; ++i) {
    const BenchFrame f = set->frame(c, i);
    const ImageView view{f.image.data, f.image.cols, f.image.rows,
                         static_cast<int>(f.image.step[0]), f.format};
    const auto t0 = std::chrono::steady_clock::now();
    const Estimate& e = estimator.process(view);
    times.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    ++rep.frames;
    if (!f.has_pattern) {
      if (e.found) ++rep.false_positives;
      continue;
    }
    const bool near = f.distance_m <= 3.0;
    rep.frames_to_3m += near;
    if (!e.found) {
      ++rep.reasons[e.reason];
      continue;
    }
    ++rep.found;
    rep.found_to_3m += near;
    const Eigen::Isometry3d T_pc_true = f.T_camera_pattern.inverse();
    const Eigen::Vector3d dp = e.T_pattern_camera.translation() - T_pc_true.translation();
    const Eigen::AngleAxisd rot(T_pc_true.linear().transpose() * e.T_pattern_camera.linear());
    if (dp.norm() > 0.10 || rot.angle() > degToRad(5.0)) {
      ++rep.gross;
      continue;
    }
    const Eigen::Vector3d rv = rot.angle() * rot.axis();
    for (int k = 0; k < 3; ++k) errs[k].push_back(std::abs(dp[k]));
    for (int k = 0; k < 3; ++k) errs[3 + k].push_back(std::abs(rv[k]));
  }
  for (int k = 0; k < 6; ++k) {
    double sum = 0;
    for (double v : errs[k]) sum += v;
    rep.mean_error[k] = errs[k].empty() ? 0.0 : sum / errs[k].size();
    rep.p95_error[k] = percentile(errs[k], 0.95);
  }
  rep.median_us = percentile(times, 0.5);
  rep.p95_us = percentile(times, 0.95);
  return rep;
}

std::string reportMarkdownHeader() {
  return "| condition | frames | found | found ≤ 3 m | gross | false pos. | x / y / z cm, mean "
         "(p95) | rot x / y / z deg, mean (p95) | µs median / p95 |\n"
         "|---|---|---|---|---|---|---|---|---|\n";
}

std::string reportMarkdownRow(const ConditionReport& r) {
  char buf[768];
  if (r.found == 0 && r.frames_to_3m == 0) {  // a condition without a pattern
    std::snprintf(buf, sizeof buf, "| %s | %d | | | | %d | | | %.0f / %.0f |\n", r.name.c_str(),
                  r.frames, r.false_positives, r.median_us, r.p95_us);
    return buf;
  }
  const int with = r.frames;
  if (r.found == r.gross) {  // no frame to take errors over
    std::snprintf(buf, sizeof buf,
                  "| %s | %d | %.1f %% | %.1f %% | %.2f %% | | – | – | %.0f / %.0f |\n",
                  r.name.c_str(), with, 100.0 * r.foundRate(), 100.0 * r.foundRateTo3m(),
                  with ? 100.0 * r.gross / with : 0.0, r.median_us, r.p95_us);
    return buf;
  }
  std::snprintf(
      buf, sizeof buf,
      "| %s | %d | %.1f %% | %.1f %% | %.2f %% | | %.2f / %.2f / %.2f (%.2f / %.2f / %.2f) | "
      "%.3f / %.3f / %.3f (%.2f / %.2f / %.2f) | %.0f / %.0f |\n",
      r.name.c_str(), with, 100.0 * r.foundRate(), 100.0 * r.foundRateTo3m(),
      with ? 100.0 * r.gross / with : 0.0, 100 * r.mean_error[0], 100 * r.mean_error[1],
      100 * r.mean_error[2], 100 * r.p95_error[0], 100 * r.p95_error[1], 100 * r.p95_error[2],
      radToDeg(r.mean_error[3]), radToDeg(r.mean_error[4]), radToDeg(r.mean_error[5]),
      radToDeg(r.p95_error[3]), radToDeg(r.p95_error[4]), radToDeg(r.p95_error[5]), r.median_us,
      r.p95_us);
  return buf;
}

}  // namespace pingpose::eval

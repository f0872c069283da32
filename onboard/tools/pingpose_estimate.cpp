// pingpose-estimate: runs the estimator on image files and prints one JSON object per image.
// The command-line contract is relied on by external checks: see docs/estimate-tool.md.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli.hpp"
#include "frame_file.hpp"
#include "pingpose/common/json.hpp"
#include "pingpose/estimator/estimator.hpp"

namespace {

// The default rig's horizontal opening angle (docs/frames.md).
const double kDefaultRigFovRad = pingpose::degToRad(48.0);

constexpr const char* kUsage =
    "usage: pingpose-estimate [--camera FILE] [--pattern FILE] [--bayer rggb|bggr|grbg|gbrg]\n"
    "                         [--mode geometry|robust|paper] [--centre subpixel|bbox]\n"
    "                         [--min-confidence C] IMAGE...\n";

int usageError(const std::string& msg) {
  return pingpose::tools::usageError("pingpose-estimate", kUsage, msg);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pingpose;
  // Every unreadable image gets our own one line naming it; OpenCV's own warnings (imread_'s
  // "can't open/read file") would be a second, differently worded one.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  std::string camera_path, pattern_path = defaultPatternPath();
  PixelFormat bayer = PixelFormat::kRggb;
  EstimatorConfig config;
  std::vector<std::string> images;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](std::string* out) { return pingpose::tools::nextArg(argc, argv, &i, out); };
    std::string v;
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--camera") {
      if (!next(&camera_path)) return usageError("--camera needs a file");
    } else if (a == "--pattern") {
      if (!next(&pattern_path)) return usageError("--pattern needs a file");
    } else if (a == "--bayer") {
      if (!next(&v)) return usageError("--bayer needs an order");
      auto f = parsePixelFormat(v);
      if (!f || !isBayer(*f)) return usageError("--bayer: unknown order '" + v + "'");
      bayer = *f;
    } else if (a == "--mode") {
      if (!next(&v)) return usageError("--mode needs geometry, robust or paper");
      if (v == "geometry") {
        config.selection.mode = SelectionMode::kGeometry;
        config.pose.root_policy = RootPolicy::kRobust;
      } else if (v == "robust") {
        config.selection.mode = SelectionMode::kPaper;
        config.pose.root_policy = RootPolicy::kRobust;
      } else if (v == "paper") {
        config.selection.mode = SelectionMode::kPaper;
        config.pose.root_policy = RootPolicy::kPaper;
      } else
        return usageError("--mode: unknown mode '" + v + "'");
    } else if (a == "--centre" || a == "--center") {
      if (!next(&v)) return usageError("--centre needs subpixel or bbox");
      if (v == "subpixel")
        config.detector.centre_method = CentreMethod::kSubpixel;
      else if (v == "bbox")
        config.detector.centre_method = CentreMethod::kBoundingBox;
      else
        return usageError("--centre: unknown method '" + v + "'");
    } else if (a == "--min-confidence") {
      if (!next(&v)) return usageError("--min-confidence needs a number");
      char* end = nullptr;
      config.min_confidence = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0') return usageError("--min-confidence: not a number");
    } else if (!a.empty() && a[0] == '-' && a != "-") {
      return usageError("unknown option " + a);
    } else {
      images.push_back(a);
    }
  }
  if (images.empty()) return usageError("no IMAGE given");

  std::optional<CameraModel> calibration;
  if (!camera_path.empty()) {
    auto camera = loadCameraFile(camera_path);
    if (!camera) {
      std::cerr << "pingpose-estimate: " << camera.error() << "\n";
      return 2;
    }
    calibration = camera.value();
  }
  auto pattern = loadPatternFile(pattern_path);
  if (!pattern) {
    std::cerr << "pingpose-estimate: " << pattern.error() << "\n";
    return 2;
  }
  if (auto err = config.validate()) {
    std::cerr << "pingpose-estimate: " << *err << "\n";
    return 2;
  }
  // Without a calibration: the default rig's optics (48 deg horizontal opening angle, no
  // distortion) at each image's size, one estimator per size, said once per size.
  std::map<std::pair<int, int>, std::unique_ptr<Estimator>> estimators;
  auto estimatorFor = [&](int width, int height) -> Estimator& {
    auto& e = estimators[{width, height}];
    if (!e) {
      const CameraModel rig = CameraModel::withOpeningAngle(width, height, kDefaultRigFovRad);
      if (!calibration) {
        std::cerr << "pingpose-estimate: no --camera given: using the default rig (" << width << "x"
                  << height << ", 48 deg horizontal opening angle, fx = fy = " << rig.fx_px
                  << " px, no distortion); positions are only as right as that guess\n";
      }
      e = std::make_unique<Estimator>(calibration ? *calibration : rig, pattern.value(), config);
    }
    return *e;
  };

  int failures = 0;
  JsonWriter w;
  for (const std::string& path : images) {
    cv::Mat img;
    const std::string problem =
        tools::readFrameFile(path, calibration ? &*calibration : nullptr, &img);
    if (!problem.empty()) {
      std::cerr << "pingpose-estimate: " << path << ": " << problem << "\n";
      ++failures;
      continue;
    }
    ImageView view;
    view.data = img.data;
    view.width = img.cols;
    view.height = img.rows;
    view.stride_bytes = static_cast<int>(img.step[0]);
    view.format = img.channels() == 1 ? bayer : PixelFormat::kBgr;

    Estimator& estimator = estimatorFor(img.cols, img.rows);
    const auto t0 = std::chrono::steady_clock::now();
    const Estimate& e = estimator.process(view);
    const double time_us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();

    w.clear();
    w.beginObject().key("image").value(path).key("found").value(e.found);
    w.key("confidence").value(e.confidence);
    if (e.pose.valid) {
      const Eigen::Vector3d p = e.T_pattern_camera.translation();
      const Eigen::Quaterniond q(e.T_pattern_camera.linear());
      w.key("position").beginArray().value(p.x()).value(p.y()).value(p.z()).endArray();
      w.key("quaternion")
          .beginArray()
          .value(q.w())
          .value(q.x())
          .value(q.y())
          .value(q.z())
          .endArray();
      w.key("markers").beginArray();
      for (const auto& m : e.pose.image_px) w.beginArray().value(m.x()).value(m.y()).endArray();
      w.endArray();
      w.key("reprojection_error_px").value(e.pose.reprojection_error_px);
    } else {
      w.key("position").null().key("quaternion").null();
      w.key("markers").beginArray();
      for (int i = 0; i < e.detection.num_markers; ++i) {
        const auto& c = e.detection.markers[i].centre_px;
        w.beginArray().value(c.x()).value(c.y()).endArray();
      }
      w.endArray();
      w.key("reprojection_error_px").null();
    }
    w.key("time_us").value(time_us);
    if (!e.found) w.key("reason").value(e.reason);
    w.endObject();
    std::cout << w.str() << "\n";
  }
  std::cout.flush();
  return failures == 0 ? 0 : 2;
}

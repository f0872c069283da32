// pingpose-render: rendered camera frames with their truth, so the estimator and the
// calibration tools can be tried without hardware. docs/render-tool.md is its manual.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>

#include "cli.hpp"
#include "pingpose/calib/camera_calibration.hpp"
#include "pingpose/common/json.hpp"
#include "pingpose/sim/planar_target.hpp"
#include "pingpose/sim/renderer.hpp"

namespace {

using namespace pingpose;

constexpr const char* kUsage =
    "usage: pingpose-render --out DIR [--count N] [--seed S] [--camera FILE] [--pattern FILE]\n"
    "                       [--format rggb|bggr|grbg|gbrg|bgr] [--distance MIN:MAX]\n"
    "                       [--off-axis-deg A] [--jpeg QUALITY]\n"
    "       pingpose-render --out DIR --board SPEC [--count N] [--camera FILE] [--format F]\n"
    "  Pattern frames (default) or calibration boards (--board, pingpose-calibrate-camera's\n"
    "  SPEC); DIR gets the frames, truth.jsonl (one JSON object per frame) and camera.yaml.\n";

int usageError(const std::string& msg) {
  return pingpose::tools::usageError("pingpose-render", kUsage, msg);
}

void pose(JsonWriter& w, const Eigen::Isometry3d& T_camera_x) {
  // As pingpose-estimate prints it: the camera's centre and R_x_camera in the object's frame.
  const Eigen::Isometry3d T = T_camera_x.inverse();
  const Eigen::Vector3d p = T.translation();
  const Eigen::Quaterniond q(T.linear());
  w.key("position").beginArray().value(p.x()).value(p.y()).value(p.z()).endArray();
  w.key("quaternion").beginArray().value(q.w()).value(q.x()).value(q.y()).value(q.z()).endArray();
}

bool writeImage(const std::string& path, const cv::Mat& image, int jpeg_quality) {
  if (jpeg_quality > 0) return cv::imwrite(path, image, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality});
  return cv::imwrite(path, image);
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_dir, camera_path, pattern_path = defaultPatternPath(), board_text;
  PixelFormat format = PixelFormat::kRggb;
  int count = 10, jpeg = 0;
  std::uint64_t seed = 1;
  double d_min = 1.0, d_max = 3.0, off_axis_deg = 30.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    std::string v;
    auto next = [&] { return pingpose::tools::nextArg(argc, argv, &i, &v); };
    char* end = nullptr;
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--out") {
      if (!next()) return usageError("--out needs a directory");
      out_dir = v;
    } else if (a == "--camera") {
      if (!next()) return usageError("--camera needs a file");
      camera_path = v;
    } else if (a == "--pattern") {
      if (!next()) return usageError("--pattern needs a file");
      pattern_path = v;
    } else if (a == "--board") {
      if (!next()) return usageError("--board needs a spec");
      board_text = v;
    } else if (a == "--format") {
      if (!next()) return usageError("--format needs a format");
      const auto f = parsePixelFormat(v);
      if (!f) return usageError("--format: unknown format '" + v + "'");
      format = *f;
    } else if (a == "--count") {
      if (!next()) return usageError("--count needs a number");
      count = static_cast<int>(std::strtol(v.c_str(), &end, 10));
      if (*end != '\0' || count < 1 || count > 100000)
        return usageError("--count: expected a whole number in 1..100000");
    } else if (a == "--seed") {
      if (!next()) return usageError("--seed needs a number");
      seed = std::strtoull(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0') return usageError("--seed: expected a whole number");
    } else if (a == "--distance") {
      if (!next() || std::sscanf(v.c_str(), "%lf:%lf", &d_min, &d_max) != 2 || !(d_min > 0.2) ||
          !(d_max >= d_min) || d_max > 20.0)
        return usageError("--distance: expected MIN:MAX metres, 0.2 < MIN <= MAX <= 20");
    } else if (a == "--off-axis-deg") {
      if (!next()) return usageError("--off-axis-deg needs a number");
      off_axis_deg = std::strtod(v.c_str(), &end);
      if (*end != '\0' || !(off_axis_deg >= 0.0 && off_axis_deg <= 60.0))
        return usageError("--off-axis-deg: expected degrees in [0, 60]");
    } else if (a == "--jpeg") {
      if (!next()) return usageError("--jpeg needs a quality");
      jpeg = static_cast<int>(std::strtol(v.c_str(), &end, 10));
      if (*end != '\0' || jpeg < 1 || jpeg > 100)
        return usageError("--jpeg: expected a quality in 1..100");
    } else {
      return usageError("unknown argument " + a);
    }
  }
  if (out_dir.empty()) return usageError("--out is required");
  if (jpeg > 0 && format != PixelFormat::kBgr)
    return usageError("--jpeg needs --format bgr (JPEG would smear a Bayer mosaic)");
  CameraModel camera = CameraModel::defaultVga();
  if (!camera_path.empty()) {
    auto c = loadCameraFile(camera_path);
    if (!c) {
      std::cerr << "pingpose-render: " << c.error() << "\n";
      return 2;
    }
    camera = c.value();
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  const std::filesystem::path dir(out_dir);
  std::ofstream truth_out(dir / "truth.jsonl");
  if (!truth_out) {
    std::cerr << "pingpose-render: " << (dir / "truth.jsonl").string() << ": cannot write\n";
    return 2;
  }
  // The camera the frames were rendered with, for pingpose-estimate --camera.
  calib::CalibrationResult cam_file;
  cam_file.camera = camera;
  if (cam_file.camera.num_distortion == 0) cam_file.camera.num_distortion = 5;
  const std::string ext = jpeg > 0 ? ".jpg" : ".png";
  JsonWriter w;

  if (!board_text.empty()) {
    const auto board = calib::parseBoardSpec(board_text);
    if (!board) return usageError(board.error());
    if (auto wr = calib::writeOpenCvCalibration((dir / "camera.yaml").string(), cam_file, *board);
        !wr) {
      std::cerr << "pingpose-render: " << wr.error() << "\n";
      return 2;
    }
    const auto print = calib::drawBoard(*board, board->square_m / 50.0, board->square_m);
    if (!print) return usageError(print.error());
    sim::PlanarTarget target;
    target.reflectance = print->image;
    target.texel_m = print->texel_m;
    target.origin_m = {print->origin_m.x, print->origin_m.y};
    sim::PlanarTargetRenderConfig rc;
    rc.format = format;
    sim::PlanarTargetRenderer renderer(camera, rc);
    int k = 0;
    for (const Eigen::Isometry3d& T : calib::calibrationPoses(camera, *board, count)) {
      cv::Mat image;
      renderer.render(target, T, seed + k, &image);
      char name[32];
      std::snprintf(name, sizeof name, "board_%04d", k++);
      if (!writeImage((dir / (name + ext)).string(), image, jpeg)) {
        std::cerr << "pingpose-render: " << (dir / (name + ext)).string() << ": cannot write\n";
        return 2;
      }
      w.clear();
      w.beginObject().key("image").value(std::string(name) + ext);
      w.key("board").value(board->describe());
      pose(w, T);
      w.endObject();
      truth_out << w.str() << "\n";
    }
    std::cerr << "pingpose-render: " << count << " board views in " << out_dir << "\n";
    return 0;
  }

  auto pattern = loadPatternFile(pattern_path);
  if (!pattern) {
    std::cerr << "pingpose-render: " << pattern.error() << "\n";
    return 2;
  }
  if (auto wr = calib::writeOpenCvCalibration((dir / "camera.yaml").string(), cam_file, {}); !wr) {
    std::cerr << "pingpose-render: " << wr.error() << "\n";
    return 2;
  }
  sim::RenderConfig rc;
  rc.format = format;
  rc.background_seed = static_cast<std::uint32_t>(seed);
  sim::Renderer renderer(camera, pattern.value(), rc);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  cv::Mat image;
  for (int k = 0; k < count; ++k) {
    // The vehicle in front of the pattern (world frame W, docs/frames.md), facing it, up to
    // off_axis_deg to the side; drawn again until the four balls are in the image.
    sim::RenderTruth truth;
    Eigen::Isometry3d T_camera_pattern;
    for (int attempt = 0;; ++attempt) {
      const double d = d_min + (d_max - d_min) * unit(rng);
      const double side = degToRad(off_axis_deg) * (2.0 * unit(rng) - 1.0);
      const double height = 0.5 + 0.6 * unit(rng);
      const double yaw = kPi + side + degToRad(6.0) * (2.0 * unit(rng) - 1.0);
      const double roll = degToRad(5.0) * (2.0 * unit(rng) - 1.0);
      const double pitch = degToRad(5.0) * (2.0 * unit(rng) - 1.0);
      const Eigen::Vector3d p(d * std::cos(side), d * std::sin(side), height);
      T_camera_pattern = sim::cameraFromVehicle(makeT_world_body(p, roll, pitch, yaw));
      truth = renderer.truthFor(T_camera_pattern);
      bool all = true;
      for (bool v : truth.marker_visible) all = all && v;
      if (all || attempt > 1000) break;
    }
    renderer.render(T_camera_pattern, seed * 100003 + k, &image, &truth);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d", k);
    if (!writeImage((dir / (name + ext)).string(), image, jpeg)) {
      std::cerr << "pingpose-render: " << (dir / (name + ext)).string() << ": cannot write\n";
      return 2;
    }
    w.clear();
    w.beginObject().key("image").value(std::string(name) + ext);
    w.key("format").value(std::string(pixelFormatName(format)));
    pose(w, T_camera_pattern);
    w.key("markers").beginArray();
    for (const auto& m : truth.marker_px) w.beginArray().value(m.x()).value(m.y()).endArray();
    w.endArray();
    w.key("visible").beginArray();
    for (bool v : truth.marker_visible) w.value(v);
    w.endArray().endObject();
    truth_out << w.str() << "\n";
  }
  std::cerr << "pingpose-render: " << count << " frames in " << out_dir << " ("
            << pixelFormatName(format) << ")\n";
  return 0;
}

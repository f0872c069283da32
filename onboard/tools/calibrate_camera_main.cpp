// pingpose-calibrate-camera: camera calibration from chessboard or ChArUco frames (image
// files or the agent's camera), written as OpenCV FileStorage and ROS camera_info YAML.
// docs/calibration.md is its manual.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "cli.hpp"
#include "pingpose/agent/agent.hpp"
#include "pingpose/agent/camera_sources.hpp"
#include "pingpose/calib/camera_calibration.hpp"
#include "pingpose/common/image_cv.hpp"
#include "pingpose/common/json.hpp"

namespace {

using namespace pingpose;

constexpr const char* kUsage =
    "usage: pingpose-calibrate-camera --board SPEC [--out FILE.yaml] [--ros FILE.yaml]\n"
    "           [--camera-name NAME] [--bayer rggb|bggr|grbg|gbrg] [--distortion 4|5|8]\n"
    "           [--fix-principal-point] [--fix-aspect-ratio] [--show DIR]\n"
    "           (IMAGE... | --source SPEC [--frames N] [--every K] [--rate-hz R])\n"
    "       pingpose-calibrate-camera --board SPEC --write-board FILE.png [--dpi D]\n"
    "  SPEC: chessboard:COLSxROWS:SQUARE_M or charuco:COLSxROWS:SQUARE_M:MARKER_M[:DICT]\n"
    "        (squares, not inner corners; metres)\n"
    "  --source: a camera.source spec (v4l2:/dev/video0, gstreamer:PIPELINE, video:FILE,\n"
    "        images:DIR); --frames views with the board are kept, one every K frames\n";

int usageError(const std::string& msg) {
  return pingpose::tools::usageError("pingpose-calibrate-camera", kUsage, msg);
}

// An 8-bit frame as grey: Bayer frames are demosaiced in their order first.
cv::Mat toGrey(const cv::Mat& image, PixelFormat bayer) {
  cv::Mat grey;
  if (image.channels() == 1) {
    cv::Mat bgr;
    cv::cvtColor(image, bgr, bayerToBgrCode(bayer));
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  } else {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  }
  return grey;
}

void writeShown(const std::string& dir, const std::string& name, const cv::Mat& grey,
                const calib::BoardView* view) {
  cv::Mat shown;
  cv::cvtColor(grey, shown, cv::COLOR_GRAY2BGR);
  if (view)
    for (const cv::Point2f& p : view->image_px)
      cv::circle(shown, p, 3, cv::Scalar(0, 200, 0), 1, cv::LINE_AA);
  cv::imwrite((std::filesystem::path(dir) / (name + ".png")).string(), shown);
}

}  // namespace

int main(int argc, char** argv) {
  // Our own line per unreadable image instead of OpenCV's imread_ warning.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  std::string board_text, out_path, ros_path, camera_name = "pingpose_camera", show_dir;
  std::string source, write_board;
  PixelFormat bayer = PixelFormat::kRggb;
  calib::CalibrationOptions options;
  int frames = 20, every = 15, dpi = 300;
  double rate_hz = 30.0;
  std::vector<std::string> images;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    std::string v;
    auto next = [&] { return pingpose::tools::nextArg(argc, argv, &i, &v); };
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--board") {
      if (!next()) return usageError("--board needs a spec");
      board_text = v;
    } else if (a == "--out") {
      if (!next()) return usageError("--out needs a file");
      out_path = v;
    } else if (a == "--ros") {
      if (!next()) return usageError("--ros needs a file");
      ros_path = v;
    } else if (a == "--camera-name") {
      if (!next()) return usageError("--camera-name needs a name");
      camera_name = v;
    } else if (a == "--bayer") {
      if (!next()) return usageError("--bayer needs an order");
      const auto f = parsePixelFormat(v);
      if (!f || !isBayer(*f)) return usageError("--bayer: unknown order '" + v + "'");
      bayer = *f;
    } else if (a == "--distortion") {
      if (!next() || !pingpose::tools::parseInt(v, 4, 8, &options.num_distortion))
        return usageError("--distortion: expected 4, 5 or 8");
    } else if (a == "--fix-principal-point") {
      options.fix_principal_point = true;
    } else if (a == "--fix-aspect-ratio") {
      options.fix_aspect_ratio = true;
    } else if (a == "--show") {
      if (!next()) return usageError("--show needs a directory");
      show_dir = v;
    } else if (a == "--source") {
      if (!next()) return usageError("--source needs a camera.source spec");
      source = v;
    } else if (a == "--frames") {
      if (!next() || !pingpose::tools::parseInt(v, 3, 1000, &frames))
        return usageError("--frames: expected a whole number in 3..1000");
    } else if (a == "--every") {
      if (!next() || !pingpose::tools::parseInt(v, 1, 10000, &every))
        return usageError("--every: expected a whole number in 1..10000");
    } else if (a == "--rate-hz") {
      if (!next()) return usageError("--rate-hz needs a number");
      char* end = nullptr;
      rate_hz = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(rate_hz > 0.0 && rate_hz <= 1000.0))
        return usageError("--rate-hz: expected a number in (0, 1000]");
    } else if (a == "--write-board") {
      if (!next()) return usageError("--write-board needs a PNG file");
      write_board = v;
    } else if (a == "--dpi") {
      if (!next() || !pingpose::tools::parseInt(v, 50, 2400, &dpi))
        return usageError("--dpi: expected a whole number in 50..2400");
    } else if (!a.empty() && a[0] == '-') {
      return usageError("unknown option " + a);
    } else {
      images.push_back(a);
    }
  }
  if (board_text.empty()) return usageError("--board is required");
  const auto board = calib::parseBoardSpec(board_text);
  if (!board) return usageError(board.error());
  if (auto e = options.validate()) return usageError(*e);

  if (!write_board.empty()) {
    // Whole printer dots per square; the square printed is then within half a dot of the spec.
    const double dot_m = 0.0254 / dpi;
    const int dots = std::max(4, static_cast<int>(std::lround(board->square_m / dot_m)));
    auto print = calib::drawBoard(board.value(), board->square_m / dots, board->square_m);
    if (!print) return usageError(print.error());
    if (!cv::imwrite(write_board, print->image)) {
      std::cerr << "pingpose-calibrate-camera: " << write_board << ": cannot write\n";
      return 2;
    }
    std::cerr << "pingpose-calibrate-camera: wrote " << write_board << " (" << print->image.cols
              << " x " << print->image.rows << " dots): print it at " << dpi
              << " dpi without scaling, then measure a square (should be " << board->square_m * 1000
              << " mm) and pass the measured size in --board\n";
    return 0;
  }
  if (images.empty() == source.empty())
    return usageError("give either IMAGE files or --source, not both or neither");
  if (!show_dir.empty()) std::filesystem::create_directories(show_dir);

  calib::BoardDetector detector(board.value());
  std::vector<calib::BoardView> views;
  std::vector<std::string> view_names;
  cv::Size size;
  int problems = 0;
  auto take = [&](const cv::Mat& image, const std::string& name) {
    if (size.area() == 0) size = image.size();
    if (image.size() != size) {
      std::cerr << "pingpose-calibrate-camera: " << name << ": image is " << image.cols << "x"
                << image.rows << " but the first was " << size.width << "x" << size.height
                << " (skipped)\n";
      ++problems;
      return;
    }
    const cv::Mat grey = toGrey(image, bayer);
    const auto view = detector.detect(grey);
    if (!show_dir.empty())
      writeShown(show_dir, std::filesystem::path(name).stem().string(), grey,
                 view ? &*view : nullptr);
    if (!view) {
      std::cerr << "pingpose-calibrate-camera: " << name << ": no board found (skipped)\n";
      return;
    }
    std::cerr << "pingpose-calibrate-camera: " << name << ": " << view->image_px.size()
              << " corners\n";
    views.push_back(*view);
    view_names.push_back(name);
  };
  if (!source.empty()) {
    agent::RealtimeClock clock;
    agent::CameraSection section;
    section.source = source;
    section.format = bayer;
    section.rate_hz = rate_hz;
    auto camera = agent::makeCameraSource(section, &clock);
    if (!camera) {
      std::cerr << "pingpose-calibrate-camera: " << camera.error() << "\n";
      return 2;
    }
    agent::CameraFrame frame;
    // Frames far apart in time, so that the board is moved between views.
    for (std::uint64_t k = 0; static_cast<int>(views.size()) < frames; ++k) {
      if (!camera.value()->grab(&frame)) {
        std::cerr << "pingpose-calibrate-camera: " << camera.value()->lastError() << "\n";
        break;
      }
      if (k % static_cast<std::uint64_t>(every) != 0) continue;
      take(frame.image, "frame_" + std::to_string(frame.sequence));
    }
  } else {
    for (const std::string& path : images) {
      const cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
      if (image.empty() || image.depth() != CV_8U) {
        std::cerr << "pingpose-calibrate-camera: " << path
                  << ": cannot read image (missing file, unsupported format or not 8-bit)\n";
        ++problems;
        continue;
      }
      take(image, path);
    }
  }

  auto result = calib::calibrate(views, size, options);
  if (!result) {
    std::cerr << "pingpose-calibrate-camera: " << result.error() << "\n";
    return 1;
  }
  const calib::CalibrationResult& r = result.value();
  // The coverage grid, one character per cell: '.' no corner, else the corners' count (9+).
  std::cerr << "pingpose-calibrate-camera: image coverage " << std::lround(100 * r.coverage)
            << " % of " << r.cells_x << " x " << r.cells_y
            << " cells (empty cells '.': move the board there)\n";
  for (int y = 0; y < r.cells_y; ++y) {
    std::string row = "  ";
    for (int x = 0; x < r.cells_x; ++x) {
      const int n = r.corners_per_cell[static_cast<std::size_t>(y) * r.cells_x + x];
      row += n == 0 ? '.' : static_cast<char>('0' + std::min(n, 9));
    }
    std::cerr << row << "\n";
  }
  if (!out_path.empty()) {
    if (auto w = calib::writeOpenCvCalibration(out_path, r, board.value()); !w) {
      std::cerr << "pingpose-calibrate-camera: " << w.error() << "\n";
      return 2;
    }
  }
  if (!ros_path.empty()) {
    if (auto w = calib::writeRosCameraInfo(ros_path, r, camera_name); !w) {
      std::cerr << "pingpose-calibrate-camera: " << w.error() << "\n";
      return 2;
    }
  }
  JsonWriter j;
  const CameraModel& c = r.camera;
  j.beginObject().key("board").value(board->describe()).key("views").value(r.views);
  j.key("corners").value(r.corners).key("rms_px").value(r.rms_px);
  j.key("coverage").value(r.coverage);
  j.key("image_size").beginArray().value(c.width_px).value(c.height_px).endArray();
  j.key("fx_px").value(c.fx_px).key("fy_px").value(c.fy_px);
  j.key("cx_px").value(c.cx_px).key("cy_px").value(c.cy_px);
  j.key("distortion").beginArray();
  for (int i = 0; i < c.num_distortion; ++i) j.value(c.distortion[i]);
  j.endArray();
  j.key("view_rms_px").beginObject();
  for (std::size_t i = 0; i < view_names.size() && i < r.view_rms_px.size(); ++i)
    j.key(view_names[i]).value(r.view_rms_px[i]);
  j.endObject().endObject();
  std::cout << j.str() << "\n";
  return problems == 0 ? 0 : 2;
}

#include "pingpose/calib/camera_calibration.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <utility>

#include "pingpose/common/transforms.hpp"

namespace pingpose::calib {
namespace {

namespace aruco = cv::aruco;

// cv::aruco's predefined dictionaries by name.
const std::vector<std::pair<const char*, aruco::PREDEFINED_DICTIONARY_NAME>>& dictionaries() {
  static const std::vector<std::pair<const char*, aruco::PREDEFINED_DICTIONARY_NAME>> names = {
      {"DICT_4X4_50", aruco::DICT_4X4_50},
      {"DICT_4X4_100", aruco::DICT_4X4_100},
      {"DICT_4X4_250", aruco::DICT_4X4_250},
      {"DICT_4X4_1000", aruco::DICT_4X4_1000},
      {"DICT_5X5_50", aruco::DICT_5X5_50},
      {"DICT_5X5_100", aruco::DICT_5X5_100},
      {"DICT_5X5_250", aruco::DICT_5X5_250},
      {"DICT_5X5_1000", aruco::DICT_5X5_1000},
      {"DICT_6X6_50", aruco::DICT_6X6_50},
      {"DICT_6X6_100", aruco::DICT_6X6_100},
      {"DICT_6X6_250", aruco::DICT_6X6_250},
      {"DICT_6X6_1000", aruco::DICT_6X6_1000},
      {"DICT_7X7_50", aruco::DICT_7X7_50},
      {"DICT_7X7_100", aruco::DICT_7X7_100},
      {"DICT_7X7_250", aruco::DICT_7X7_250},
      {"DICT_7X7_1000", aruco::DICT_7X7_1000},
      {"DICT_ARUCO_ORIGINAL", aruco::DICT_ARUCO_ORIGINAL},
      {"DICT_APRILTAG_16h5", aruco::DICT_APRILTAG_16h5},
      {"DICT_APRILTAG_25h9", aruco::DICT_APRILTAG_25h9},
      {"DICT_APRILTAG_36h10", aruco::DICT_APRILTAG_36h10},
      {"DICT_APRILTAG_36h11", aruco::DICT_APRILTAG_36h11},
  };
  return names;
}

std::optional<aruco::PREDEFINED_DICTIONARY_NAME> dictionaryByName(const std::string& name) {
  for (const auto& [n, d] : dictionaries())
    if (name == n) return d;
  return std::nullopt;
}

// Codes in a predefined dictionary: the number after the last '_' (DICT_4X4_50), or the
// fixed sizes of the original and AprilTag families.
int dictionarySize(const std::string& name) {
  if (name == "DICT_ARUCO_ORIGINAL") return 1024;
  if (name == "DICT_APRILTAG_16h5") return 30;
  if (name == "DICT_APRILTAG_25h9") return 35;
  if (name == "DICT_APRILTAG_36h10") return 2320;
  if (name == "DICT_APRILTAG_36h11") return 587;
  return std::atoi(name.c_str() + name.rfind('_') + 1);
}

cv::Ptr<aruco::CharucoBoard> makeCharuco(const BoardSpec& s) {
  return aruco::CharucoBoard::create(
      s.squares_x, s.squares_y, static_cast<float>(s.square_m), static_cast<float>(s.marker_m),
      aruco::getPredefinedDictionary(*dictionaryByName(s.dictionary)));
}

bool parsePositive(const std::string& text, double* out) {
  char* end = nullptr;
  *out = std::strtod(text.c_str(), &end);
  return end != text.c_str() && *end == '\0' && std::isfinite(*out) && *out > 0.0;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream ss(s);
  std::string p;
  while (std::getline(ss, p, sep)) parts.push_back(p);
  if (!s.empty() && s.back() == sep) parts.emplace_back();
  return parts;
}

// The shortest text that reads back as v.
std::string numberText(double v) {
  std::ostringstream o;
  for (int digits = 6; digits <= 17; ++digits) {
    o.str("");
    o << std::setprecision(digits) << v;
    if (std::strtod(o.str().c_str(), nullptr) == v) break;
  }
  return o.str();
}

}  // namespace

std::optional<std::string> BoardSpec::validate() const {
  if (squares_x < 3 || squares_y < 3 || squares_x > 100 || squares_y > 100)
    return "squares: each side must be 3..100 squares";
  if (!(std::isfinite(square_m) && square_m > 0.0)) return "square_m: must be > 0";
  if (type == BoardType::kCharuco) {
    if (!(std::isfinite(marker_m) && marker_m > 0.0 && marker_m < square_m))
      return "marker_m: must be > 0 and smaller than square_m";
    if (!dictionaryByName(dictionary))
      return "dictionary: unknown '" + dictionary + "' (expected a cv::aruco DICT_* name)";
    // ChArUco puts one marker in every white square.
    const int markers = (squares_x * squares_y) / 2;
    if (markers > dictionarySize(dictionary))
      return "dictionary: " + dictionary + " has " + std::to_string(dictionarySize(dictionary)) +
             " markers, the board needs " + std::to_string(markers);
  }
  return std::nullopt;
}

std::string BoardSpec::describe() const {
  std::ostringstream o;
  o << (type == BoardType::kChessboard ? "chessboard:" : "charuco:") << squares_x << "x"
    << squares_y << ":" << numberText(square_m);
  if (type == BoardType::kCharuco) o << ":" << numberText(marker_m) << ":" << dictionary;
  return o.str();
}

Result<BoardSpec> parseBoardSpec(const std::string& text) {
  using R = Result<BoardSpec>;
  const std::string where = "board '" + text + "': ";
  const std::vector<std::string> p = split(text, ':');
  BoardSpec s;
  if (p.empty() || (p[0] != "chessboard" && p[0] != "charuco"))
    return R::failure(where +
                      "expected chessboard:COLSxROWS:SQUARE_M or "
                      "charuco:COLSxROWS:SQUARE_M:MARKER_M[:DICTIONARY]");
  s.type = p[0] == "chessboard" ? BoardType::kChessboard : BoardType::kCharuco;
  const std::size_t need = s.type == BoardType::kChessboard ? 3 : 4;
  const std::size_t most = s.type == BoardType::kChessboard ? 3 : 5;
  if (p.size() < need || p.size() > most)
    return R::failure(where + (s.type == BoardType::kChessboard
                                   ? "expected chessboard:COLSxROWS:SQUARE_M"
                                   : "expected charuco:COLSxROWS:SQUARE_M:MARKER_M[:DICTIONARY]"));
  const std::size_t x = p[1].find('x');
  char* end = nullptr;
  if (x == std::string::npos)
    return R::failure(where + "squares: expected COLSxROWS, not '" + p[1] + "'");
  const std::string cols = p[1].substr(0, x), rows = p[1].substr(x + 1);
  s.squares_x = static_cast<int>(std::strtol(cols.c_str(), &end, 10));
  const bool cols_ok = !cols.empty() && *end == '\0';
  s.squares_y = static_cast<int>(std::strtol(rows.c_str(), &end, 10));
  if (!cols_ok || rows.empty() || *end != '\0')
    return R::failure(where + "squares: expected COLSxROWS, not '" + p[1] + "'");
  if (!parsePositive(p[2], &s.square_m))
    return R::failure(where + "square size: expected metres > 0, not '" + p[2] + "'");
  if (s.type == BoardType::kCharuco) {
    if (!parsePositive(p[3], &s.marker_m))
      return R::failure(where + "marker size: expected metres > 0, not '" + p[3] + "'");
    if (p.size() == 5) s.dictionary = p[4];
  }
  if (auto e = s.validate()) return R::failure(where + *e);
  return R(s);
}

Result<BoardPrint> drawBoard(const BoardSpec& spec, double texel_m, double margin_m) {
  using R = Result<BoardPrint>;
  if (auto e = spec.validate()) return R::failure(*e);
  const double per_square = spec.square_m / texel_m;
  const int sq = static_cast<int>(std::lround(per_square));
  if (!(texel_m > 0.0) || sq < 4 || std::abs(per_square - sq) > 1e-6)
    return R::failure("texel_m: the square (" + numberText(spec.square_m) +
                      " m) must be a whole number (>= 4) of texels of " + numberText(texel_m) +
                      " m");
  const int margin = static_cast<int>(std::lround(std::max(0.0, margin_m) / texel_m));
  const int w = spec.squares_x * sq, h = spec.squares_y * sq;
  BoardPrint print;
  print.texel_m = texel_m;
  print.origin_m = cv::Point2d(-margin * texel_m, -margin * texel_m);
  print.image = cv::Mat(h + 2 * margin, w + 2 * margin, CV_8UC1, cv::Scalar(255));
  cv::Mat board = print.image(cv::Rect(margin, margin, w, h));
  if (spec.type == BoardType::kCharuco) {
    // OpenCV's own drawing: texel (c, r) is [c, c + 1] * texel_m of its board frame.
    makeCharuco(spec)->draw(cv::Size(w, h), board, 0, 1);
  } else {
    // The top-left square black, as OpenCV's ChArUco boards.
    for (int j = 0; j < spec.squares_y; ++j)
      for (int i = 0; i < spec.squares_x; ++i)
        if ((i + j) % 2 == 0) board(cv::Rect(i * sq, j * sq, sq, sq)).setTo(0);
  }
  return R(std::move(print));
}

struct BoardDetector::Impl {
  cv::Ptr<aruco::CharucoBoard> charuco;
  cv::Ptr<aruco::DetectorParameters> params;
};

BoardDetector::BoardDetector(const BoardSpec& spec) : spec_(spec), impl_(std::make_unique<Impl>()) {
  assert(!spec_.validate());
  if (spec_.type == BoardType::kCharuco) {
    impl_->charuco = makeCharuco(spec_);
    impl_->params = aruco::DetectorParameters::create();
    impl_->params->cornerRefinementMethod = aruco::CORNER_REFINE_SUBPIX;
  }
}

BoardDetector::~BoardDetector() = default;

std::optional<BoardView> BoardDetector::detect(const cv::Mat& grey,
                                               const CameraModel* camera) const {
  BoardView v;
  if (spec_.type == BoardType::kChessboard) {
    const cv::Size inner(spec_.squares_x - 1, spec_.squares_y - 1);
    // The classic detector with cornerSubPix is fast; the sector-based one takes what it
    // misses (strong blur, low contrast).
    bool found = cv::findChessboardCorners(
        grey, inner, v.image_px, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
    if (found)
      cv::cornerSubPix(
          grey, v.image_px, cv::Size(5, 5), cv::Size(-1, -1),
          cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.001));
    else
      found = cv::findChessboardCornersSB(grey, inner, v.image_px, cv::CALIB_CB_ACCURACY);
    if (!found || static_cast<int>(v.image_px.size()) != inner.area()) return std::nullopt;
    for (int k = 0; k < inner.area(); ++k)
      v.board_m.emplace_back(static_cast<float>((k % inner.width + 1) * spec_.square_m),
                             static_cast<float>((k / inner.width + 1) * spec_.square_m), 0.0f);
    return v;
  }
  std::vector<std::vector<cv::Point2f>> marker_corners, rejected;
  std::vector<int> marker_ids;
  aruco::detectMarkers(grey, impl_->charuco->dictionary, marker_corners, marker_ids, impl_->params,
                       rejected);
  if (marker_ids.empty()) return std::nullopt;
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  if (camera) {
    const cv::Mat K = (cv::Mat_<double>(3, 3) << camera->fx_px, 0, camera->cx_px, 0, camera->fy_px,
                       camera->cy_px, 0, 0, 1);
    cv::Mat d(1, camera->num_distortion, CV_64F);
    for (int i = 0; i < camera->num_distortion; ++i) d.at<double>(i) = camera->distortion[i];
    aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, impl_->charuco, corners, ids,
                                     K, d);
  } else {
    aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, impl_->charuco, corners,
                                     ids);
  }
  if (static_cast<int>(ids.size()) < kMinCharucoCorners) return std::nullopt;
  v.image_px = corners;
  for (int id : ids) v.board_m.push_back(impl_->charuco->chessboardCorners[id]);
  return v;
}

std::optional<std::string> CalibrationOptions::validate() const {
  if (num_distortion != 4 && num_distortion != 5 && num_distortion != 8)
    return "num_distortion: must be 4, 5 or 8";
  if (coverage_cells_x < 1 || coverage_cells_y < 1 || coverage_cells_x > 64 ||
      coverage_cells_y > 64)
    return "coverage cells: each side must be 1..64";
  return std::nullopt;
}

void measureCoverage(const std::vector<BoardView>& views, cv::Size image_size, int cells_x,
                     int cells_y, CalibrationResult* r) {
  r->cells_x = cells_x;
  r->cells_y = cells_y;
  r->corners_per_cell.assign(static_cast<std::size_t>(cells_x) * cells_y, 0);
  for (const BoardView& v : views)
    for (const cv::Point2f& p : v.image_px) {
      const int cx =
          std::clamp(static_cast<int>((p.x + 0.5) * cells_x / image_size.width), 0, cells_x - 1);
      const int cy =
          std::clamp(static_cast<int>((p.y + 0.5) * cells_y / image_size.height), 0, cells_y - 1);
      ++r->corners_per_cell[static_cast<std::size_t>(cy) * cells_x + cx];
    }
  const auto filled = std::count_if(r->corners_per_cell.begin(), r->corners_per_cell.end(),
                                    [](int n) { return n > 0; });
  r->coverage = static_cast<double>(filled) / static_cast<double>(r->corners_per_cell.size());
}

Result<CalibrationResult> calibrate(const std::vector<BoardView>& views, cv::Size image_size,
                                    const CalibrationOptions& options) {
  using R = Result<CalibrationResult>;
  if (auto e = options.validate()) return R::failure(*e);
  if (views.size() < 3)
    return R::failure("calibration needs at least 3 views of the board, got " +
                      std::to_string(views.size()));
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  CalibrationResult r;
  for (const BoardView& v : views) {
    object.push_back(v.board_m);
    image.push_back(v.image_px);
    r.corners += static_cast<int>(v.image_px.size());
  }
  r.views = static_cast<int>(views.size());
  int flags = 0;
  if (options.num_distortion == 4) flags |= cv::CALIB_FIX_K3;
  if (options.num_distortion == 8) flags |= cv::CALIB_RATIONAL_MODEL;
  if (options.fix_principal_point) flags |= cv::CALIB_FIX_PRINCIPAL_POINT;
  if (options.fix_aspect_ratio) flags |= cv::CALIB_FIX_ASPECT_RATIO;
  cv::Mat K = cv::Mat::eye(3, 3, CV_64F), dist, std_intr, std_extr, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  try {
    r.rms_px = cv::calibrateCamera(object, image, image_size, K, dist, rvecs, tvecs, std_intr,
                                   std_extr, per_view, flags);
  } catch (const cv::Exception& e) {
    return R::failure(std::string("OpenCV's calibration failed: ") + e.what());
  }
  CameraModel& c = r.camera;
  c.width_px = image_size.width;
  c.height_px = image_size.height;
  c.fx_px = K.at<double>(0, 0);
  c.fy_px = K.at<double>(1, 1);
  c.cx_px = K.at<double>(0, 2);
  c.cy_px = K.at<double>(1, 2);
  c.num_distortion = options.num_distortion;
  c.distortion.fill(0.0);
  for (int i = 0; i < options.num_distortion && i < static_cast<int>(dist.total()); ++i)
    c.distortion[i] = dist.at<double>(i);
  if (auto e = c.validate()) return R::failure("the calibrated camera is not valid: " + *e);
  for (int i = 0; i < per_view.rows; ++i) r.view_rms_px.push_back(per_view.at<double>(i));
  measureCoverage(views, image_size, options.coverage_cells_x, options.coverage_cells_y, &r);
  return R(std::move(r));
}

Result<CalibrationResult> calibrateImages(const BoardDetector& detector,
                                          const std::vector<cv::Mat>& greys,
                                          const CalibrationOptions& options,
                                          std::vector<bool>* found) {
  using R = Result<CalibrationResult>;
  if (greys.empty()) return R::failure("no images");
  const cv::Size size = greys.front().size();
  auto pass = [&](const CameraModel* camera) {
    std::vector<BoardView> views;
    found->assign(greys.size(), false);
    for (std::size_t i = 0; i < greys.size(); ++i)
      if (auto v = detector.detect(greys[i], camera)) {
        views.push_back(std::move(*v));
        (*found)[i] = true;
      }
    return calibrate(views, size, options);
  };
  auto first = pass(nullptr);
  if (!first || detector.spec().type != BoardType::kCharuco) return first;
  const CameraModel camera = first->camera;
  return pass(&camera);
}

std::vector<Eigen::Isometry3d> calibrationPoses(const CameraModel& camera, const BoardSpec& board,
                                                int count) {
  const double w_m = board.squares_x * board.square_m, h_m = board.squares_y * board.square_m;
  const Eigen::Vector3d centre(0.5 * w_m, 0.5 * h_m, 0.0);
  const double fx = camera.fx_px, fy = camera.fy_px;
  const double distance = fx * w_m / (0.6 * camera.width_px);
  // Half the image's extent in normalised coordinates.
  const double half_x = 0.5 * camera.width_px / fx, half_y = 0.5 * camera.height_px / fy;
  const auto insideWithMargin = [&](const Eigen::Isometry3d& T) {
    for (int j = 1; j < board.squares_y; ++j)
      for (int i = 1; i < board.squares_x; ++i) {
        Eigen::Vector2d uv;
        if (!camera.project(T * Eigen::Vector3d(i * board.square_m, j * board.square_m, 0), &uv))
          return false;
        if (uv.x() < 8 || uv.y() < 8 || uv.x() > camera.width_px - 9 ||
            uv.y() > camera.height_px - 9)
          return false;
      }
    return true;
  };
  std::vector<Eigen::Isometry3d> poses;
  for (int k = 0; k < count; ++k) {
    const int cell = k % 9, round = k / 9;
    const int ix = cell % 3 - 1, iy = cell / 3 - 1;
    const double tilt = degToRad(25.0 + 20.0 * ((k * 7) % 5) / 4.0);
    // Tilted about the axis that turns the board's face towards the image centre; the
    // centre cell and every second round alternate the axis.
    const bool about_x = (ix == 0 && iy != 0) || ((ix != 0 && iy != 0) == (round % 2 == 1)) ||
                         (ix == 0 && iy == 0 && k % 2 == 0);
    const double sign = about_x ? (iy > 0 ? 1.0 : -1.0) : (ix > 0 ? -1.0 : 1.0);
    Eigen::Matrix3d R = (Eigen::AngleAxisd(about_x ? sign * tilt : 0.0, Eigen::Vector3d::UnitX()) *
                         Eigen::AngleAxisd(about_x ? 0.0 : sign * tilt, Eigen::Vector3d::UnitY()) *
                         Eigen::AngleAxisd(degToRad(8.0 * ((k % 3) - 1)), Eigen::Vector3d::UnitZ()))
                            .toRotationMatrix();
    const double d = distance * (1.0 + 0.15 * (round % 3));
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    for (double pull = 1.0; pull > 0.0; pull -= 0.05) {
      const Eigen::Vector3d p = d * Eigen::Vector3d(pull * ix * half_x, pull * iy * half_y, 1.0);
      T.translation() = p - R * centre;
      if (insideWithMargin(T)) break;
    }
    poses.push_back(T);
  }
  return poses;
}

Result<bool> writeOpenCvCalibration(const std::string& path, const CalibrationResult& r,
                                    const BoardSpec& board) {
  using R = Result<bool>;
  const CameraModel& c = r.camera;
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) return R::failure(path + ": cannot open for writing");
    fs << "image_width" << c.width_px << "image_height" << c.height_px;
    const cv::Mat K = (cv::Mat_<double>(3, 3) << c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1);
    cv::Mat d(1, c.num_distortion, CV_64F);
    for (int i = 0; i < c.num_distortion; ++i) d.at<double>(i) = c.distortion[i];
    fs << "camera_matrix" << K << "distortion_coefficients" << d;
    fs << "avg_reprojection_error" << r.rms_px;
    fs << "views" << r.views << "corners" << r.corners;
    fs << "image_coverage" << r.coverage;
    fs << "board" << board.describe();
    fs.release();
  } catch (const cv::Exception& e) {
    return R::failure(path + ": " + e.what());
  }
  return R(true);
}

Result<bool> writeRosCameraInfo(const std::string& path, const CalibrationResult& r,
                                const std::string& camera_name) {
  using R = Result<bool>;
  const CameraModel& c = r.camera;
  std::ofstream out(path);
  if (!out) return R::failure(path + ": cannot open for writing");
  const auto n = [](double v) { return numberText(v); };
  out << "image_width: " << c.width_px << "\n"
      << "image_height: " << c.height_px << "\n"
      << "camera_name: " << camera_name << "\n"
      << "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [" << n(c.fx_px) << ", 0, " << n(c.cx_px)
      << ", 0, " << n(c.fy_px) << ", " << n(c.cy_px) << ", 0, 0, 1]\n"
      << "distortion_model: " << (c.num_distortion == 8 ? "rational_polynomial" : "plumb_bob")
      << "\n";
  // plumb_bob always has five coefficients (k3 = 0 when it was fixed).
  const int count = c.num_distortion == 8 ? 8 : 5;
  out << "distortion_coefficients:\n  rows: 1\n  cols: " << count << "\n  data: [";
  for (int i = 0; i < count; ++i) out << (i ? ", " : "") << n(c.distortion[i]);
  out << "]\n"
      << "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
      << "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [" << n(c.fx_px) << ", 0, "
      << n(c.cx_px) << ", 0, 0, " << n(c.fy_px) << ", " << n(c.cy_px) << ", 0, 0, 0, 1, 0]\n";
  out.close();
  if (!out) return R::failure(path + ": write failed");
  return R(true);
}

double maxRayDifferencePx(const CameraModel& reference, const CameraModel& model, int step_px,
                          int border_px) {
  double worst = 0.0;
  for (int y = border_px; y < reference.height_px - border_px; y += step_px)
    for (int x = border_px; x < reference.width_px - border_px; x += step_px) {
      const Eigen::Vector2d uv(x, y);
      worst = std::max(worst, (model.distortNormalized(reference.undistortPixel(uv)) - uv).norm());
    }
  return worst;
}

double maxDistortionDifferencePx(const CameraModel& reference, const CameraModel& model,
                                 int step_px, int border_px) {
  const auto displacement = [](const CameraModel& m, const Eigen::Vector2d& uv) {
    return Eigen::Vector2d(uv - m.pixelOfNormalized(m.undistortPixel(uv)));
  };
  double worst = 0.0;
  for (int y = border_px; y < reference.height_px - border_px; y += step_px)
    for (int x = border_px; x < reference.width_px - border_px; x += step_px) {
      const Eigen::Vector2d uv(x, y);
      worst = std::max(worst, (displacement(reference, uv) - displacement(model, uv)).norm());
    }
  return worst;
}

}  // namespace pingpose::calib

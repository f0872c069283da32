#pragma once
// Camera calibration from views of a chessboard or ChArUco board, on OpenCV's calib3d and
// aruco modules (the board detection, the corner refinement and the calibration are
// OpenCV's; this adds the board description, the print, the image coverage and the two
// output formats the camera loader reads, common/include/pingpose/common/camera.hpp).
#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/result.hpp"

namespace pingpose::calib {

enum class BoardType { kChessboard, kCharuco };

// Both kinds count SQUARES (a chessboard of 10 x 7 squares has 9 x 6 inner corners, the
// ones used). The board frame B: x along the squares_x side, y along the other, origin at
// the board's top-left outer corner as printed, z into the print.
struct BoardSpec {
  BoardType type = BoardType::kChessboard;
  int squares_x = 10, squares_y = 7;
  double square_m = 0.025;
  double marker_m = 0.0;                   // ChArUco only: the ArUco marker's side
  std::string dictionary = "DICT_4X4_50";  // ChArUco only: cv::aruco's predefined name

  // Empty when valid; otherwise the first broken rule, naming the field.
  std::optional<std::string> validate() const;
  // The spec in parseBoardSpec()'s syntax.
  std::string describe() const;
};

// "chessboard:COLSxROWS:SQUARE_M" or "charuco:COLSxROWS:SQUARE_M:MARKER_M[:DICTIONARY]"
// (squares; metres; DICTIONARY one of cv::aruco's DICT_* names, default DICT_4X4_50).
// Errors quote the text and name the part that is wrong.
Result<BoardSpec> parseBoardSpec(const std::string& text);

// The board as printed, on white paper with a quiet zone of margin_m around it: texel (c, r)
// covers [origin + c * texel_m, origin + (c + 1) * texel_m] of x_B (y_B with r). The squares
// must be whole texels (square_m a multiple of texel_m to 1e-9; asserted by validate of the
// spec and checked here: an error otherwise).
struct BoardPrint {
  cv::Mat image;  // CV_8UC1, 0 black, 255 white
  double texel_m = 0.0;
  cv::Point2d origin_m;
};
Result<BoardPrint> drawBoard(const BoardSpec& spec, double texel_m, double margin_m);

// One view's corners: image pixels (distorted, (0,0) the centre of the top-left pixel) and
// the same corners on the board, in B.
struct BoardView {
  std::vector<cv::Point2f> image_px;
  std::vector<cv::Point3f> board_m;
};

class BoardDetector {
 public:
  // spec must validate (asserted).
  explicit BoardDetector(const BoardSpec& spec);
  ~BoardDetector();
  BoardDetector(const BoardDetector&) = delete;
  BoardDetector& operator=(const BoardDetector&) = delete;

  // The board's corners in an 8-bit grey image, refined to sub-pixel (cornerSubPix for a
  // chessboard, the ChArUco interpolation for ChArUco). nullopt when the board is not found:
  // a chessboard needs every inner corner, a ChArUco board at least kMinCharucoCorners.
  // camera: a first calibration, if there is one. The ChArUco corners are interpolated from
  // the markers, by a homography without it (off by pixels under strong distortion) and
  // through the camera model with it, so a ChArUco calibration runs twice (calibrateViews).
  std::optional<BoardView> detect(const cv::Mat& grey, const CameraModel* camera = nullptr) const;
  const BoardSpec& spec() const { return spec_; }

  static constexpr int kMinCharucoCorners = 8;

 private:
  struct Impl;
  BoardSpec spec_;
  std::unique_ptr<Impl> impl_;
};

struct CalibrationOptions {
  // Distortion coefficients fitted: 5 (k1 k2 p1 p2 k3, OpenCV's default), 4 (k3 fixed at 0,
  // for few views or a narrow lens) or 8 (the rational model, for wide lenses).
  int num_distortion = 5;
  bool fix_principal_point = false;
  bool fix_aspect_ratio = false;  // fx = fy
  int coverage_cells_x = 8, coverage_cells_y = 6;

  std::optional<std::string> validate() const;
};

struct CalibrationResult {
  CameraModel camera;
  double rms_px = 0.0;              // OpenCV's RMS reprojection error over all corners
  std::vector<double> view_rms_px;  // per view, in the order given
  int views = 0, corners = 0;
  // Image coverage: the share of a coverage_cells_x x coverage_cells_y grid over the image
  // whose cells hold at least one corner of some view (corners near the image's edges and
  // corners fix the distortion; an empty cell is where it is extrapolated), and the cells
  // themselves, row-major.
  double coverage = 0.0;
  int cells_x = 0, cells_y = 0;
  std::vector<int> corners_per_cell;
};

// Calibrates a camera of the given image size from views (at least 3). Fails with a reason
// when there are too few views or OpenCV's calibration throws.
Result<CalibrationResult> calibrate(const std::vector<BoardView>& views, cv::Size image_size,
                                    const CalibrationOptions& options);

// Detects the board in each grey image and calibrates; for ChArUco the corners are then
// interpolated again through that first calibration and the camera calibrated again.
// found[i]: whether image i gave a view (the result's view_rms_px follows the found ones).
Result<CalibrationResult> calibrateImages(const BoardDetector& detector,
                                          const std::vector<cv::Mat>& greys,
                                          const CalibrationOptions& options,
                                          std::vector<bool>* found);

// The coverage grid of a set of views (the fields coverage .. corners_per_cell).
void measureCoverage(const std::vector<BoardView>& views, cv::Size image_size, int cells_x,
                     int cells_y, CalibrationResult* result);

// Board poses T_camera_board for a calibration set of `count` views as a careful user takes
// them: the board's centre over a 3 x 3 grid of the image (corners included), about 45 % of
// the image wide, tilted 15..35 deg about alternating axes, turned a little in its plane,
// each pose pulled towards the image centre until every inner corner is at least 8 px
// inside the image. Deterministic in count.
std::vector<Eigen::Isometry3d> calibrationPoses(const CameraModel& camera, const BoardSpec& board,
                                                int count);

// OpenCV FileStorage YAML (image_width, image_height, camera_matrix, distortion_coefficients
// as !!opencv-matrix, plus avg_reprojection_error, the board and the coverage) and ROS
// camera_info YAML (plumb_bob for 4 or 5 coefficients, rational_polynomial for 8). Both read
// back with loadCameraFile(). Errors name the file.
Result<bool> writeOpenCvCalibration(const std::string& path, const CalibrationResult& result,
                                    const BoardSpec& board);
Result<bool> writeRosCameraInfo(const std::string& path, const CalibrationResult& result,
                                const std::string& camera_name);

// Two camera models compared over a grid of step_px over reference's image less a border of
// border_px (where no board corner reaches, the distortion is extrapolated), in pixels.
// Ray difference: the largest distance between a pixel and where `model` projects the ray
// `reference` sees there (intrinsics and distortion together; a small shift of the principal
// point shows here although the board poses absorb it).
double maxRayDifferencePx(const CameraModel& reference, const CameraModel& model, int step_px = 8,
                          int border_px = 0);
// Distortion difference: the largest difference between the two models' distortion
// displacements, the vector from where a pixel's ray would land without distortion (the
// model's own pinhole) to the pixel.
double maxDistortionDifferencePx(const CameraModel& reference, const CameraModel& model,
                                 int step_px = 8, int border_px = 0);

}  // namespace pingpose::calib

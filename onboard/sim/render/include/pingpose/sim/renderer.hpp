#pragma once
// Camera image renderer: what the vehicle's camera sees of the marker pattern (four balls on
// a black board) in front of a textured room, with shading, optional motion blur, lens
// distortion (through CameraModel), Bayer mosaic, shot + read noise and 8-bit quantisation,
// plus the ground truth. Everything is defined in the pattern frame P (docs/frames.md); the
// camera pose is given as T_camera_pattern (maps P coordinates to camera coordinates C).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/image.hpp"
#include "pingpose/common/pattern.hpp"
#include "pingpose/common/transforms.hpp"

namespace pingpose::sim {

// A loose sphere in the scene, for clutter tests.
struct Distractor {
  Eigen::Vector3d centre_pattern_m{0.0, 0.0, 0.3};  // in the pattern frame P
  double diameter_m = 0.04;
  Eigen::Vector3d bgr{0.02, 0.30, 0.95};  // linear reflectance 0..1, default orange
};

// A flat coloured rectangle on the back wall (e.g. orange non-round clutter). The wall is the
// plane z_P = -wall_distance_m; centre_wall_m = (x_P, y_P) of the patch centre on it and
// size_m its extent along x_P and y_P. Baked into the wall's texture, which repeats every
// kWallTileSizeM metres, so a patch also repeats at that period.
struct ClutterPatch {
  Eigen::Vector2d centre_wall_m{0.0, 0.0};
  Eigen::Vector2d size_m{0.1, 0.1};
  Eigen::Vector3d bgr{0.02, 0.30, 0.95};  // linear reflectance 0..1
};

struct RenderConfig {
  PixelFormat format = PixelFormat::kRggb;     // kBgr gives a 3-channel image
  Eigen::Vector3d ball_bgr{0.02, 0.30, 0.95};  // orange table-tennis ball, linear reflectance
  Eigen::Vector3d board_bgr{0.03, 0.03, 0.03};
  double board_margin_m = 0.08;  // board = markers' bounding rectangle + margin
  // Towards the light, in P (normalised internally): from above (-x_P) and the front (+z_P).
  Eigen::Vector3d light_dir_pattern{-0.50, 0.10, 0.86};
  double ambient = 0.35, diffuse = 0.65;  // shade = ambient + diffuse * max(0, n . l)
  double exposure_scale = 1.0;            // global brightness, multiplies linear radiance
  bool background = true;                 // cluttered room (wall + floor) behind/below
  std::uint32_t background_seed = 1;      // layout of the clutter
  double wall_distance_m = 1.5;           // back wall plane z_P = -wall_distance_m
  double floor_distance_m = 1.0;          // floor plane x_P = +floor_distance_m
  // Linear colour of rays that hit nothing (or everything behind the board when
  // background = false).
  Eigen::Vector3d void_bgr{0.04, 0.04, 0.04};
  std::vector<Distractor> distractors;
  std::vector<ClutterPatch> clutter_patches;
  // Photographs as the back wall's and the floor's albedo instead of the procedural room
  // (8-bit BGR, sRGB-encoded; null: procedural). Each is stretched over one texture tile,
  // kWallTileSizeM square, which repeats, with the photo's centre behind the pattern's origin:
  // on the wall its rows run along +y_P and its columns along -x_P, so the default rig's
  // camera (image rows along +y_P) sees it upright and unmirrored; on the floor its rows run
  // along +z_P and its columns along -y_P. Shared, not
  // copied, so the renderers of a benchmark set hold one decoded photo each.
  std::shared_ptr<const cv::Mat> wall_photo, floor_photo;
  // false: no balls and no board, only the room and the distractors (scenes without a pattern).
  bool show_pattern = true;
  // >= 1; poses interpolated between open and close. Used where the markers move by more
  // than kBlurSampleSpacingPx per exposure: one sample per that many pixels of motion.
  int motion_blur_samples = 1;
  int edge_supersampling = 4;  // n x n samples in pixels on a sphere's edge, 1..8
  bool noise = true;
  double read_noise_dn = 1.5;             // std dev, 8-bit DN
  double shot_noise_gain_e_per_dn = 8.0;  // Poisson shot noise via Gaussian approx

  // Empty when valid; otherwise a message naming the offending key.
  std::optional<std::string> validate() const;
};

struct RenderTruth {
  Eigen::Isometry3d T_camera_pattern = Eigen::Isometry3d::Identity();  // at mid exposure
  // Projection of each ball CENTRE (distorted pixels), L M R S order; NaN when the centre is
  // not in front of the camera.
  std::array<Eigen::Vector2d, 4> marker_px{};
  std::array<bool, 4> marker_visible{};      // centre in front of the camera and inside the image
  std::array<double, 4> marker_radius_px{};  // approximate apparent radius (0 if not in front)
};

inline constexpr double kBlurSampleSpacingPx = 0.75;

// Side of the wall and floor texture tiles (they repeat with this period).
inline constexpr double kWallTileSizeM = 5.12;

class Renderer {
 public:
  // camera, pattern and config must validate (asserted). Precomputes the per-pixel bearing
  // table, the noise table and the baked background textures.
  Renderer(CameraModel camera, Pattern pattern, RenderConfig config);

  // Renders one frame into *image (re-allocated only when size/type changes: CV_8UC1 Bayer
  // mosaic in config.format, or CV_8UC3 BGR). T_camera_pattern_open/_close: the pattern's pose
  // in the camera frame at shutter open/close (equal => no blur). frame_seed seeds the noise.
  // truth may be null. No heap allocation after the first frame of a given size.
  void render(const Eigen::Isometry3d& T_camera_pattern_open,
              const Eigen::Isometry3d& T_camera_pattern_close, std::uint64_t frame_seed,
              cv::Mat* image, RenderTruth* truth);
  void render(const Eigen::Isometry3d& T_camera_pattern, std::uint64_t frame_seed, cv::Mat* image,
              RenderTruth* truth);

  // Ground truth only (what render() fills in), for a pose at mid exposure.
  RenderTruth truthFor(const Eigen::Isometry3d& T_camera_pattern) const;

  const CameraModel& camera() const { return camera_; }
  const Pattern& pattern() const { return pattern_; }
  const RenderConfig& config() const { return config_; }
  // config must validate (asserted). Re-bakes the textures when the scene changed.
  void setConfig(const RenderConfig& config);

 private:
  // One ball or distractor for one pose, in the camera frame.
  struct SphereState {
    Eigen::Vector3d centre_camera_m = Eigen::Vector3d::Zero();
    double radius_m = 0.0;
    double tangent_m = 0.0;   // sqrt(|c|^2 - r^2): distance to the silhouette
    double px_per_rad = 1.0;  // image scale at the silhouette, for the edge band
    Eigen::Vector3d bgr_linear = Eigen::Vector3d::Zero();  // reflectance * exposure
    int x0 = 0, x1 = -1, y0 = 0, y1 = -1;  // inclusive pixel box; empty when x0 > x1
    bool board_can_occlude = false;
  };
  struct PoseState {
    Eigen::Matrix3d R_pattern_camera = Eigen::Matrix3d::Identity();
    Eigen::Vector3d camera_pattern_m = Eigen::Vector3d::Zero();  // camera centre in P
    Eigen::Vector3d light_camera = Eigen::Vector3d::UnitZ();
    std::vector<SphereState> spheres;  // sorted near to far, culled ones last
  };
  void bakeTextures();
  void preparePose(const Eigen::Isometry3d& T_camera_pattern, PoseState* pose) const;
  void sphereBox(const Eigen::Vector3d& c, double r, SphereState* s) const;
  void renderRow(const PoseState& pose, int y, bool linear_out, float* out);
  void shadePixel(const PoseState& pose, const int* cand, int num_cand, int x, int y,
                  bool linear_out, float* px) const;
  void finishRow(int y, const float* values, std::uint64_t frame_seed, std::uint8_t* out_row) const;
  float encode(float linear) const;

  CameraModel camera_;
  Pattern pattern_;
  RenderConfig config_;
  Eigen::Vector3d light_dir_pattern_;
  int channels_ = 1;

  // Undistorted normalised coordinates (x/z, y/z) of each pixel's ray, row-major.
  std::vector<float> ray_x_, ray_y_;
  // Range of ray_y_ over each row and of ray_x_ over each column, to turn a box in the
  // normalised plane into a pixel box under any (monotone) distortion.
  std::vector<float> row_y_min_, row_y_max_, col_x_min_, col_x_max_;
  // Standard normal samples, read at a per-row seeded offset.
  std::vector<float> normals_;
  // Baked textures per channel B, G, R: wall tile, floor tile, then board and void entries,
  // 8-bit gamma-encoded output DN after shading and exposure.
  std::array<std::vector<std::uint8_t>, 3> tex_;
  std::array<float, 256> decode_lut_{};  // DN -> linear
  std::vector<float> encode_lut_;        // sqrt(linear) -> DN
  // Scratch, sized once per camera.
  std::vector<std::int32_t> row_code_;
  std::vector<float> row_values_, row_accum_;
  std::vector<SphereState> spheres_;
  std::vector<int> active_;
  std::vector<PoseState> blur_poses_;
  bool baked_ = false;
};

// Mosaics a BGR 8-bit image into a Bayer raw image of the given order (docs/frames.md names).
// format must be a Bayer order; *raw is (re)allocated as CV_8UC1 of the same size.
void mosaic(const cv::Mat& bgr, PixelFormat format, cv::Mat* raw);

// Convenience for tests: T_camera_pattern for the default rig given the vehicle body pose in
// the world (default CameraMount and PatternPlacement from transforms.hpp).
Eigen::Isometry3d cameraFromVehicle(const Eigen::Isometry3d& T_world_body,
                                    const CameraMount& mount = {},
                                    const PatternPlacement& placement = {});

}  // namespace pingpose::sim

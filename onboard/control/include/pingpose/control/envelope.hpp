#pragma once
// The visibility envelope: where, in the world frame W, the camera sees all four balls of the
// pattern with a pixel margin, at a set-point and along the way the flight manager slews the
// set-point to it (docs/envelope.md). A pure class: no clock, no Qt, nothing throws; the
// checks allocate only when they refuse (the message).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/pattern.hpp"
#include "pingpose/common/transforms.hpp"

namespace pingpose {

struct EnvelopeConfig {
  // Every ball's projected disc (its silhouette's extent along u and v) must lie at least
  // this far inside the image, px: room for the vehicle's drift about its set-point (1 cm
  // sideways at 1.4 m is 5 px). docs/envelope.md derives the defaults.
  double margin_px = 15.0;
  // The vehicle tilts while it flies: a pose is in view when it is at level attitude and at
  // each of the four corners (roll, pitch) = (+-t, +-t), t = this. 0 checks level only.
  double tilt_margin_rad = 0.02;
  // While the set-point moves horizontally the vehicle pitches or rolls into the move and
  // out of it (docs/envelope.md has the tilts the simulator flies): path samples of a
  // horizontal move are also checked at +-this about the body axis across the motion, and
  // must keep every ball inside the image there (margin >= 0 px). 0: not checked.
  double move_tilt_rad = 0.12;
  // The vehicle holds a set-point only so well (overshoot after a descent, gusts): a target
  // also needs every ball inside the image (margin >= 0 px, level) with the vehicle this far
  // off it along +-x and +-y, and vertical_tolerance_m along +-z. 0: the set-point alone.
  double position_tolerance_m = 0.1;
  double vertical_tolerance_m = 0.1;
  // The estimator's operating range: a camera further than this from the centre of the balls
  // counts as out of view (docs/envelope.md: the closed loop lost the pattern on moves beyond).
  double max_distance_m = 2.5;
  // A path is sampled at most this far apart in position (m); yaw at most 1 deg apart.
  double path_step_m = 0.05;
  // Empty when valid, else a message naming the key (flight.envelope.*).
  std::optional<std::string> validate() const;
};

// How the flight manager slews its set-point towards a target: the position on the straight
// line to the target at the highest speed whose horizontal part is at most speed_xy_m_s and
// whose vertical part is at most climb_rate_m_s up or descent_rate_m_s down; yaw at
// yaw_rate_rad_s the short way round, independently. The defaults are
// FlightManagerConfig's (setpoint_speed_xy_m_s, takeoff_rate_m_s, landing_rate_m_s,
// setpoint_yaw_rate_rad_s).
struct SlewRates {
  double speed_xy_m_s = 0.5;
  double climb_rate_m_s = 0.4;
  double descent_rate_m_s = 0.3;
  double yaw_rate_rad_s = 0.8;
  // The flight manager's yaw-towards-the-pattern mode: on the way, the heading at each point
  // is the one facing this world point (x, y) instead of the slewed yaw.
  std::optional<Eigen::Vector2d> face_point_world_m;
};

// A regular grid axis: count >= 2 values from min to max inclusive (count 1: min alone).
struct GridAxis {
  double min = 0;
  double max = 0;
  int count = 0;
  double at(int i) const { return count > 1 ? min + (max - min) * i / (count - 1) : min; }
};

class VisibilityEnvelope {
 public:
  // Margins are clamped below at this; also the margin of a ball behind the camera, of a
  // camera behind the pattern board (the far side of the pattern plane), of non-finite input.
  static constexpr double kFloorMarginPx = -1000.0;

  // config must validate() and the camera must validate(); otherwise every pose is out of
  // view (marginPx() = kFloorMarginPx) and every check refuses with the validation message.
  // suggestion_box_world_m bounds the set-points a refusal may suggest (pass the flight
  // volume, z capped at the maximum height); the default is the default flight volume with
  // z in [0.2, 2.5].
  VisibilityEnvelope(const CameraModel& camera, const CameraMount& mount, const Pattern& pattern,
                     const PatternPlacement& placement, const EnvelopeConfig& config = {},
                     const Eigen::AlignedBox3d& suggestion_box_world_m = defaultSuggestionBox());

  static Eigen::AlignedBox3d defaultSuggestionBox() {
    return Eigen::AlignedBox3d(Eigen::Vector3d(0.3, -3.0, 0.2), Eigen::Vector3d(5.0, 3.0, 2.5));
  }

  // Worst (smallest) margin in px over the four balls and the tilt corners, for the body at
  // position_world_m with yaw yaw_rad: the distance from the nearest ball's disc to the
  // nearest image edge, positive inside. Negative: a ball is (partly) outside the image.
  // In [kFloorMarginPx, image size].
  double marginPx(const Eigen::Vector3d& position_world_m, double yaw_rad) const;
  // marginPx >= config margin_px.
  bool visible(const Eigen::Vector3d& position_world_m, double yaw_rad) const;

  // The heading (body x in W) that points the body at the centre of the balls' bounding box.
  double yawTowardsPattern(const Eigen::Vector3d& position_world_m) const;

  // A move of the set-point from (from, from_yaw) to (to, to_yaw) as SlewRates describes.
  // Empty when every sample of the path has margin >= min(margin_px, max(0, margin at from))
  // (so a move out of a marginal spot is allowed while it gets no worse) and the target has
  // margin >= margin_px. Else the first failing sample, its worst ball, and a suggestion.
  // Non-finite or non-positive rates, non-finite poses: refused.
  std::optional<std::string> checkMove(const Eigen::Vector3d& from, double from_yaw,
                                       const Eigen::Vector3d& to, double to_yaw,
                                       const SlewRates& rates = {}) const;

  // A vertical landing at (x, y, yaw) from z_from down to z_floor (the vehicle's resting
  // height). Empty when every sample has margin >= min(margin_px, max(0, margin at z_from)),
  // the sample at z_floor taken at level attitude only (the vehicle rests level on the floor).
  // Else the height below which the pattern is lost, and the nearest (x, y) on the horizontal
  // line through the pattern where the whole landing is in view at margin_px.
  std::optional<std::string> checkLanding(double x, double y, double yaw, double z_from,
                                          double z_floor) const;

  // A vertical take-off at (x, y, yaw) from z_floor (resting, level) up to z_to. Empty when
  // every ball stays inside the image on the way (margin >= 0 px, tilt corners included) and
  // the top is in view at margin_px (without the position tolerance: the vehicle climbs from
  // where it rests, and the next set-point is checked with it); else where it is lost.
  std::optional<std::string> checkClimb(double x, double y, double yaw, double z_floor,
                                        double z_to) const;

  // Margins for the ground station's views, row-major: out[j * a.count + i] is the margin at
  // grid point (a.at(i), b.at(j)). Top view: x = a, y = b at height z. Side view: x = a, z = b
  // at lateral y. out is resized (allocates only when it grows). False, with out empty, when
  // an axis has count < 1 or the grid more than 1e6 points.
  // face_point_world_m: every grid point at the heading facing it (yaw-towards-the-pattern
  // mode; yaw_rad unused) instead of at yaw_rad.
  bool topView(const GridAxis& x, const GridAxis& y, double z, double yaw_rad,
               std::vector<float>* out,
               const std::optional<Eigen::Vector2d>& face_point_world_m = std::nullopt) const;
  bool sideView(const GridAxis& x, const GridAxis& z, double y, double yaw_rad,
                std::vector<float>* out,
                const std::optional<Eigen::Vector2d>& face_point_world_m = std::nullopt) const;

  const EnvelopeConfig& config() const { return config_; }

 private:
  struct Worst {
    double margin_px = kFloorMarginPx;
    int ball = 0;  // MarkerId of the worst ball
    // 0 level, 1..4 tilt corners, 5 and 6 the move's tilt, 7..12 the tolerance points
    int attitude = 0;
    // 0 u low, 1 u high, 2 v low, 3 v high; -1 behind camera, -2 board, -3 out of range
    int edge = 0;
  };
  struct Sample {
    Eigen::Vector3d position_world_m = Eigen::Vector3d::Zero();
    double yaw_rad = 0;
    Worst worst;
  };
  struct Slew;
  // level_only: the level attitude alone (the vehicle resting on the floor).
  Worst worst(const Eigen::Vector3d& position_world_m, double yaw_rad,
              bool level_only = false) const;
  // As a set-point: worst() at the point, and at the six points of the position tolerance
  // (level) with margin_px added, so that margin_px is the one threshold.
  Worst target(const Eigen::Vector3d& position_world_m, double yaw_rad) const;
  // The two attitudes tilted by +-move_tilt_rad into a horizontal move along dir_world (unit,
  // world x-y) at the heading yaw_rad; attitude 5 and 6.
  Worst worstMoving(const Eigen::Vector3d& position_world_m, double yaw_rad,
                    const Eigen::Vector2d& dir_world) const;
  // The balls, the board origin and its normal in the yaw-less body-aligned frame at p.
  struct Scene {
    std::array<Eigen::Vector3d, 4> balls;
    Eigen::Vector3d board, normal;
  };
  Scene scene(const Eigen::Vector3d& position_world_m, double yaw_rad) const;
  // The margins of the balls seen by a camera at rotation R and centre cam (yaw-less body
  // frame at the vehicle) into w, as attitude k.
  void takeAttitude(const Eigen::Matrix3d& R, const Eigen::Vector3d& cam, const Scene& scene, int k,
                    Worst* w) const;
  // The margin a path sample needs when the path starts at margin from_margin_px.
  double threshold(double from_margin_px) const;
  std::string describe(const Eigen::Vector3d& p, double yaw_rad, const Worst& w) const;
  // A change that brings a set-point into view: operator text and its size (m; 10 deg of yaw
  // count as 0.25 m).
  struct Fix {
    double cost = 0;
    std::string text;
  };
  // The nearest visible yaw at p; the nearest visible point on the horizontal line through
  // the pattern origin at p's height; the nearest visible height at p's x, y. Searches stop
  // beyond max_cost and at the suggestion box. facing: yaw_rad is the heading towards the
  // pattern, not the operator's (words the text).
  std::optional<Fix> yawFix(const Eigen::Vector3d& p, double yaw_rad) const;
  std::optional<Fix> lineFix(const Eigen::Vector3d& p, double yaw_rad, double max_cost,
                             bool facing) const;
  std::optional<Fix> heightFix(const Eigen::Vector3d& p, double yaw_rad, double max_cost,
                               bool facing) const;
  // The cheapest of those fixes for the set-point (p, yaw_rad); failing all, facing the
  // pattern and the cheaper of distance and height.
  std::string suggestPose(const Eigen::Vector3d& p, double yaw_rad) const;
  // True with the first sample below the threshold (start included, target excluded).
  bool pathFails(const Slew& slew, Sample* fail) const;
  // checkMove() would accept it.
  bool moveOk(const Eigen::Vector3d& from, double from_yaw, const Eigen::Vector3d& to,
              double to_yaw, const SlewRates& rates) const;
  // True when a sample of the vertical segment is below threshold_px; fail and last_good_z
  // (the last sample above it) may be null.
  bool landingFails(double x, double y, double yaw, double z_from, double z_floor,
                    double threshold_px, Sample* fail, double* last_good_z) const;
  // Margins over a x b, b along world axis axis_b (1: y, 2: z), the third coordinate fixed.
  bool viewGrid(const GridAxis& a, const GridAxis& b, int axis_b, double fixed, double yaw_rad,
                std::vector<float>* out, const std::optional<Eigen::Vector2d>& face) const;

  CameraModel camera_;
  EnvelopeConfig config_;
  Eigen::AlignedBox3d box_;
  std::optional<std::string> invalid_;
  int attitudes_ = 1;
  // Per attitude k (0 level, 1..4 the tilt corners): the camera's rotation and centre in the
  // body frame turned back by the yaw, R_tilt_k * R_body_camera and R_tilt_k * t_body_camera;
  // R_world_camera = Rz(yaw) * R_level_camera_[k].
  std::array<Eigen::Matrix3d, 5> R_level_camera_{};
  std::array<Eigen::Vector3d, 5> camera_level_m_{};
  Eigen::Isometry3d T_body_camera_ = Eigen::Isometry3d::Identity();
  // The last move-tilt attitude worstMoving() used, for describe() (5 and 6).
  mutable std::array<Eigen::Matrix3d, 2> R_moving_camera_{};
  std::array<Eigen::Vector3d, 4> balls_world_m_{};
  double ball_radius_m_ = 0.02;
  Eigen::Vector3d board_origin_world_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d board_normal_world_ = Eigen::Vector3d::UnitX();
  Eigen::Vector3d balls_centre_world_m_ = Eigen::Vector3d::Zero();
};

}  // namespace pingpose

#pragma once
// Colour calibration (issue 14, section 4): fits the detector's HSV thresholds to the balls of
// one camera under its light, from a few frames that show the pattern. The pattern is first
// found with loose thresholds and the pattern's geometry (the estimator's P4P and
// confidence); the colours of the found balls' inner discs then give tight thresholds with a
// margin, which are checked to find the pattern again in every frame where it was found.
// Qt-free: pingpose-calibrate-colour and ground stations call it.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/image.hpp"
#include "pingpose/common/pattern.hpp"
#include "pingpose/common/result.hpp"
#include "pingpose/estimator/estimator.hpp"

namespace pingpose::colour_calib {

struct ColourCalibrationOptions {
  // The search: any warm, somewhat saturated colour (red through yellow).
  ColourThresholds loose{-30.0, 75.0, 0.30, 0.08};
  double inner_radius_fraction = 0.7;  // ball pixels: within this fraction of the radius
  // A find counts only if its four balls' mean hues lie within this of their common mean
  // (degrees) and each ball's median saturation passes the loose box: one colour, saturated.
  double max_ball_hue_spread_deg = 15.0;
  double quantile = 0.01;  // of the ball pixels left outside each fitted bound
  // Margins beyond the quantiles: hue (degrees) either side, saturation (absolute) below,
  // value (relative) below, each times a scale: the scales are tried in order, and the first
  // that finds the pattern in the most frames wins.
  double hue_margin_deg = 4.0;
  double saturation_margin = 0.10;
  double value_margin = 0.30;
  std::vector<double> margin_scales{1.0, 0.5, 1.5, 2.25, 3.4};
  // The fitted thresholds are never narrower than this in hue (degrees).
  double min_hue_width_deg = 12.0;
};

struct FrameFinding {
  bool found = false;        // the pattern was found with the loose thresholds
  bool found_after = false;  // ... and with the fitted ones
  const char* reason = "";   // the loose search's reason when not found
  double confidence = 0.0;
  std::array<Eigen::Vector2d, 4> centre_px{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                                           Eigen::Vector2d::Zero(),
                                           Eigen::Vector2d::Zero()};  // L M R S
  std::array<double, 4> radius_px{};  // from the pose: f * ball radius / depth
};

struct ColourCalibration {
  ColourThresholds thresholds;  // the result
  std::vector<FrameFinding> frames;
  int frames_found = 0, frames_found_after = 0;
  long ball_pixels = 0, background_pixels = 0;
  // Fraction of the background's pixels (away from the balls) that the fitted thresholds
  // accept, and that the loose ones did: how much other colour passes.
  double background_acceptance = 0.0, loose_background_acceptance = 0.0;
  double margin_scale = 1.0;  // the scale of the margins chosen
};

// frames: raw Bayer or BGR views of the camera's size. base: the estimator configuration
// whose colour is fitted (its other settings are kept). Fails with a message when no frame
// shows the pattern to the loose search, or a frame has another size.
Result<ColourCalibration> calibrateColour(const std::vector<ImageView>& frames,
                                          const CameraModel& camera, const Pattern& pattern,
                                          const EstimatorConfig& base,
                                          const ColourCalibrationOptions& options = {});

// A frame as BGR (raw Bayer demosaiced bilinearly, as the detector reads it).
cv::Mat toBgr(const ImageView& frame);

// What the fitted thresholds accept, to show a person: the frame dimmed, accepted pixels in
// their own colour, the found balls circled in green with their names (white when the fitted
// thresholds did not find the pattern again, none when the loose search found nothing).
cv::Mat calibrationOverlay(const ImageView& frame, const CameraModel& camera,
                           const ColourThresholds& thresholds, const FrameFinding& finding);

}  // namespace pingpose::colour_calib

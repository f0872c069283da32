#include "pingpose/colour_calib/colour_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "pingpose/common/image_cv.hpp"

namespace pingpose::colour_calib {

namespace {

struct Hsv {
  double h, s, v;  // degrees [0, 360), [0, 1], [0, 1] as ColourThresholds defines them
};

bool hsvOf(const cv::Vec3b& p, Hsv* out) {
  const double b = p[0], g = p[1], r = p[2];
  const double mx = std::max({b, g, r}), mn = std::min({b, g, r}), d = mx - mn;
  if (mx <= 0.0 || d <= 0.0) return false;
  double h = mx == r   ? 60.0 * (g - b) / d
             : mx == g ? 60.0 * (2.0 + (b - r) / d)
                       : 60.0 * (4.0 + (r - g) / d);
  if (h < 0) h += 360.0;
  *out = {h, d / mx, mx / 255.0};
  return true;
}

double quantile(std::vector<double>& v, double q) {
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(i), v.end());
  return v[i];
}

}  // namespace

cv::Mat toBgr(const ImageView& frame) {
  const cv::Mat src(frame.height, frame.width, isBayer(frame.format) ? CV_8UC1 : CV_8UC3,
                    const_cast<std::uint8_t*>(frame.data),
                    static_cast<std::size_t>(frame.stride_bytes));
  cv::Mat bgr;
  if (isBayer(frame.format))
    cv::cvtColor(src, bgr, bayerToBgrCode(frame.format));
  else
    bgr = src.clone();
  return bgr;
}

Result<ColourCalibration> calibrateColour(const std::vector<ImageView>& frames,
                                          const CameraModel& camera, const Pattern& pattern,
                                          const EstimatorConfig& base,
                                          const ColourCalibrationOptions& options) {
  using R = Result<ColourCalibration>;
  if (frames.empty()) return R::failure("no frames");
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (frames[i].width != camera.width_px || frames[i].height != camera.height_px)
      return R::failure("frame " + std::to_string(i + 1) + " is " +
                        std::to_string(frames[i].width) + "x" + std::to_string(frames[i].height) +
                        " but the camera calibration is " + std::to_string(camera.width_px) + "x" +
                        std::to_string(camera.height_px));
  ColourCalibration cal;
  EstimatorConfig loose = base;
  loose.detector.colour = options.loose;
  // The loose colour passes much clutter: no region limit may stop the search.
  loose.detector.max_regions = std::max(base.detector.max_regions, 4096);
  Estimator search(camera, pattern, loose);
  const double ball_r = 0.5 * pattern.ball_diameter_m;
  for (const ImageView& f : frames) {
    FrameFinding ff;
    const Estimate& e = search.process(f);
    ff.found = e.found;
    ff.reason = e.reason;
    ff.confidence = e.confidence;
    if (e.found) {
      const Eigen::Isometry3d T_cp = e.T_pattern_camera.inverse();
      for (int m = 0; m < 4; ++m) {
        ff.centre_px[m] = e.pose.image_px[m];
        const double z = (T_cp * pattern.markers_m[m]).z();
        ff.radius_px[m] = z > 0 ? camera.fx_px * ball_r / z : 0.0;
      }
      ++cal.frames_found;
    }
    cal.frames.push_back(ff);
  }
  auto noneFound = [&cal] {
    std::string why;
    for (std::size_t i = 0; i < cal.frames.size(); ++i)
      why += (i ? "; " : "") + std::string("frame ") + std::to_string(i + 1) + ": " +
             cal.frames[i].reason;
    return R::failure("the pattern was not found in any frame with the loose thresholds (" + why +
                      ")");
  };
  if (cal.frames_found == 0) return noneFound();

  // Colours of the balls' inner discs and of the background away from them. A find whose
  // four balls differ in colour (hue spread, or one unsaturated) is taken for a wrong one:
  // the loose box passes other warm things, and the four balls are of one colour.
  std::vector<double> hue, sat, val;
  std::vector<Hsv> background;
  auto circularMeanDeg = [](const std::vector<double>& h) {
    double cs = 0, sn = 0;
    for (double v : h) cs += std::cos(degToRad(v)), sn += std::sin(degToRad(v));
    return radToDeg(std::atan2(sn, cs));
  };
  for (std::size_t i = 0; i < frames.size(); ++i) {
    FrameFinding& ff = cal.frames[i];
    if (!ff.found) continue;
    const cv::Mat bgr = toBgr(frames[i]);
    std::array<std::vector<double>, 4> ball_h, ball_s, ball_v;
    std::vector<Hsv> frame_background;
    for (int y = 0; y < bgr.rows; ++y)
      for (int x = 0; x < bgr.cols; ++x) {
        int inner = -1;
        bool near = false;
        for (int m = 0; m < 4; ++m) {
          const double d = (Eigen::Vector2d(x, y) - ff.centre_px[m]).norm();
          if (d <= options.inner_radius_fraction * ff.radius_px[m]) inner = m;
          near |= d <= 2.0 * ff.radius_px[m] + 3.0;
        }
        Hsv c;
        const bool coloured = hsvOf(bgr.at<cv::Vec3b>(y, x), &c);
        if (!coloured) c = {0.0, 0.0, 0.0};
        if (inner >= 0) {
          ball_h[inner].push_back(c.h);
          ball_s[inner].push_back(c.s);
          ball_v[inner].push_back(c.v);
        } else if (!near && ((x ^ y) & 1) == 0) {
          frame_background.push_back(c);
        }
      }
    std::vector<double> ball_mean_h;
    bool consistent = true;
    for (int m = 0; m < 4; ++m) {
      if (ball_h[m].empty()) {
        consistent = false;
        break;
      }
      ball_mean_h.push_back(circularMeanDeg(ball_h[m]));
      std::vector<double> s_copy = ball_s[m];
      consistent &= quantile(s_copy, 0.5) >= options.loose.min_saturation;
    }
    if (consistent) {
      const double common = circularMeanDeg(ball_mean_h);
      for (double h : ball_mean_h)
        consistent &=
            std::abs(wrapAngle(degToRad(h - common))) <= degToRad(options.max_ball_hue_spread_deg);
    }
    if (!consistent) {
      ff.found = false;
      ff.reason =
          "found by the loose search, but its four balls differ in colour (not the pattern)";
      --cal.frames_found;
      continue;
    }
    for (int m = 0; m < 4; ++m) {
      hue.insert(hue.end(), ball_h[m].begin(), ball_h[m].end());
      sat.insert(sat.end(), ball_s[m].begin(), ball_s[m].end());
      val.insert(val.end(), ball_v[m].begin(), ball_v[m].end());
    }
    background.insert(background.end(), frame_background.begin(), frame_background.end());
  }
  if (cal.frames_found == 0) return noneFound();
  if (hue.size() < 20) return R::failure("the balls are too small to sample (under 20 pixels)");
  cal.ball_pixels = static_cast<long>(hue.size());
  cal.background_pixels = static_cast<long>(background.size());
  // Hue about its circular mean, so a red ball's hues on both sides of 0 stay together.
  const double centre = circularMeanDeg(hue);
  std::vector<double> rel;
  for (double h : hue) rel.push_back(centre + wrapAngle(degToRad(h - centre)) * 180.0 / kPi);
  const double q = options.quantile;
  const double h_lo = quantile(rel, q), h_hi = quantile(rel, 1.0 - q);
  const double s_lo = quantile(sat, q), v_lo = quantile(val, q);

  auto fit = [&](double scale) {
    ColourThresholds t;
    const double mid = 0.5 * (h_lo + h_hi);
    const double half = std::max(0.5 * (h_hi - h_lo) + options.hue_margin_deg * scale,
                                 0.5 * options.min_hue_width_deg);
    t.hue_min_deg = std::clamp(mid - half, -180.0, 359.0);
    t.hue_max_deg = std::clamp(mid + half, t.hue_min_deg + 1.0, 360.0);
    t.min_saturation = std::clamp(s_lo - options.saturation_margin * scale, 0.05, 1.0);
    t.min_value = std::clamp(v_lo * (1.0 - std::min(0.9, options.value_margin * scale)), 0.02, 1.0);
    // Never looser than the search that found the balls: its box held them.
    const ColourThresholds& l = options.loose;
    for (double k : {-360.0, 0.0, 360.0})
      if (mid + k >= l.hue_min_deg && mid + k <= l.hue_max_deg) {
        t.hue_min_deg = std::max(t.hue_min_deg, l.hue_min_deg - k);
        t.hue_max_deg = std::min(t.hue_max_deg, l.hue_max_deg - k);
      }
    t.min_saturation = std::max(t.min_saturation, l.min_saturation);
    t.min_value = std::max(t.min_value, l.min_value);
    return t;
  };
  auto accepts = [](const ColourThresholds& t, const Hsv& c) {
    if (c.v < t.min_value || c.s < t.min_saturation || c.s <= 0.0) return false;
    for (double k : {-360.0, 0.0, 360.0})
      if (c.h + k >= t.hue_min_deg && c.h + k <= t.hue_max_deg) return true;
    return false;
  };
  // The margin scale that finds the pattern again in the most frames, the tightest of equals:
  // wider is not always better (a wider box passes more clutter, which can hide the balls).
  int best_found = -1;
  for (double scale : options.margin_scales) {
    const ColourThresholds t = fit(scale);
    EstimatorConfig tight = base;
    tight.detector.colour = t;
    Estimator check(camera, pattern, tight);
    std::vector<bool> again(frames.size(), false);
    int found = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      again[i] = cal.frames[i].found && check.process(frames[i]).found;
      found += again[i];
    }
    if (found <= best_found) continue;
    best_found = found;
    cal.thresholds = t;
    cal.margin_scale = scale;
    cal.frames_found_after = found;
    for (std::size_t i = 0; i < frames.size(); ++i) cal.frames[i].found_after = again[i];
    if (found == cal.frames_found) break;
  }
  long bg_fit = 0, bg_loose = 0;
  for (const Hsv& c : background) {
    bg_fit += accepts(cal.thresholds, c);
    bg_loose += accepts(options.loose, c);
  }
  if (!background.empty()) {
    cal.background_acceptance = static_cast<double>(bg_fit) / background.size();
    cal.loose_background_acceptance = static_cast<double>(bg_loose) / background.size();
  }
  return cal;
}

cv::Mat calibrationOverlay(const ImageView& frame, const CameraModel& camera,
                           const ColourThresholds& thresholds, const FrameFinding& finding) {
  const cv::Mat bgr = toBgr(frame);
  DetectorConfig dc;
  dc.colour = thresholds;
  const MarkerDetector detector(dc, camera);
  cv::Mat out(bgr.size(), CV_8UC3);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      out.at<cv::Vec3b>(y, x) = detector.isMarkerColour(p[0], p[1], p[2]) ? p : p / 4;
    }
  if (finding.found) {
    const cv::Scalar colour =
        finding.found_after ? cv::Scalar(0, 255, 0) : cv::Scalar(255, 255, 255);
    for (int m = 0; m < 4; ++m) {
      const cv::Point c(static_cast<int>(std::lround(finding.centre_px[m].x())),
                        static_cast<int>(std::lround(finding.centre_px[m].y())));
      const int r = std::max(3, static_cast<int>(std::lround(finding.radius_px[m] + 3)));
      cv::circle(out, c, r, colour, 1, cv::LINE_AA);
      cv::putText(out, kMarkerNames[m], c + cv::Point(r + 2, -r), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                  colour, 1, cv::LINE_AA);
    }
  }
  return out;
}

}  // namespace pingpose::colour_calib

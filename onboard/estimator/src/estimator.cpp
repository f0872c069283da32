#include "pingpose/estimator/estimator.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>

namespace pingpose {

namespace {
// A detected radius has a standard deviation of SelectionConfig::radius_noise of it plus
// this (the circle fit's scatter on small balls).
constexpr double kRadiusNoisePx = 0.1;
// The pruning admits radii this many standard deviations (plus 0.25 px) off.
constexpr double kPruneSigmas = 4.0;
// A subset whose P3P solutions put S further than this from its image is not refined (the
// pose solver's threshold for trying other assignments).
constexpr double kGiveUpSPx = 8.0;

double microsecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

SortAxis sortAxisFor(const CameraMount& mount, const PatternPlacement& placement,
                     const Pattern& pattern) {
  // A level vehicle in front of the pattern, facing it: heading = direction from the
  // vehicle to the pattern, i.e. opposite to the pattern normal projected on the floor.
  const Eigen::Isometry3d T_world_pattern = placement.T_world_pattern();
  const Eigen::Vector3d normal_world = T_world_pattern.linear() * Eigen::Vector3d::UnitZ();
  const double yaw = std::atan2(-normal_world.y(), -normal_world.x());
  const Eigen::Isometry3d T_world_body = makeT_world_body(Eigen::Vector3d::Zero(), 0, 0, yaw);
  const Eigen::Matrix3d R_camera_pattern =
      (T_world_body * mount.T_body_camera()).linear().transpose() * T_world_pattern.linear();
  // The sort axis is the canonical +y (L -> R) direction of the pattern.
  const Eigen::Vector3d axis_camera =
      R_camera_pattern * pattern.T_pattern_canonical().linear() * Eigen::Vector3d::UnitY();
  if (std::abs(axis_camera.x()) > std::abs(axis_camera.y()))
    return axis_camera.x() > 0 ? SortAxis::kUAscending : SortAxis::kUDescending;
  return axis_camera.y() > 0 ? SortAxis::kVAscending : SortAxis::kVDescending;
}

Estimator::Estimator(const CameraModel& camera, const Pattern& pattern,
                     const EstimatorConfig& config)
    : camera_(camera),
      pattern_(pattern),
      config_(config),
      detector_(config.detector, camera),
      solver_(camera, pattern, config.pose),
      T_camera_body_(config.mount.T_body_camera().inverse()),
      T_world_pattern_(config.placement.T_world_pattern()) {
  assert(!camera.validate() && !pattern.validate() && !config.validate());
  for (const auto& a : pattern_.markers_m)
    for (const auto& b : pattern_.markers_m)
      pattern_diameter_m_ = std::max(pattern_diameter_m_, (a - b).norm());
  constexpr auto kN = static_cast<std::size_t>(DetectionResult::kMaxCandidates);
  bearing_.resize(kN);
  range_lo_.resize(kN);
  range_hi_.resize(kN);
  adjacent_.resize(kN);
  subsets_.reserve(static_cast<std::size_t>(config_.selection.max_subsets));
  hypotheses_.reserve(static_cast<std::size_t>(config_.selection.max_subsets));
  if (config_.auto_sort_axis) {
    config_.pose.sort_axis = sortAxisFor(config_.mount, config_.placement, pattern_);
    solver_.setConfig(config_.pose);
  }
}

void Estimator::setColourThresholds(const ColourThresholds& t) {
  config_.detector.colour = t;
  detector_.setColourThresholds(t);
}

void Estimator::setPoseConfig(const PoseConfig& c) {
  const SortAxis axis = config_.pose.sort_axis;
  config_.pose = c;
  if (config_.auto_sort_axis) config_.pose.sort_axis = axis;
  solver_.setConfig(config_.pose);
}

const Estimate& Estimator::process(const ImageView& image) {
  Estimate& e = estimate_;
  e.found = false;
  e.reason = "";
  e.confidence = 0.0;
  e.fit_confidence = e.size_confidence = e.posterior = 0.0;
  e.subsets_solved = 0;
  e.pose = PoseEstimate{};
  const auto t0 = std::chrono::steady_clock::now();
  if (image.validate() || image.width != camera_.width_px || image.height != camera_.height_px) {
    e.detection = DetectionResult{};
    e.reason = "image size does not match the camera calibration";
    e.detect_us = microsecondsSince(t0);
    e.pose_us = 0.0;
    return e;
  }
  detector_.detect(image, &e.detection);
  e.detect_us = microsecondsSince(t0);
  if (e.detection.num_markers < 4) {
    e.reason = e.detection.reason[0] != '\0' ? e.detection.reason : "fewer than four markers";
    e.pose_us = 0.0;
    return e;
  }
  const auto t1 = std::chrono::steady_clock::now();
  if (config_.selection.mode == SelectionMode::kPaper)
    selectPaper(&e);
  else
    selectByGeometry(&e);
  e.pose_us = microsecondsSince(t1);
  if (!e.pose.valid) {
    if (e.reason[0] == '\0') e.reason = e.pose.reason;
    return e;
  }
  e.T_pattern_camera = e.pose.T_pattern_camera;
  e.T_world_body = T_world_pattern_ * e.T_pattern_camera * T_camera_body_;
  if (e.confidence < config_.min_confidence) {
    e.reason = config_.selection.mode == SelectionMode::kGeometry && e.posterior < 0.5
                   ? "ambiguous: another pose fits the balls about as well"
                   : "confidence below threshold";
    return e;
  }
  e.found = true;
  return e;
}

void Estimator::selectPaper(Estimate* e) {
  std::array<Eigen::Vector2d, 4> points;
  for (int i = 0; i < 4; ++i) points[i] = e->detection.markers[i].centre_px;
  e->pose = solver_.solve(points);
  e->subsets_solved = 1;
  e->confidence = e->pose.valid ? e->pose.confidence : 0.0;
}

double Estimator::sizeConfidence(const PoseEstimate& pose,
                                 const std::array<double, 4>& radius_px) const {
  const double R = 0.5 * pattern_.ball_diameter_m;
  const Eigen::Isometry3d T_camera_pattern = pose.T_pattern_camera.inverse(Eigen::Isometry);
  double x = 0;
  for (int m = 0; m < 4; ++m) {
    const double predicted = apparentRadiusPx(T_camera_pattern * pattern_.markers_m[m], R);
    if (!(predicted > 0)) return 0.0;
    const double sigma = config_.selection.radius_noise * predicted + kRadiusNoisePx;
    const double z = (radius_px[pose.assignment[m]] - predicted) / sigma;
    x += z * z;
  }
  // Survival function of chi-square with 4 degrees of freedom.
  return (1.0 + 0.5 * x) * std::exp(-0.5 * x);
}

double Estimator::positionSigma(const PoseEstimate& pose, double sigma_px) const {
  // Residual Jacobian for X_c -> X_c + w x X_c + t (camera frame); the camera centre in P
  // moves by -R^T t, so its covariance has the eigenvalues of the t block of sigma^2 H^-1.
  const Eigen::Isometry3d T = pose.T_pattern_camera.inverse(Eigen::Isometry);
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  for (const Eigen::Vector3d& m : pattern_.markers_m) {
    const Eigen::Vector3d X = T * m;
    if (!(X.z() > 1e-9)) return std::numeric_limits<double>::infinity();
    const double iz = 1.0 / X.z();
    Eigen::Matrix<double, 2, 3> dp;
    dp << camera_.fx_px * iz, 0, -camera_.fx_px * X.x() * iz * iz,  //
        0, camera_.fy_px * iz, -camera_.fy_px * X.y() * iz * iz;
    Eigen::Matrix3d skew;
    skew << 0, X.z(), -X.y(), -X.z(), 0, X.x(), X.y(), -X.x(), 0;  // d(w x X)/dw = -[X]x
    Eigen::Matrix<double, 2, 6> J;
    J.leftCols<3>() = dp * skew;
    J.rightCols<3>() = dp;
    H.noalias() += J.transpose() * J;
  }
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(H);
  if (ldlt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  const Eigen::Matrix<double, 6, 6> cov = ldlt.solve(Eigen::Matrix<double, 6, 6>::Identity());
  const Eigen::Matrix3d ct =
      0.5 * (cov.bottomRightCorner<3, 3>() + cov.bottomRightCorner<3, 3>().transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(ct, Eigen::EigenvaluesOnly);
  const double lambda = eig.eigenvalues().maxCoeff();
  return lambda > 0 ? sigma_px * std::sqrt(lambda) : std::numeric_limits<double>::infinity();
}

double Estimator::apparentRadiusPx(const Eigen::Vector3d& centre_camera_m, double radius_m) const {
  // The silhouette of a sphere (half angle alpha, sin alpha = R / d) whose centre is theta
  // off the optical axis is an ellipse with semi-axes f sin(alpha) / sqrt(cos^2 theta -
  // sin^2 alpha) across and f sin(alpha) cos(alpha) / (cos^2 theta - sin^2 alpha) along the
  // radial direction; a fitted circle takes about their mean.
  const double d = centre_camera_m.norm();
  if (!(d > radius_m) || !(centre_camera_m.z() > 0)) return 0.0;
  const double sa = radius_m / d, ca = std::sqrt(1.0 - sa * sa);
  const double ct = centre_camera_m.z() / d;
  const double q = ct * ct - sa * sa;
  if (!(q > 0)) return 0.0;
  return 0.5 * camera_.fx_px * sa * (1.0 / std::sqrt(q) + ca / q);
}

namespace {

// Smallest distance between the points s a and t b, s in [a_lo, a_hi], t in [b_lo, b_hi],
// for unit vectors a and b with cos(angle) c and positive ranges. Convex in (s, t) with its
// free minimum at the origin, outside the box: the minimum lies on an edge of the box.
double closestOnRays(double c, double a_lo, double a_hi, double b_lo, double b_hi) {
  const auto d2 = [c](double s, double t) { return s * s + t * t - 2.0 * s * t * c; };
  double best = std::numeric_limits<double>::infinity();
  for (double s : {a_lo, a_hi}) best = std::min(best, d2(s, std::clamp(s * c, b_lo, b_hi)));
  for (double t : {b_lo, b_hi}) best = std::min(best, d2(std::clamp(t * c, a_lo, a_hi), t));
  return std::sqrt(std::max(0.0, best));
}

}  // namespace

void Estimator::selectByGeometry(Estimate* e) {
  const DetectionResult& det = e->detection;
  const int n = det.num_candidates;
  const SelectionConfig& sc = config_.selection;
  const double R = 0.5 * pattern_.ball_diameter_m;
  const bool prune = n > sc.prune_above_candidates;
  // Ranges of the balls from their radii (d = R sqrt(1 + 1 / rho^2), rho = tan of the
  // half angle; an off-axis ball images larger, which only widens the interval's use),
  // widened by kPruneSigmas standard deviations plus 0.25 px each way.
  for (int i = 0; i < n && prune; ++i) {
    const MarkerBlob& b = det.candidates[static_cast<std::size_t>(i)];
    const Eigen::Vector2d xy = camera_.hasDistortion() ? camera_.undistortPixel(b.centre_px)
                                                       : camera_.normalizedOfPixel(b.centre_px);
    bearing_[static_cast<std::size_t>(i)] = Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
    const double slack = kPruneSigmas * (sc.radius_noise * b.radius_px + kRadiusNoisePx) + 0.25;
    const double r_hi = b.radius_px + slack, r_lo = std::max(0.5, b.radius_px - slack);
    const auto range = [&](double r_px) {
      const double rho = r_px / camera_.fx_px;
      return R * std::sqrt(1.0 + 1.0 / (rho * rho));
    };
    range_lo_[static_cast<std::size_t>(i)] = range(r_hi);
    range_hi_[static_cast<std::size_t>(i)] = range(r_lo);
  }
  // Two balls of the pattern are at most its diameter apart (plus a ball for the error of
  // the centres' ranges).
  const double max_pair_m = pattern_diameter_m_ + pattern_.ball_diameter_m;
  for (int i = 0; i < n; ++i) {
    auto& adj = adjacent_[static_cast<std::size_t>(i)];
    adj = {0, 0};
    for (int j = i + 1; j < n; ++j) {
      bool ok = true;
      if (prune) {
        const auto I = static_cast<std::size_t>(i), J = static_cast<std::size_t>(j);
        ok = closestOnRays(bearing_[I].dot(bearing_[J]), range_lo_[I], range_hi_[I], range_lo_[J],
                           range_hi_[J]) <= max_pair_m;
      }
      if (ok) adj[static_cast<std::size_t>(j) >> 6] |= std::uint64_t{1} << (j & 63);
    }
  }
  // Every 4-clique of the compatibility graph, with the spread of its radii (log ratio of
  // the largest to the smallest) as the order of trial.
  subsets_.clear();
  const auto has = [&](int a, int b) {
    return (adjacent_[static_cast<std::size_t>(a)][static_cast<std::size_t>(b) >> 6] >> (b & 63)) &
           1u;
  };
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      if (!has(i, j)) continue;
      for (int k = j + 1; k < n; ++k) {
        if (!has(i, k) || !has(j, k)) continue;
        for (int l = k + 1; l < n; ++l) {
          if (!has(i, l) || !has(j, l) || !has(k, l)) continue;
          double lo = std::numeric_limits<double>::infinity(), hi = 0;
          for (int c : {i, j, k, l}) {
            const double r = det.candidates[static_cast<std::size_t>(c)].radius_px;
            lo = std::min(lo, r);
            hi = std::max(hi, r);
          }
          const double spread = std::log((hi + 1.0) / (lo + 1.0));
          subsets_.push_back({spread, {i, j, k, l}});
        }
      }
    }
  if (subsets_.empty()) {
    e->reason = "no four candidates are consistent with the pattern's size";
    return;
  }
  const std::size_t tried = std::min(subsets_.size(), static_cast<std::size_t>(sc.max_subsets));
  if (tried < subsets_.size())
    std::nth_element(subsets_.begin(), subsets_.begin() + static_cast<std::ptrdiff_t>(tried),
                     subsets_.end());
  // Every subset is solved; the best likelihood (fit x size) wins, and the others whose pose
  // differs from it are its alternatives.
  const double two_var = 2.0 * sc.centre_noise_px * sc.centre_noise_px;
  hypotheses_.clear();
  int best = -1;
  double best_weight = -1;
  PoseEstimate pose;
  for (std::size_t s = 0; s < tried; ++s) {
    const std::array<int, 4>& idx = subsets_[s].second;
    std::array<Eigen::Vector2d, 4> points;
    std::array<double, 4> radius;
    for (int q = 0; q < 4; ++q) {
      const MarkerBlob& b = det.candidates[static_cast<std::size_t>(idx[q])];
      points[q] = b.centre_px;
      radius[q] = b.radius_px;
    }
    pose = solver_.solve(points, kGiveUpSPx);
    ++e->subsets_solved;
    if (!pose.valid) continue;
    // The fit's outlier test takes five times the centre noise: 25 x two_var.
    const double fit = std::exp(-pose.sse_px2 / (25.0 * two_var));
    const double size = sizeConfidence(pose, radius);
    const double weight = fit * size;
    hypotheses_.push_back({pose.T_pattern_camera, std::exp(-pose.sse_px2 / two_var) * size});
    if (weight > best_weight || best < 0) {
      best_weight = weight;
      best = static_cast<int>(hypotheses_.size()) - 1;
      e->pose = pose;
      for (int m = 0; m < 4; ++m) e->pose.assignment[m] = idx[pose.assignment[m]];
      e->fit_confidence = fit;
      e->size_confidence = size;
    }
  }
  if (best < 0) {
    if (e->reason[0] == '\0') e->reason = pose.reason;
    return;
  }
  // Posterior of the best pose among the distinct hypotheses: the other subsets' poses and
  // the other optimum of its own balls (the planar pattern's flipped tilt), equal priors,
  // each weighed by its likelihood exp(-SSE / (2 sigma^2)) times its size term.
  const Eigen::Isometry3d& T_best = hypotheses_[static_cast<std::size_t>(best)].T_pattern_camera;
  const double best_likelihood = hypotheses_[static_cast<std::size_t>(best)].likelihood;
  double others = std::exp(-e->pose.alternative_sse_px2 / two_var) * e->size_confidence;
  for (const Hypothesis& h : hypotheses_)
    if (h.likelihood > 0 && distinctPoses(h.T_pattern_camera, T_best)) others += h.likelihood;
  e->posterior = best_likelihood > 0 ? best_likelihood / (best_likelihood + others) : 0.0;
  e->position_sigma_m = positionSigma(e->pose, sc.centre_noise_px);
  e->conditioning = std::erf(sc.max_position_error_m / (std::sqrt(2.0) * e->position_sigma_m));
  if (!std::isfinite(e->conditioning)) e->conditioning = 0.0;
  e->confidence = e->fit_confidence * e->size_confidence * e->posterior * e->conditioning;
}

}  // namespace pingpose

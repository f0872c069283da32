#include "pingpose/control/envelope.hpp"
#include "pingpose/control/control_fields.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pingpose {

namespace {
// How far the heading may lag the facing one on the way, in yaw-towards-the-pattern mode.
constexpr double kFaceLagRad = 0.1;

// The six points of the position tolerance, unit offsets along +-x, +-y, +-z.
Eigen::Vector3d toleranceOffset(int k) {
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  d[k / 2] = k % 2 ? 1.0 : -1.0;
  return d;
}
}  // namespace

namespace {

constexpr double kYawStepRad = kPi / 180.0;  // path and suggestion sampling of yaw
constexpr long kMaxPathSamples = 100000;     // longer paths are refused, not checked
constexpr double kSearchStepM = 0.01;        // suggestion search along a line or in height
constexpr int kMaxLegs = 8;                  // longest route a refusal suggests
constexpr double kYawPerMetre = 10.0 * kPi / 180.0 / 0.25;  // suggestion cost: 10 deg ~ 0.25 m

template <class... Args>
std::string format(const char* fmt, Args... args) {
  char buf[256];
  const int n = std::snprintf(buf, sizeof buf, fmt, args...);
  return std::string(
      buf, n < 0 ? 0 : std::min<std::size_t>(static_cast<std::size_t>(n), sizeof buf - 1));
}

// Degrees in [0, 360), for operator text (facing the default pattern is 180).
double yawDeg360(double yaw_rad) {
  double d = std::fmod(radToDeg(yaw_rad), 360.0);
  if (d < 0) d += 360.0;
  if (d >= 359.5) d -= 360.0;  // prints as 0, not 360
  return d;
}

// Extreme normalised coordinates a (x/z or y/z) of the tangent planes through the optical
// centre to a sphere of radius r at (c, cz) in that coordinate's plane: exact for a pinhole.
// Needs cz > r.
void silhouette(double c, double cz, double r, double* lo, double* hi) {
  const double d = cz * cz - r * r;
  const double s = r * std::sqrt(c * c + d);
  *lo = (c * cz - s) / d;
  *hi = (c * cz + s) / d;
}

// How a failing sample is introduced: out of the image, or only inside the margin.
const char* lead(double margin_px) {
  return margin_px < 0 ? "the pattern leaves the view" : "the pattern is too near the image edge";
}

}  // namespace

std::optional<std::string> EnvelopeConfig::validate() const {
  return checkRanges(*this);
}

VisibilityEnvelope::VisibilityEnvelope(const CameraModel& camera, const CameraMount& mount,
                                       const Pattern& pattern, const PatternPlacement& placement,
                                       const EnvelopeConfig& config,
                                       const Eigen::AlignedBox3d& suggestion_box_world_m)
    : camera_(camera), config_(config), box_(suggestion_box_world_m) {
  if (auto e = config.validate())
    invalid_ = "flight.envelope." + *e;
  else if (auto e2 = camera.validate())
    invalid_ = "camera: " + *e2;
  else if (auto e3 = mount.validate())
    invalid_ = "mount." + *e3;
  else if (!(std::isfinite(pattern.ball_diameter_m) && pattern.ball_diameter_m > 0))
    invalid_ = std::string("pattern.ball_diameter: must be > 0");
  else if (!placement.origin_world_m.allFinite())
    invalid_ = std::string("pattern.origin_world_m: not finite");
  else if (box_.isEmpty() || !box_.min().allFinite() || !box_.max().allFinite())
    invalid_ = std::string("envelope suggestion box: empty or not finite");
  for (const Eigen::Vector3d& m : pattern.markers_m)
    if (!m.allFinite()) invalid_ = std::string("pattern.markers: not finite");

  const Eigen::Isometry3d T_world_pattern = placement.T_world_pattern();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (int i = 0; i < 4; ++i) {
    balls_world_m_[i] = T_world_pattern * pattern.markers_m[i];
    lo = lo.cwiseMin(balls_world_m_[i]);
    hi = hi.cwiseMax(balls_world_m_[i]);
  }
  balls_centre_world_m_ = 0.5 * (lo + hi);
  ball_radius_m_ = 0.5 * pattern.ball_diameter_m;
  board_origin_world_m_ = T_world_pattern.translation();
  board_normal_world_ = T_world_pattern.linear().col(2);

  const Eigen::Isometry3d T_body_camera = mount.T_body_camera();
  T_body_camera_ = T_body_camera;
  const double t = config.tilt_margin_rad;
  attitudes_ = t > 0 ? 5 : 1;
  const double corners[5][2] = {{0, 0}, {t, t}, {t, -t}, {-t, t}, {-t, -t}};
  for (int k = 0; k < 5; ++k) {
    const Eigen::Matrix3d R_tilt = fromRollPitchYaw(corners[k][0], corners[k][1], 0.0);
    R_level_camera_[k] = R_tilt * T_body_camera.linear();
    camera_level_m_[k] = R_tilt * T_body_camera.translation();
  }
}

VisibilityEnvelope::Worst VisibilityEnvelope::worst(const Eigen::Vector3d& p, double yaw,
                                                    bool level_only) const {
  Worst w;
  if (invalid_ || !p.allFinite() || !std::isfinite(yaw)) return w;
  w.margin_px = 1e300;
  const Scene sc = scene(p, yaw);
  for (int k = 0, n = level_only ? 1 : attitudes_; k < n; ++k)
    takeAttitude(R_level_camera_[k], camera_level_m_[k], sc, k, &w);
  // Beyond the operating range: out of view, by 100 px per metre too far (monotone, for the
  // searches of a fix).
  const double range = (balls_centre_world_m_ - p).norm();
  if (range > config_.max_distance_m) {
    const double m = -100.0 * (range - config_.max_distance_m);
    if (m < w.margin_px) w = Worst{m, 0, 0, -3};
  }
  if (!(w.margin_px >= kFloorMarginPx)) w.margin_px = kFloorMarginPx;  // also NaN
  return w;
}

VisibilityEnvelope::Scene VisibilityEnvelope::scene(const Eigen::Vector3d& p, double yaw) const {
  // Rotate world offsets from p by -yaw.
  const double c = std::cos(yaw), s = std::sin(yaw);
  auto unyaw = [&](const Eigen::Vector3d& v) {
    return Eigen::Vector3d(c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z());
  };
  Scene sc;
  for (int i = 0; i < 4; ++i) sc.balls[i] = unyaw(balls_world_m_[i] - p);
  sc.board = unyaw(board_origin_world_m_ - p);
  sc.normal = unyaw(board_normal_world_);
  return sc;
}

void VisibilityEnvelope::takeAttitude(const Eigen::Matrix3d& R, const Eigen::Vector3d& cam,
                                      const Scene& sc, int k, Worst* w) const {
  const auto& balls = sc.balls;
  const Eigen::Vector3d& board = sc.board;
  const Eigen::Vector3d& normal = sc.normal;
  const double r = ball_radius_m_;
  const double u_max = camera_.width_px - 0.5, v_max = camera_.height_px - 0.5;
  const bool distorted = camera_.hasDistortion();
  auto take = [&](double m, int ball, int edge) {
    if (m < w->margin_px) *w = Worst{m, ball, k, edge};
  };
  if ((cam - board).dot(normal) <= 0) {
    take(kFloorMarginPx, 0, -2);
    return;
  }
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d q = R.transpose() * (balls[i] - cam);
    if (!(q.z() > r * 1.001)) {
      take(kFloorMarginPx, i, -1);
      continue;
    }
    double a0, a1, b0, b1;
    silhouette(q.x(), q.z(), r, &a0, &a1);
    silhouette(q.y(), q.z(), r, &b0, &b1);
    double u0, u1, v0, v1;
    if (distorted) {
      const double xc = q.x() / q.z(), yc = q.y() / q.z();
      u0 = camera_.distortNormalized({a0, yc}).x();
      u1 = camera_.distortNormalized({a1, yc}).x();
      v0 = camera_.distortNormalized({xc, b0}).y();
      v1 = camera_.distortNormalized({xc, b1}).y();
    } else {
      u0 = camera_.fx_px * a0 + camera_.cx_px;
      u1 = camera_.fx_px * a1 + camera_.cx_px;
      v0 = camera_.fy_px * b0 + camera_.cy_px;
      v1 = camera_.fy_px * b1 + camera_.cy_px;
    }
    take(u0 + 0.5, i, 0);
    take(u_max - u1, i, 1);
    take(v0 + 0.5, i, 2);
    take(v_max - v1, i, 3);
  }
}

VisibilityEnvelope::Worst VisibilityEnvelope::worstMoving(const Eigen::Vector3d& p, double yaw,
                                                          const Eigen::Vector2d& dir) const {
  Worst w;
  if (invalid_ || !p.allFinite() || !std::isfinite(yaw) || !dir.allFinite()) return w;
  w.margin_px = 1e300;
  const Scene sc = scene(p, yaw);
  // Thrust tilted along the motion in the body frame (FLU): forward needs nose down (+pitch),
  // leftward needs the right side up (-roll); braking the opposite.
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector3d d(c * dir.x() + s * dir.y(), -s * dir.x() + c * dir.y(), 0.0);
  const double t = config_.move_tilt_rad;
  for (int j = 0; j < 2; ++j) {
    const double sign = j == 0 ? 1.0 : -1.0;
    const Eigen::Matrix3d R_tilt = fromRollPitchYaw(-sign * t * d.y(), sign * t * d.x(), 0.0);
    R_moving_camera_[static_cast<std::size_t>(j)] = R_tilt * T_body_camera_.linear();
    takeAttitude(R_moving_camera_[static_cast<std::size_t>(j)],
                 R_tilt * T_body_camera_.translation(), sc, 5 + j, &w);
  }
  if (!(w.margin_px >= kFloorMarginPx)) w.margin_px = kFloorMarginPx;
  return w;
}

VisibilityEnvelope::Worst VisibilityEnvelope::target(const Eigen::Vector3d& p, double yaw) const {
  Worst w = worst(p, yaw);
  if (w.margin_px <= kFloorMarginPx) return w;
  for (int c = 0; c < 6; ++c) {
    const double tol = c < 4 ? config_.position_tolerance_m : config_.vertical_tolerance_m;
    if (!(tol > 0)) continue;
    const Eigen::Vector3d q = p + tol * toleranceOffset(c);
    Worst wc = worst(q, yaw, true);
    wc.margin_px = std::max(kFloorMarginPx, wc.margin_px + config_.margin_px);
    if (wc.margin_px < w.margin_px) {
      w = wc;
      w.attitude = 7 + c;  // a point of the tolerance
    }
  }
  return w;
}

double VisibilityEnvelope::marginPx(const Eigen::Vector3d& p, double yaw_rad) const {
  return target(p, yaw_rad).margin_px;
}

bool VisibilityEnvelope::visible(const Eigen::Vector3d& p, double yaw_rad) const {
  return marginPx(p, yaw_rad) >= config_.margin_px;
}

double VisibilityEnvelope::yawTowardsPattern(const Eigen::Vector3d& p) const {
  return std::atan2(balls_centre_world_m_.y() - p.y(), balls_centre_world_m_.x() - p.x());
}

double VisibilityEnvelope::threshold(double from_margin_px) const {
  return std::min(config_.margin_px, std::max(0.0, from_margin_px));
}

std::string VisibilityEnvelope::describe(const Eigen::Vector3d& p, double yaw,
                                         const Worst& w) const {
  std::string where =
      format("(%.2f, %.2f, %.2f) yaw %.0f deg", p.x(), p.y(), p.z(), yawDeg360(yaw));
  if (w.attitude >= 7) {
    const int c = w.attitude - 7;
    const double tol = c < 4 ? config_.position_tolerance_m : config_.vertical_tolerance_m;
    const Eigen::Vector3d at = p + tol * toleranceOffset(c);
    where += format(" with the vehicle %.2f m off it, at (%.2f, %.2f, %.2f)", tol, at.x(), at.y(),
                    at.z());
  } else if (w.attitude >= 5)
    where += format(" tilted %.1f deg into the move", radToDeg(config_.move_tilt_rad));
  else if (w.attitude > 0)
    where += format(" at %.1f deg roll and pitch", radToDeg(config_.tilt_margin_rad));
  const char* ball = kMarkerNames[static_cast<std::size_t>(w.ball)];
  const bool far_out = w.margin_px <= kFloorMarginPx;
  if (w.edge == -2) return where + " (the camera is behind the pattern board)";
  if (w.edge == -3)
    return where + format(" (the pattern is %.2f m away, beyond the estimator's range of %.1f m)",
                          (balls_centre_world_m_ - p).norm(), config_.max_distance_m);
  if (w.edge == -1) return where + format(" (ball %s behind the camera)", ball);
  // The image edge as seen from the vehicle: the camera axis the edge lies along, in the
  // yaw-less body frame.
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  axis[w.edge / 2] = (w.edge % 2) ? 1.0 : -1.0;
  const Eigen::Vector3d d =
      (w.attitude >= 7   ? R_level_camera_[0]
       : w.attitude >= 5 ? R_moving_camera_[static_cast<std::size_t>(w.attitude - 5)]
                         : R_level_camera_[static_cast<std::size_t>(w.attitude)]) *
      axis;
  const char* side = std::abs(d.z()) >= std::hypot(d.x(), d.y())
                         ? (d.z() > 0 ? "above the view" : "below the view")
                         : (d.y() > 0 ? "left of the view" : "right of the view");
  if (far_out) return where + format(" (ball %s far outside the image, %s)", ball, side);
  // A tolerance corner's margin carries margin_px on top (target()): it needs 0 px itself.
  const bool corner = w.attitude >= 7;
  const double m = corner ? w.margin_px - config_.margin_px : w.margin_px;
  if (m < 0) return where + format(" (ball %s %.0f px beyond the image edge, %s)", ball, -m, side);
  return where + format(" (ball %s only %.0f px inside the image edge, %s; margin %.0f px)", ball,
                        m, side, corner ? 0.0 : config_.margin_px);
}

std::optional<VisibilityEnvelope::Fix> VisibilityEnvelope::yawFix(const Eigen::Vector3d& p,
                                                                  double yaw) const {
  // The nearest visible yaw at this position, then the extent of its interval.
  for (int k = 1; k <= 180; ++k) {
    int dir = 0;
    if (visible(p, yaw + k * kYawStepRad))
      dir = 1;
    else if (visible(p, yaw - k * kYawStepRad))
      dir = -1;
    if (!dir) continue;
    int end = k;
    while (end < 360 && visible(p, yaw + dir * (end + 1) * kYawStepRad)) ++end;
    const double a = yawDeg360(yaw + dir * k * kYawStepRad);
    const double b = yawDeg360(yaw + dir * end * kYawStepRad);
    return Fix{k * kYawStepRad / kYawPerMetre,
               format("at this position it stays in view for yaw %.0f to %.0f deg", dir > 0 ? a : b,
                      dir > 0 ? b : a)};
  }
  return std::nullopt;
}

std::optional<VisibilityEnvelope::Fix> VisibilityEnvelope::lineFix(const Eigen::Vector3d& p,
                                                                   double yaw, double max_cost,
                                                                   bool facing) const {
  // Along the horizontal line from the pattern origin through p, at this height and yaw.
  const Eigen::Vector2d centre = board_origin_world_m_.head<2>();
  const Eigen::Vector2d off = p.head<2>() - centre;
  const double dist = off.norm();
  if (!(dist > 1e-6)) return std::nullopt;
  const Eigen::Vector2d u = off / dist;
  for (int k = 1; k * kSearchStepM <= std::min(max_cost, 10.0); ++k) {
    bool any_inside = false;
    for (int dir : {1, -1}) {
      const double dd = dist + dir * k * kSearchStepM;
      if (dd <= 0) continue;
      const Eigen::Vector2d xy = centre + dd * u;
      const Eigen::Vector3d q(xy.x(), xy.y(), p.z());
      if (!box_.contains(q)) continue;
      any_inside = true;
      if (!visible(q, yaw)) continue;
      return Fix{
          k * kSearchStepM,
          format("at this height%s it is in view from (%.2f, %.2f) %s (%.2f m %s)",
                 facing ? "" : " and yaw", q.x(), q.y(), dir > 0 ? "outwards" : "inwards",
                 k * kSearchStepM, dir > 0 ? "further from the pattern" : "closer to the pattern")};
    }
    if (!any_inside) break;
  }
  return std::nullopt;
}

std::optional<VisibilityEnvelope::Fix> VisibilityEnvelope::heightFix(const Eigen::Vector3d& p,
                                                                     double yaw, double max_cost,
                                                                     bool facing) const {
  // The nearest visible height at this x, y and yaw, then its interval.
  for (int k = 1; k * kSearchStepM <= std::min(max_cost, box_.sizes().z() + kSearchStepM); ++k) {
    int dir = 0;
    for (int d : {1, -1}) {
      const Eigen::Vector3d q(p.x(), p.y(), p.z() + d * k * kSearchStepM);
      if (q.z() < box_.min().z() - 1e-9 || q.z() > box_.max().z() + 1e-9) continue;
      if (visible(q, yaw)) {
        dir = d;
        break;
      }
    }
    if (!dir) continue;
    const double z0 = p.z() + dir * k * kSearchStepM;
    double z1 = z0;
    while (true) {
      const double zn = z1 + dir * kSearchStepM;
      if (zn < box_.min().z() - 1e-9 || zn > box_.max().z() + 1e-9) break;
      if (!visible(Eigen::Vector3d(p.x(), p.y(), zn), yaw)) break;
      z1 = zn;
    }
    return Fix{k * kSearchStepM,
               format("at this x, y%s it stays in view for z %.2f to %.2f m",
                      facing ? "" : " and yaw", std::min(z0, z1), std::max(z0, z1))};
  }
  return std::nullopt;
}

std::string VisibilityEnvelope::suggestPose(const Eigen::Vector3d& p, double yaw) const {
  // The cheapest single change (cost in metres, yaw at kYawPerMetre); failing that, facing the
  // pattern and then the cheapest change of distance or height.
  const double inf = 1e300;
  auto cheapest = [&](std::optional<Fix> best, double yaw_held, bool facing) {
    if (auto f = lineFix(p, yaw_held, best ? best->cost : inf, facing);
        f && (!best || f->cost < best->cost))
      best = f;
    if (auto f = heightFix(p, yaw_held, best ? best->cost : inf, facing);
        f && (!best || f->cost < best->cost))
      best = f;
    return best;
  };
  if (const auto best = cheapest(yawFix(p, yaw), yaw, false)) return best->text;
  const double facing = yawTowardsPattern(p);
  const std::string prefix = format("facing the pattern (yaw %.0f deg), ", yawDeg360(facing));
  if (visible(p, facing)) return prefix + "it is in view here";
  if (const auto best = cheapest(std::nullopt, facing, true)) return prefix + best->text;
  return "no set-point in view found nearby in yaw, height or distance";
}

// The flight manager's slew from (from, from_yaw) to (to, to_yaw): the position moves on the
// straight line at constant speed and arrives at t_pos, yaw turns at its rate and arrives at
// t_yaw; piecewise linear in time with a break at each arrival. Each piece is sampled so that
// consecutive samples are at most path_step_m apart in position and 1 deg in yaw.
struct VisibilityEnvelope::Slew {
  Slew(const Eigen::Vector3d& from, double from_yaw, const Eigen::Vector3d& to, double to_yaw,
       const SlewRates& rates, double path_step_m)
      : from(from), to(to), from_yaw(from_yaw), rates(rates) {
    dxy = (to - from).head<2>();
    len_xy = dxy.norm();
    const double dz = to.z() - from.z();
    const double rate_z = dz > 0 ? rates.climb_rate_m_s : rates.descent_rate_m_s;
    dyaw = wrapAngle(to_yaw - from_yaw);  // the short way, as the flight manager turns
    t_pos = std::max(len_xy / rates.speed_xy_m_s, std::abs(dz) / rate_z);
    t_yaw = std::abs(dyaw) / rates.yaw_rate_rad_s;
    t_end = std::max(t_pos, t_yaw);
    breaks = {0.0, std::min(t_pos, t_yaw), t_end};
    const double speed = t_pos > 0 ? (to - from).norm() / t_pos : 0.0;
    for (std::size_t j = 0; j < counts.size(); ++j) {
      const double ta = breaks[j], tb = breaks[j + 1];
      if (!(tb > ta)) continue;
      const double v = t_pos >= tb ? speed : 0.0;
      const double w = t_yaw >= tb ? rates.yaw_rate_rad_s : 0.0;
      double dt = 1e300;
      if (v > 0) dt = path_step_m / v;
      if (w > 0) dt = std::min(dt, kYawStepRad / w);
      const double n = std::ceil((tb - ta) / dt);
      counts[j] = n < static_cast<double>(kMaxPathSamples) ? std::max(1L, static_cast<long>(n))
                                                           : kMaxPathSamples;
      total += counts[j];
    }
  }
  void at(double t, Eigen::Vector3d* p, double* yaw) const {
    *p = t >= t_pos ? to : Eigen::Vector3d(from + (to - from) * (t / t_pos));
    *yaw = from_yaw + (t >= t_yaw ? dyaw : std::copysign(rates.yaw_rate_rad_s * t, dyaw));
  }

  Eigen::Vector3d from, to;
  double from_yaw;
  SlewRates rates;
  Eigen::Vector2d dxy;
  double len_xy, dyaw, t_pos, t_yaw, t_end;
  std::array<double, 3> breaks{};
  std::array<long, 2> counts{};
  long total = 0;
};

bool VisibilityEnvelope::pathFails(const Slew& slew, Sample* fail) const {
  const Worst w_from = worst(slew.from, slew.from_yaw);
  const double thr = threshold(w_from.margin_px);
  if (w_from.margin_px < thr) {
    *fail = Sample{slew.from, slew.from_yaw, w_from};
    return true;
  }
  // While xy moves (also at its start and end) the vehicle tilts into the move and out of it.
  const bool moves = config_.move_tilt_rad > 0 && slew.len_xy > 1e-9;
  const Eigen::Vector2d dir = moves ? Eigen::Vector2d(slew.dxy / slew.len_xy) : Eigen::Vector2d();
  auto tiltFails = [&](const Eigen::Vector3d& p, double yaw) {
    if (!moves) return false;
    const Worst w = worstMoving(p, yaw, dir);
    if (w.margin_px >= 0) return false;
    *fail = Sample{p, yaw, w};
    return true;
  };
  if (tiltFails(slew.from, slew.from_yaw)) return true;
  for (std::size_t j = 0; j < slew.counts.size(); ++j) {
    const double ta = slew.breaks[j], tb = slew.breaks[j + 1];
    const long n = slew.counts[j];
    for (long i = 1; i <= n; ++i) {
      const double t = i == n ? tb : ta + (tb - ta) * static_cast<double>(i) / n;
      if (t >= slew.t_end) break;  // the target is checked by the caller, at the full margin
      Sample s;
      slew.at(t, &s.position_world_m, &s.yaw_rad);
      s.worst = worst(s.position_world_m, s.yaw_rad);
      if (const auto& f = slew.rates.face_point_world_m) {
        // Facing the pattern, the heading lags the facing one while the set-point moves: the
        // facing heading and +-kFaceLagRad about it.
        const double facing =
            std::atan2(f->y() - s.position_world_m.y(), f->x() - s.position_world_m.x());
        s.yaw_rad = facing;
        s.worst = worst(s.position_world_m, facing);
        for (double lag : {kFaceLagRad, -kFaceLagRad}) {
          const Worst w = worst(s.position_world_m, facing + lag);
          if (w.margin_px < s.worst.margin_px) {
            s.worst = w;
            s.yaw_rad = facing + lag;
          }
        }
      }
      if (s.worst.margin_px < thr) {
        *fail = s;
        return true;
      }
      if (t <= slew.t_pos && tiltFails(s.position_world_m, s.yaw_rad)) return true;
    }
  }
  return false;
}

bool VisibilityEnvelope::moveOk(const Eigen::Vector3d& from, double from_yaw,
                                const Eigen::Vector3d& to, double to_yaw,
                                const SlewRates& rates) const {
  const Slew slew(from, from_yaw, to, to_yaw, rates, config_.path_step_m);
  Sample ignored;
  return slew.total < kMaxPathSamples && marginPx(to, to_yaw) >= config_.margin_px &&
         !pathFails(slew, &ignored);
}

std::optional<std::string> VisibilityEnvelope::checkMove(const Eigen::Vector3d& from,
                                                         double from_yaw, const Eigen::Vector3d& to,
                                                         double to_yaw,
                                                         const SlewRates& rates) const {
  if (invalid_) return *invalid_;
  if (!from.allFinite() || !std::isfinite(from_yaw))
    return std::string("the current set-point is not finite");
  if (!to.allFinite() || !std::isfinite(to_yaw))
    return std::string("the target set-point is not finite");
  for (double rate :
       {rates.speed_xy_m_s, rates.climb_rate_m_s, rates.descent_rate_m_s, rates.yaw_rate_rad_s})
    if (!(std::isfinite(rate) && rate > 0)) return std::string("slew rates must be finite and > 0");
  const Slew slew(from, from_yaw, to, to_yaw, rates, config_.path_step_m);
  if (slew.total >= kMaxPathSamples)
    return format("the move is too long to check (%.1f m); fly it in shorter moves",
                  (to - from).norm());

  Sample s;
  const bool path_fails = pathFails(slew, &s);
  const Worst w_to = target(to, to_yaw);
  if (!path_fails && w_to.margin_px >= config_.margin_px) return std::nullopt;
  if (w_to.margin_px < config_.margin_px)
    return std::string(lead(w_to.margin_px)) + " at the target " + describe(to, to_yaw, w_to) +
           "; " + suggestPose(to, to_yaw);
  const bool at_start = s.position_world_m == from && s.yaw_rad == from_yaw;
  std::string fail = std::string(lead(s.worst.margin_px)) + (at_start ? " at the start " : " at ") +
                     describe(s.position_world_m, s.yaw_rad, s.worst);
  // The target is in view but the way there is not. Try routes through waypoints: one that
  // separates what the slew changes together, or 2 to kMaxLegs legs along the straight 4-D line
  // (short legs keep xy, z and yaw arriving together).
  const std::array<std::pair<Eigen::Vector3d, double>, 4> separated = {{
      {to, from_yaw},                                           // translate, then turn
      {from, to_yaw},                                           // turn, then translate
      {Eigen::Vector3d(from.x(), from.y(), to.z()), from_yaw},  // height first
      {Eigen::Vector3d(to.x(), to.y(), from.z()), to_yaw},      // height last
  }};
  for (const auto& [wp, wp_yaw] : separated) {
    if ((wp == from && wp_yaw == from_yaw) || (wp == to && wrapAngle(wp_yaw - to_yaw) == 0))
      continue;
    if (moveOk(from, from_yaw, wp, wp_yaw, rates) && moveOk(wp, wp_yaw, to, to_yaw, rates))
      return fail + format(
                        "; the target is in view: fly it as two moves, first to (%.2f, %.2f, "
                        "%.2f) yaw %.0f deg",
                        wp.x(), wp.y(), wp.z(), yawDeg360(wp_yaw));
  }
  const double dyaw = wrapAngle(to_yaw - from_yaw);
  for (int legs = 2; legs <= kMaxLegs; ++legs) {
    bool ok = true;
    Eigen::Vector3d a = from;
    double a_yaw = from_yaw;
    for (int i = 1; i <= legs && ok; ++i) {
      const Eigen::Vector3d b = i == legs ? to : Eigen::Vector3d(from + (to - from) * i / legs);
      const double b_yaw = i == legs ? to_yaw : from_yaw + dyaw * i / legs;
      ok = moveOk(a, a_yaw, b, b_yaw, rates);
      a = b;
      a_yaw = b_yaw;
    }
    if (!ok) continue;
    const Eigen::Vector3d wp = from + (to - from) / legs;
    return fail + format(
                      "; the target is in view: fly it as %d equal moves along the straight "
                      "line, first to (%.2f, %.2f, %.2f) yaw %.0f deg",
                      legs, wp.x(), wp.y(), wp.z(), yawDeg360(from_yaw + dyaw / legs));
  }
  return fail + format("; the target is in view, but no route of up to %d moves found", kMaxLegs);
}

bool VisibilityEnvelope::landingFails(double x, double y, double yaw, double z_from, double z_floor,
                                      double thr, Sample* fail, double* last_good_z) const {
  const double span = std::abs(z_from - z_floor);
  const long n = std::max(1L, static_cast<long>(std::ceil(span / config_.path_step_m)));
  // Resting on the floor the vehicle is level: the floor sample is checked at level attitude.
  // A search (no fail wanted) tries it first: most landings that fail, fail there.
  if (!fail && worst(Eigen::Vector3d(x, y, z_floor), yaw, true).margin_px < thr) return true;
  double good = z_from;
  for (long i = 0; i <= n; ++i) {
    const double z = i == n ? z_floor : z_from + (z_floor - z_from) * static_cast<double>(i) / n;
    const Eigen::Vector3d p(x, y, z);
    const Worst w = worst(p, yaw, i == n);
    if (w.margin_px < thr) {
      if (fail) *fail = Sample{p, yaw, w};
      if (last_good_z) *last_good_z = good;
      return true;
    }
    good = z;
  }
  return false;
}

std::optional<std::string> VisibilityEnvelope::checkLanding(double x, double y, double yaw,
                                                            double z_from, double z_floor) const {
  if (invalid_) return *invalid_;
  if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(yaw) && std::isfinite(z_from) &&
        std::isfinite(z_floor)))
    return std::string("the landing point is not finite");
  const double span = std::abs(z_from - z_floor);
  if (span / config_.path_step_m >= static_cast<double>(kMaxPathSamples))
    return format("the landing is too long to check (%.1f m)", span);
  const double thr = threshold(marginPx(Eigen::Vector3d(x, y, z_from), yaw));
  Sample s;
  double last_good_z = z_from;
  if (!landingFails(x, y, yaw, z_from, z_floor, thr, &s, &last_good_z)) return std::nullopt;

  std::string r = lead(s.worst.margin_px);
  if (s.position_world_m.z() == z_from)
    r += " at the start " + describe(s.position_world_m, yaw, s.worst);
  else
    r += format(" %s z %.2f m at x %.2f, y %.2f, at ", z_floor < z_from ? "below" : "above",
                last_good_z, x, y) +
         describe(s.position_world_m, yaw, s.worst);
  // The nearest spot along the horizontal line through the pattern origin where the whole
  // landing is in view at the full margin.
  const Eigen::Vector2d centre = board_origin_world_m_.head<2>();
  const Eigen::Vector2d off = Eigen::Vector2d(x, y) - centre;
  const double dist = off.norm();
  if (dist > 1e-6) {
    const Eigen::Vector2d u = off / dist;
    for (int k = 1; k * kSearchStepM <= 10.0; ++k) {
      bool any_inside = false;
      for (int dir : {1, -1}) {
        const double dd = dist + dir * k * kSearchStepM;
        if (dd <= 0) continue;
        const Eigen::Vector2d xy = centre + dd * u;
        if (xy.x() < box_.min().x() || xy.x() > box_.max().x() || xy.y() < box_.min().y() ||
            xy.y() > box_.max().y())
          continue;
        any_inside = true;
        if (landingFails(xy.x(), xy.y(), yaw, z_from, z_floor, config_.margin_px, nullptr, nullptr))
          continue;
        return r + format("; land from (%.2f, %.2f), %.2f m %s the pattern", xy.x(), xy.y(),
                          k * kSearchStepM, dir > 0 ? "further from" : "closer to");
      }
      if (!any_inside) break;
    }
  }
  return r + "; no landing spot in view found along the line to the pattern";
}

std::optional<std::string> VisibilityEnvelope::checkClimb(double x, double y, double yaw,
                                                          double z_floor, double z_to) const {
  if (invalid_) return *invalid_;
  if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(yaw) && std::isfinite(z_floor) &&
        std::isfinite(z_to)))
    return std::string("the take-off is not finite");
  const double span = std::abs(z_to - z_floor);
  if (span / config_.path_step_m >= static_cast<double>(kMaxPathSamples))
    return format("the climb is too long to check (%.1f m)", span);
  // The same vertical segment as a landing's, every ball inside the image on the way.
  Sample s;
  if (landingFails(x, y, yaw, z_to, z_floor, 0.0, &s, nullptr))
    return std::string(lead(s.worst.margin_px)) +
           format(" on the climb at z %.2f m, at ", s.position_world_m.z()) +
           describe(s.position_world_m, yaw, s.worst);
  // The top at the full margin, not with the position tolerance of a set-point: the vehicle
  // climbs from where it rests, and the next set-point is checked with it.
  const Eigen::Vector3d top(x, y, z_to);
  const Worst w = worst(top, yaw);
  if (w.margin_px < config_.margin_px)
    return std::string(lead(w.margin_px)) + " at the take-off height " + describe(top, yaw, w) +
           "; " + suggestPose(top, yaw);
  return std::nullopt;
}

bool VisibilityEnvelope::viewGrid(const GridAxis& a, const GridAxis& b, int axis_b, double fixed,
                                  double yaw, std::vector<float>* out,
                                  const std::optional<Eigen::Vector2d>& face) const {
  out->clear();
  if (a.count < 1 || b.count < 1 ||
      static_cast<long>(a.count) * static_cast<long>(b.count) > 1000000L)
    return false;
  out->resize(static_cast<std::size_t>(a.count) * static_cast<std::size_t>(b.count));
  for (int j = 0; j < b.count; ++j)
    for (int i = 0; i < a.count; ++i) {
      Eigen::Vector3d p(a.at(i), fixed, fixed);
      p[axis_b] = b.at(j);
      const double heading = face ? std::atan2(face->y() - p.y(), face->x() - p.x()) : yaw;
      (*out)[static_cast<std::size_t>(j) * static_cast<std::size_t>(a.count) +
             static_cast<std::size_t>(i)] = static_cast<float>(marginPx(p, heading));
    }
  return true;
}

bool VisibilityEnvelope::topView(const GridAxis& x, const GridAxis& y, double z, double yaw_rad,
                                 std::vector<float>* out,
                                 const std::optional<Eigen::Vector2d>& face_point_world_m) const {
  return viewGrid(x, y, 1, z, yaw_rad, out, face_point_world_m);
}

bool VisibilityEnvelope::sideView(const GridAxis& x, const GridAxis& z, double y, double yaw_rad,
                                  std::vector<float>* out,
                                  const std::optional<Eigen::Vector2d>& face_point_world_m) const {
  return viewGrid(x, z, 2, y, yaw_rad, out, face_point_world_m);
}

}  // namespace pingpose

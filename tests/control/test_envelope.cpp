#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <regex>
#include <string>
#include <vector>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/pattern.hpp"
#include "pingpose/common/transforms.hpp"
#include "pingpose/control/envelope.hpp"
#include "pingpose/control/flight_manager.hpp"

namespace pingpose {
namespace {

const Eigen::Vector3d kHover(1.6, 0.0, 0.8);
constexpr double kFloorZ = 0.05;  // the default vehicle's resting height

VisibilityEnvelope defaultEnvelope(const EnvelopeConfig& config = {}) {
  return VisibilityEnvelope(CameraModel::defaultVga(), CameraMount{}, Pattern{}, PatternPlacement{},
                            config);
}

// The default margins without the move tilt, the range limit and the position tolerance: the
// geometry and the sampling of the path alone.
EnvelopeConfig geometricMoves() {
  EnvelopeConfig c;
  c.move_tilt_rad = 0;
  c.max_distance_m = 1e3;
  c.position_tolerance_m = 0;
  c.vertical_tolerance_m = 0;
  return c;
}

// Also level attitude only, so that the independent check below is comparable.
EnvelopeConfig levelConfig() {
  EnvelopeConfig c = geometricMoves();
  c.tilt_margin_rad = 0;
  return c;
}

// An independent check of the default rig from docs/frames.md, written out by hand: the balls
// in W, the vertically mounted camera tilted 10 deg up, a plain pinhole, each ball's disc as
// its centre +- f r / sqrt(Z^2 - r^2). Returns the worst margin to the image edge, px, with
// the body at roll, pitch, yaw (R = Rz Ry Rx).
double pinholeMarginPx(const Eigen::Vector3d& p, double yaw, double roll = 0, double pitch = 0) {
  const double f = 320.0 / std::tan(degToRad(24.0));
  const double cx = 319.5, cy = 239.5, r = 0.02;
  const Eigen::Vector3d balls[4] = {{0, -0.20, 1.0}, {0, 0, 0.85}, {0, 0.20, 1.0}, {0, 0.30, 0.85}};
  const double t = degToRad(10.0);
  // Camera axes in the body frame (FLU): z forward tilted up, x up tilted back, y right.
  const Eigen::Vector3d zc(std::cos(t), 0, std::sin(t)), xc(-std::sin(t), 0, std::cos(t)),
      yc(0, -1, 0);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Vector3d centre = p + R * Eigen::Vector3d(0.06, 0, 0);
  double worst = 1e9;
  for (const Eigen::Vector3d& b : balls) {
    const Eigen::Vector3d d = b - centre;
    const double X = d.dot(R * xc), Y = d.dot(R * yc), Z = d.dot(R * zc);
    if (Z <= r) return -1000;
    const double u = f * X / Z + cx, v = f * Y / Z + cy, rad = f * r / std::sqrt(Z * Z - r * r);
    worst = std::min({worst, u - rad + 0.5, 639.5 - (u + rad), v - rad + 0.5, 479.5 - (v + rad)});
  }
  return worst;
}

bool hasNumber(const std::string& s) {
  return std::regex_search(s, std::regex("[0-9]+\\.[0-9]+"));
}

TEST(EnvelopeConfig, DefaultsValidateAndErrorsNameTheKey) {
  EXPECT_FALSE(EnvelopeConfig{}.validate());
  EnvelopeConfig c;
  c.margin_px = -1;
  ASSERT_TRUE(c.validate());
  EXPECT_EQ(*c.validate(), "margin_px: must be >= 0");
  c = {};
  c.tilt_margin_rad = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(c.validate());
  EXPECT_NE(c.validate()->find("tilt_margin_rad"), std::string::npos);
  c = {};
  c.path_step_m = 0;
  ASSERT_TRUE(c.validate());
  EXPECT_NE(c.validate()->find("path_step_m"), std::string::npos);
}

TEST(EnvelopeConfig, SlewRatesDefaultToTheFlightManagersRates) {
  const FlightManagerConfig fm;
  const SlewRates r;
  EXPECT_EQ(r.speed_xy_m_s, fm.setpoint_speed_xy_m_s);
  EXPECT_EQ(r.climb_rate_m_s, fm.takeoff_rate_m_s);
  EXPECT_EQ(r.descent_rate_m_s, fm.landing_rate_m_s);
  EXPECT_EQ(r.yaw_rate_rad_s, fm.setpoint_yaw_rate_rad_s);
}

TEST(Envelope, MarginAgreesWithAnIndependentPinholeProjection) {
  const VisibilityEnvelope env = defaultEnvelope(levelConfig());
  int compared = 0;
  for (double x = 0.6; x <= 4.0; x += 0.2)
    for (double y = -1.0; y <= 1.0; y += 0.25)
      for (double z = 0.1; z <= 2.0; z += 0.3)
        for (double dyaw : {-20.0, -8.0, 0.0, 5.0, 15.0}) {
          const Eigen::Vector3d p(x, y, z);
          const double yaw = kPi + degToRad(dyaw);
          const double mine = env.marginPx(p, yaw), ref = pinholeMarginPx(p, yaw);
          if (ref < -100) continue;  // far outside: both just say "out of view"
          // The exact silhouette is wider than centre +- f r / Z off the axis (by up to 1/cos^2
          // of the angle off the axis, 1.25 at the image corner: ~3 px at these distances).
          ASSERT_NEAR(mine, ref, 3.5) << p.transpose() << " yaw " << dyaw;
          EXPECT_LE(mine, ref + 0.05) << p.transpose() << " yaw " << dyaw;
          ++compared;
        }
  EXPECT_GT(compared, 2000);
}

// The margin from CameraModel::project of 72 points on each ball's silhouette circle (the
// tangent cone from the optical centre), at level attitude.
double silhouetteMarginPx(const CameraModel& cam, const Eigen::Vector3d& p, double yaw) {
  const Eigen::Isometry3d T_world_camera =
      makeT_world_body(p, 0, 0, yaw) * CameraMount{}.T_body_camera();
  const Pattern pattern;
  double worst = 1e9;
  for (const Eigen::Vector3d& m : pattern.markers_m) {
    const Eigen::Vector3d c = T_world_camera.inverse() * (PatternPlacement{}.T_world_pattern() * m);
    const double r = 0.5 * pattern.ball_diameter_m, d = c.norm();
    const Eigen::Vector3d n = c / d;
    const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
    const Eigen::Vector3d centre = c * (1 - r * r / (d * d));
    const double rho = r * std::sqrt(d * d - r * r) / d;
    for (int k = 0; k < 72; ++k) {
      const double a = 2 * kPi * k / 72;
      Eigen::Vector2d uv;
      if (!cam.project(centre + rho * (std::cos(a) * e1 + std::sin(a) * e2), &uv)) return -1000;
      worst = std::min({worst, uv.x() + 0.5, cam.width_px - 0.5 - uv.x(), uv.y() + 0.5,
                        cam.height_px - 0.5 - uv.y()});
    }
  }
  return worst;
}

TEST(Envelope, DiscsFollowTheCamerasLensDistortion) {
  CameraModel cam = CameraModel::defaultVga();
  cam.distortion[0] = -0.25;  // k1: barrel
  cam.distortion[1] = 0.05;
  cam.num_distortion = 5;
  const VisibilityEnvelope env(cam, CameraMount{}, Pattern{}, PatternPlacement{}, levelConfig());
  const VisibilityEnvelope pinhole = defaultEnvelope(levelConfig());
  int compared = 0, wider = 0;
  for (double x = 0.8; x <= 3.2; x += 0.4)
    for (double y = -0.8; y <= 0.8; y += 0.4)
      for (double z = 0.2; z <= 1.8; z += 0.4) {
        const Eigen::Vector3d p(x, y, z);
        const double ref = silhouetteMarginPx(cam, p, kPi);
        if (ref < -100) continue;
        EXPECT_NEAR(env.marginPx(p, kPi), ref, 0.5) << p.transpose();
        // The undistorted model agrees with project() too.
        EXPECT_NEAR(pinhole.marginPx(p, kPi), silhouetteMarginPx(CameraModel::defaultVga(), p, kPi),
                    0.5)
            << p.transpose();
        wider += env.marginPx(p, kPi) > pinhole.marginPx(p, kPi);
        ++compared;
      }
  EXPECT_GT(compared, 100);
  EXPECT_GT(wider, compared * 9 / 10);  // barrel distortion pulls the image edge inwards
}

TEST(Envelope, TiltMarginChecksTheFourRollPitchCorners) {
  EnvelopeConfig c = geometricMoves();
  c.tilt_margin_rad = 0.05;
  const VisibilityEnvelope env = defaultEnvelope(c);
  int tilt_decides = 0;
  for (double x : {1.2, 1.6, 2.5})
    for (double z : {0.1, 0.3, 0.8, 1.4})
      for (double y : {-0.4, 0.0, 0.3}) {
        const Eigen::Vector3d p(x, y, z);
        double ref = pinholeMarginPx(p, kPi);
        for (double sr : {-1.0, 1.0})
          for (double sp : {-1.0, 1.0})
            ref = std::min(ref, pinholeMarginPx(p, kPi, sr * 0.05, sp * 0.05));
        if (ref < -100) continue;
        EXPECT_NEAR(env.marginPx(p, kPi), ref, 3.5) << p.transpose();
        tilt_decides += ref < pinholeMarginPx(p, kPi) - 10;
      }
  EXPECT_GT(tilt_decides, 10);
}

TEST(Envelope, KnownPointsOfTheDefaultRig) {
  const VisibilityEnvelope geo = defaultEnvelope(geometricMoves());
  const VisibilityEnvelope env = defaultEnvelope();
  // Hover: by hand, ball S (0.3 m to the side at 1.54 m) is 718.7 * 0.3 / 1.54 = 140 px from
  // the centre row, its disc 9.3 px: 240 - 140 - 9 = 90 px inside (pinhole: 89).
  EXPECT_NEAR(pinholeMarginPx(kHover, kPi), 89.0, 1.0);
  EXPECT_TRUE(env.visible(kHover, kPi));
  EXPECT_GT(geo.marginPx(kHover, kPi), 80.0);
  // With the vehicle up to 10 cm off the hover point along x, y or z (the position
  // tolerance) less is left.
  EXPECT_GT(env.marginPx(kHover, kPi), 30.0);
  EXPECT_LT(env.marginPx(kHover, kPi), geo.marginPx(kHover, kPi) - 5.0);
  // Facing away from the pattern, behind the board, or right under it: out of view.
  EXPECT_EQ(env.marginPx(kHover, 0.0), VisibilityEnvelope::kFloorMarginPx);
  EXPECT_EQ(env.marginPx(Eigen::Vector3d(-1.0, 0, 1.0), 0.0), VisibilityEnvelope::kFloorMarginPx);
  EXPECT_FALSE(env.visible(Eigen::Vector3d(0.3, 0, 0.2), kPi));
  // Turned 25 deg: the pattern is outside the 37 deg wide (horizontal) view.
  EXPECT_LT(pinholeMarginPx(kHover, kPi + degToRad(25.0)), 0.0);
  EXPECT_LT(env.marginPx(kHover, kPi + degToRad(25.0)), 0.0);
  // Far out and centred: in the image, but beyond the estimator's range (2.5 m by default).
  EXPECT_TRUE(geo.visible(Eigen::Vector3d(3.5, 0.05, 1.0), kPi));
  EXPECT_FALSE(env.visible(Eigen::Vector3d(3.5, 0.05, 1.0), kPi));
  EXPECT_TRUE(env.visible(Eigen::Vector3d(2.2, 0.05, 0.9), kPi));
  const auto far = env.checkMove(kHover, kPi, Eigen::Vector3d(3.5, 0.05, 1.0), kPi);
  ASSERT_TRUE(far);
  EXPECT_NE(far->find("beyond the estimator's range of 2.5 m"), std::string::npos) << *far;
  // The heading towards the centre of the balls (y 0.05).
  EXPECT_NEAR(env.yawTowardsPattern(kHover), std::atan2(0.05, -1.6), 1e-12);
}

TEST(Envelope, TheIssuesTrialSetpointsAreRefused) {
  const VisibilityEnvelope env = defaultEnvelope();
  // (1.4, 0.2, 1.0) yaw 180 deg: ball L too near the image side.
  const Eigen::Vector3d off(1.4, 0.2, 1.0);
  EXPECT_FALSE(env.visible(off, kPi));
  const auto r1 = env.checkMove(kHover, kPi, off, kPi);
  ASSERT_TRUE(r1);
  std::printf("(1.4, 0.2, 1.0): %s\n", r1->c_str());
  EXPECT_TRUE(hasNumber(*r1)) << *r1;
  EXPECT_NE(r1->find("ball L"), std::string::npos) << *r1;
  EXPECT_NE(r1->find("(1.40, 0.20, 1.00) yaw 180 deg"), std::string::npos) << *r1;

  // Yaw 160 deg at the hover point.
  const auto r2 = env.checkMove(kHover, kPi, kHover, degToRad(160.0));
  ASSERT_TRUE(r2);
  std::printf("yaw 160: %s\n", r2->c_str());
  EXPECT_TRUE(hasNumber(*r2)) << *r2;
  EXPECT_NE(r2->find("yaw"), std::string::npos) << *r2;

  // A landing at x = 1.3.
  const auto r3 = env.checkLanding(1.3, 0.0, kPi, 0.8, kFloorZ);
  ASSERT_TRUE(r3);
  std::printf("landing at x 1.3: %s\n", r3->c_str());
  EXPECT_TRUE(hasNumber(*r3)) << *r3;
  EXPECT_NE(r3->find("below z 0."), std::string::npos) << *r3;
  EXPECT_NE(r3->find("land from"), std::string::npos) << *r3;
}

// The number after `key` in s, NaN if none.
double numberAfter(const std::string& s, const std::string& key) {
  const std::size_t at = s.find(key);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(s.c_str() + at + key.size(), nullptr);
}

TEST(Envelope, SuggestionsAreThemselvesAccepted) {
  const VisibilityEnvelope env = defaultEnvelope();
  // The yaw range suggested for yaw 160 deg at the hover point contains accepted headings.
  const auto r = env.checkMove(kHover, kPi, kHover, degToRad(160.0));
  ASSERT_TRUE(r);
  const double lo = numberAfter(*r, "for yaw "), hi = numberAfter(*r, " to ");
  ASSERT_TRUE(std::isfinite(lo) && std::isfinite(hi)) << *r;
  EXPECT_LT(lo, hi);
  EXPECT_FALSE(env.checkMove(kHover, kPi, kHover, degToRad(lo))) << lo;
  EXPECT_FALSE(env.checkMove(kHover, kPi, kHover, degToRad(hi))) << hi;
  EXPECT_TRUE(env.checkMove(kHover, kPi, kHover, degToRad(lo - 1.5)));

  // The landing spot suggested for x = 1.3 is accepted, and 2 cm nearer the pattern is not.
  const auto l = env.checkLanding(1.3, 0.0, kPi, 0.8, kFloorZ);
  ASSERT_TRUE(l);
  const double x = numberAfter(*l, "land from (");
  ASSERT_TRUE(std::isfinite(x)) << *l;
  EXPECT_GT(x, 1.3);
  EXPECT_FALSE(env.checkLanding(x, 0.0, kPi, 0.8, kFloorZ)) << x;
  EXPECT_TRUE(env.checkLanding(x - 0.02, 0.0, kPi, 0.8, kFloorZ)) << x;
}

TEST(Envelope, TakeOffsNearTheHoverPointClimbInView) {
  const VisibilityEnvelope env = defaultEnvelope();
  // The paper-hover scenario starts within a few cm of x 1.6; the climb passes z 0.1 with the
  // top balls 13 px from the edge at x 1.56: in view, if not as a hover point.
  for (double x : {1.54, 1.56, 1.6, 1.65})
    EXPECT_FALSE(env.checkClimb(x, 0.0, kPi, kFloorZ, 0.8)) << x;
  // Under the pattern the balls leave the view on the way up.
  const auto r = env.checkClimb(0.6, 0.0, kPi, kFloorZ, 0.8);
  ASSERT_TRUE(r);
  EXPECT_NE(r->find("on the climb at z"), std::string::npos) << *r;
}

TEST(Envelope, DefaultHoverAndItsLandingAreAccepted) {
  const VisibilityEnvelope env = defaultEnvelope();
  EXPECT_FALSE(env.checkMove(kHover, kPi, kHover, kPi));
  // Take-off position to hover, as the flight manager climbs, and back down.
  EXPECT_FALSE(env.checkLanding(kHover.x(), kHover.y(), kPi, kHover.z(), kFloorZ));
  // Small moves around the hover point.
  EXPECT_FALSE(env.checkMove(kHover, kPi, Eigen::Vector3d(1.8, 0.1, 0.9), kPi));
  EXPECT_FALSE(env.checkMove(kHover, kPi, Eigen::Vector3d(2.2, 0.0, 0.9), kPi + 0.05));
  EXPECT_FALSE(env.checkMove(Eigen::Vector3d(2.2, 0.0, 0.9), kPi + 0.05, kHover, kPi));
  // Up to (2.3, 0, 1.2) the balls are in view level, but not pitched into the move there (the
  // closed loop lost the pattern on such moves).
  EnvelopeConfig no_tilt;
  no_tilt.move_tilt_rad = 0;
  EXPECT_FALSE(
      defaultEnvelope(no_tilt).checkMove(kHover, kPi, Eigen::Vector3d(2.3, 0.0, 1.2), kPi + 0.05));
  const auto tilted = env.checkMove(kHover, kPi, Eigen::Vector3d(2.3, 0.0, 1.2), kPi + 0.05);
  ASSERT_TRUE(tilted);
  EXPECT_NE(tilted->find("into the move"), std::string::npos) << *tilted;
  // Yaw given as -pi is the same heading.
  EXPECT_FALSE(env.checkMove(kHover, -kPi, kHover, kPi));
}

// The flight manager's slew written out tick by tick (FlightManager::slewSetpoint at 60 Hz).
std::vector<std::pair<Eigen::Vector3d, double>> slewTicks(Eigen::Vector3d sp, double yaw,
                                                          const Eigen::Vector3d& target,
                                                          double target_yaw) {
  const double dt = 1.0 / 60, v = 0.5, up = 0.4, down = 0.3, w = 0.8;
  std::vector<std::pair<Eigen::Vector3d, double>> out;
  for (int k = 0; k < 6000; ++k) {
    // Along the straight line; the fraction of the rest that neither xy nor z exceeds.
    const Eigen::Vector3d rest = target - sp;
    const double z_rate = rest.z() > 0 ? up : down;
    sp += rest * std::min({1.0, v * dt / rest.head<2>().norm(), z_rate * dt / std::abs(rest.z())});
    yaw = wrapAngle(yaw + std::clamp(wrapAngle(target_yaw - yaw), -w * dt, w * dt));
    out.emplace_back(sp, yaw);
  }
  return out;
}

TEST(Envelope, MoveWithVisibleEndsButAnInvisibleWayIsRefused) {
  const VisibilityEnvelope env = defaultEnvelope();
  // Across in front of the pattern, facing it at both ends: the yaw (34 deg at 0.8 rad/s)
  // arrives long before the 1 m sideways move (2 s), so half-way the camera looks 20 deg off.
  const Eigen::Vector3d a(1.6, -0.5, 0.8), b(1.6, 0.5, 0.8);
  const double ya = std::atan2(0.0 - a.y(), 0.0 - a.x()), yb = std::atan2(0.0 - b.y(), -b.x());
  ASSERT_TRUE(env.visible(a, ya));
  ASSERT_TRUE(env.visible(b, yb));
  // Independently: the tick-by-tick slew passes a set-point where a ball is outside the image.
  double worst = 1e9;
  for (const auto& [p, yaw] : slewTicks(a, ya, b, yb))
    worst = std::min(worst, pinholeMarginPx(p, yaw));
  EXPECT_LT(worst, -50.0);
  const auto r = env.checkMove(a, ya, b, yb);
  ASSERT_TRUE(r);
  std::printf("across: %s\n", r->c_str());
  EXPECT_NE(r->find("at (1.60, -0."), std::string::npos) << *r;
  EXPECT_TRUE(hasNumber(*r)) << *r;
  // The suggested route (legs along the straight line) is accepted leg by leg.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(*r, m, std::regex("fly it as ([0-9]+) equal moves"))) << *r;
  const int legs = std::stoi(m[1]);
  ASSERT_GE(legs, 2);
  const double dyaw = wrapAngle(yb - ya);
  for (int i = 0; i < legs; ++i) {
    const Eigen::Vector3d p0 = a + (b - a) * i / legs, p1 = a + (b - a) * (i + 1) / legs;
    EXPECT_FALSE(env.checkMove(p0, ya + dyaw * i / legs, p1, ya + dyaw * (i + 1) / legs)) << i;
  }
  // The same ends with a straight 4-D path would pass: turning slower makes it visible.
  SlewRates slow;
  slow.yaw_rate_rad_s = std::abs(wrapAngle(yb - ya)) / 2.0;  // arrives with xy
  EXPECT_FALSE(env.checkMove(a, ya, b, yb, slow));
}

TEST(Envelope, TurningFirstLosesThePatternSoTwoMovesAreSuggested) {
  const VisibilityEnvelope env = defaultEnvelope(geometricMoves());
  // Low and close, out to 2.5 m with a 10 deg turn: the turn arrives while still close.
  const Eigen::Vector3d a(1.5, 0.0, 0.4), b(2.5, 0.0, 0.4);
  const double yb = kPi - degToRad(10.0);
  ASSERT_TRUE(env.visible(a, kPi));
  ASSERT_TRUE(env.visible(b, yb));
  const auto r = env.checkMove(a, kPi, b, yb);
  ASSERT_TRUE(r);
  std::printf("turn first: %s\n", r->c_str());
  EXPECT_NE(r->find("two moves, first to (2.50, 0.00, 0.40) yaw 180 deg"), std::string::npos) << *r;
  EXPECT_FALSE(env.checkMove(a, kPi, b, kPi));
  EXPECT_FALSE(env.checkMove(b, kPi, b, yb));
}

TEST(Envelope, PathSamplingAgreesWithTheFlightManagersTickBySlew) {
  // For many moves around the default rig: an accepted move keeps every 60 Hz set-point of
  // the slew within a few px of the margin (the path is sampled every 5 cm and 1 deg), and a
  // move refused on the way has a tick below the margin.
  const VisibilityEnvelope env = defaultEnvelope(geometricMoves());
  const double need = env.config().margin_px;
  int accepted = 0, refused_on_way = 0;
  double worst_accepted = 1e9;
  for (double x0 : {1.2, 1.6, 2.4})
    for (double z0 : {0.4, 0.8, 1.2})
      for (double x1 : {1.0, 1.6, 3.0})
        for (double y1 : {-0.6, 0.0, 0.4})
          for (double z1 : {0.3, 0.9, 1.5})
            for (double dyaw : {-15.0, 0.0, 12.0}) {
              const Eigen::Vector3d a(x0, 0.05, z0), b(x1, y1, z1);
              const double ya = env.yawTowardsPattern(a), yb = kPi + degToRad(dyaw);
              if (!env.visible(a, ya) || !env.visible(b, yb)) continue;
              double lowest = 1e9;
              for (const auto& [p, yaw] : slewTicks(a, ya, b, yb))
                lowest = std::min(lowest, env.marginPx(p, yaw));
              if (!env.checkMove(a, ya, b, yb)) {
                ++accepted;
                worst_accepted = std::min(worst_accepted, lowest);
              } else {
                ++refused_on_way;
                EXPECT_LT(lowest, need) << a.transpose() << " -> " << b.transpose() << " " << dyaw;
              }
            }
  std::printf("moves: %d accepted (lowest tick margin %.1f px), %d refused on the way\n", accepted,
              worst_accepted, refused_on_way);
  EXPECT_GT(accepted, 40);
  EXPECT_GT(refused_on_way, 10);
  EXPECT_GT(worst_accepted, need - 3.0);
}

TEST(Envelope, AMoveOutOfAMarginalSpotIsAllowedWhileItGetsNoWorse) {
  const VisibilityEnvelope env = defaultEnvelope(geometricMoves());
  const Eigen::Vector3d marginal(1.4, 0.2, 1.0);  // margin between 0 and 15 px
  const double m = env.marginPx(marginal, kPi);
  ASSERT_GT(m, 0.0);
  ASSERT_LT(m, env.config().margin_px);
  EXPECT_FALSE(env.checkMove(marginal, kPi, kHover, kPi));
  // Further the wrong way is refused.
  EXPECT_TRUE(env.checkMove(marginal, kPi, Eigen::Vector3d(1.4, 0.3, 1.0), kPi));
}

TEST(Envelope, MarginsShrinkMonotonicallyTowardsTheEdgeOfTheView) {
  const VisibilityEnvelope env = defaultEnvelope();
  // Turning away from the pattern.
  double last = env.marginPx(kHover, kPi);
  for (double d = 1.0; d <= 30.0; d += 1.0) {
    const double m = env.marginPx(kHover, kPi + degToRad(d));
    EXPECT_LT(m, last) << d;
    last = m;
  }
  // Sliding sideways (beyond the balls' centre, y 0.05).
  last = env.marginPx(Eigen::Vector3d(1.6, 0.1, 0.8), kPi);
  for (double y = 0.2; y <= 1.0; y += 0.1) {
    const double m = env.marginPx(Eigen::Vector3d(1.6, y, 0.8), kPi);
    EXPECT_LT(m, last) << y;
    last = m;
  }
  // Descending at x = 1.3 below 0.3 m: the pattern rises out of the view.
  last = env.marginPx(Eigen::Vector3d(1.3, 0, 0.3), kPi);
  for (double z = 0.25; z >= 0.05; z -= 0.05) {
    const double m = env.marginPx(Eigen::Vector3d(1.3, 0, z), kPi);
    EXPECT_LT(m, last) << z;
    last = m;
  }
  // More tilt margin or a smaller image never widens the envelope.
  EnvelopeConfig more;
  more.tilt_margin_rad = 0.1;
  const VisibilityEnvelope tilted = defaultEnvelope(more), level = defaultEnvelope(levelConfig());
  CameraModel small = CameraModel::defaultVga();
  small.width_px = 600;
  small.cx_px = 299.5;
  const VisibilityEnvelope cropped(small, CameraMount{}, Pattern{}, PatternPlacement{}, {});
  for (double x = 0.8; x <= 4.0; x += 0.4)
    for (double z = 0.2; z <= 2.0; z += 0.3) {
      const Eigen::Vector3d p(x, 0.3, z);
      EXPECT_LE(tilted.marginPx(p, kPi), env.marginPx(p, kPi));
      EXPECT_LE(env.marginPx(p, kPi), level.marginPx(p, kPi));
      EXPECT_LE(cropped.marginPx(p, kPi), env.marginPx(p, kPi));
    }
}

TEST(Envelope, NonFiniteInputsAreRefusedNotCrashed) {
  const VisibilityEnvelope env = defaultEnvelope();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d bad(nan, 0, 0.8);
  EXPECT_EQ(env.marginPx(bad, kPi), VisibilityEnvelope::kFloorMarginPx);
  EXPECT_FALSE(env.visible(kHover, nan));
  EXPECT_TRUE(env.checkMove(kHover, kPi, bad, kPi));
  EXPECT_TRUE(env.checkMove(bad, kPi, kHover, kPi));
  EXPECT_TRUE(env.checkMove(kHover, kPi, kHover, inf));
  SlewRates rates;
  rates.yaw_rate_rad_s = nan;
  EXPECT_TRUE(env.checkMove(kHover, kPi, kHover, kPi + 0.1, rates));
  rates = {};
  rates.speed_xy_m_s = 0;
  EXPECT_TRUE(env.checkMove(kHover, kPi, Eigen::Vector3d(1.7, 0, 0.8), kPi, rates));
  EXPECT_TRUE(env.checkLanding(nan, 0, kPi, 0.8, kFloorZ));
  EXPECT_TRUE(env.checkLanding(1.6, 0, kPi, inf, kFloorZ));
  // Absurdly long moves are refused, not sampled.
  const auto r = env.checkMove(kHover, kPi, Eigen::Vector3d(1e7, 0, 0.8), kPi);
  ASSERT_TRUE(r);
  EXPECT_NE(r->find("too long"), std::string::npos) << *r;
  EXPECT_TRUE(env.checkLanding(1.6, 0, kPi, 1e9, kFloorZ));
  // An invalid configuration refuses everything with the key.
  EnvelopeConfig c;
  c.margin_px = nan;
  const VisibilityEnvelope broken = defaultEnvelope(c);
  EXPECT_FALSE(broken.visible(kHover, kPi));
  const auto b = broken.checkMove(kHover, kPi, kHover, kPi);
  ASSERT_TRUE(b);
  EXPECT_NE(b->find("flight.envelope.margin_px"), std::string::npos);
  EXPECT_TRUE(broken.checkLanding(1.6, 0, kPi, 0.8, kFloorZ));
}

TEST(Envelope, ViewGridsCanFaceAPointAtEveryCell) {
  const VisibilityEnvelope env = defaultEnvelope();
  const GridAxis xs{0.8, 2.4, 5}, ys{-1.0, 1.0, 4}, zs{0.2, 1.4, 3};
  const Eigen::Vector2d face(0.0, 0.05);
  std::vector<float> top, side;
  ASSERT_TRUE(env.topView(xs, ys, 0.8, kPi, &top, face));
  ASSERT_TRUE(env.sideView(xs, zs, 0.3, kPi, &side, face));
  auto facing = [&](const Eigen::Vector3d& p) {
    return std::atan2(face.y() - p.y(), face.x() - p.x());
  };
  for (int j = 0; j < ys.count; ++j)
    for (int i = 0; i < xs.count; ++i) {
      const Eigen::Vector3d p(xs.at(i), ys.at(j), 0.8);
      EXPECT_FLOAT_EQ(top[static_cast<std::size_t>(j * xs.count + i)],
                      static_cast<float>(env.marginPx(p, facing(p))));
    }
  for (int j = 0; j < zs.count; ++j)
    for (int i = 0; i < xs.count; ++i) {
      const Eigen::Vector3d p(xs.at(i), 0.3, zs.at(j));
      EXPECT_FLOAT_EQ(side[static_cast<std::size_t>(j * xs.count + i)],
                      static_cast<float>(env.marginPx(p, facing(p))));
    }
}

TEST(Envelope, ViewGridsHoldMarginPxRowMajor) {
  const VisibilityEnvelope env = defaultEnvelope();
  std::vector<float> top, side;
  const GridAxis xs{0.5, 4.5, 9}, ys{-2.0, 2.0, 5}, zs{0.0, 2.0, 11};
  ASSERT_TRUE(env.topView(xs, ys, 0.8, kPi, &top));
  ASSERT_TRUE(env.sideView(xs, zs, 0.0, kPi, &side));
  ASSERT_EQ(top.size(), 45u);
  ASSERT_EQ(side.size(), 99u);
  for (int j = 0; j < ys.count; ++j)
    for (int i = 0; i < xs.count; ++i)
      EXPECT_FLOAT_EQ(top[static_cast<std::size_t>(j * xs.count + i)],
                      static_cast<float>(env.marginPx({xs.at(i), ys.at(j), 0.8}, kPi)));
  for (int j = 0; j < zs.count; ++j)
    for (int i = 0; i < xs.count; ++i)
      EXPECT_FLOAT_EQ(side[static_cast<std::size_t>(j * xs.count + i)],
                      static_cast<float>(env.marginPx({xs.at(i), 0.0, zs.at(j)}, kPi)));
  EXPECT_FALSE(env.topView(GridAxis{0, 1, 0}, ys, 0.8, kPi, &top));
  EXPECT_TRUE(top.empty());
}

TEST(Envelope, CheckMoveIsCheapEnoughForACommandHandler) {
  // Without the range limit, so that 3 m moves exist; the move tilt costs two more attitudes
  // per sample of a horizontal move.
  EnvelopeConfig c;
  c.max_distance_m = 1e3;
  c.move_tilt_rad = 0;
  c.position_tolerance_m = 0;
  c.vertical_tolerance_m = 0;
  const VisibilityEnvelope env = defaultEnvelope(c);
  // 3 m moves with a turn and a climb: accepted ones (all samples), refused ones (with the
  // suggestion search).
  const Eigen::Vector3d far(4.6, 0.0, 1.2);
  using Clock = std::chrono::steady_clock;
  auto time = [&](const Eigen::Vector3d& from, double from_yaw, const Eigen::Vector3d& to,
                  double to_yaw, bool expect_ok) {
    constexpr int kRuns = 200;
    int ok = 0;
    const auto t0 = Clock::now();
    for (int k = 0; k < kRuns; ++k) ok += env.checkMove(from, from_yaw, to, to_yaw) ? 0 : 1;
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / kRuns;
    EXPECT_EQ(ok, expect_ok ? kRuns : 0);
    return us;
  };
  const double accepted_us = time(kHover, kPi, far, kPi, true);
  // Refused on the way, the worst case: every route through waypoints is tried.
  const Eigen::Vector3d a(2.2, -1.5, 1.0), b(2.2, 1.5, 1.0);
  const double refused_us = time(a, env.yawTowardsPattern(a), b, env.yawTowardsPattern(b), false);
  // Refused at the target with no single fix (the search falls back to facing the pattern).
  const double target_us = time(kHover, kPi, Eigen::Vector3d(1.6, 2.0, 1.5), kPi - 0.6, false);
  std::printf(
      "checkMove 3 m: accepted %.0f us; refused on the way (route search) %.0f us; refused at "
      "the target (suggestion search) %.0f us\n",
      accepted_us, refused_us, target_us);
  // Loose bounds (shared CI machines): a regression to per-millimetre sampling fails these.
  EXPECT_LT(accepted_us, 2000.0);
  EXPECT_LT(refused_us, 5000.0);
  EXPECT_LT(target_us, 5000.0);
}

// The figures in docs/envelope.md: the visible fraction of the flight volume.
TEST(Envelope, VisibleFlightVolumeFixedYawVersusYawTowardsThePattern) {
  struct Variant {
    const char* name;
    EnvelopeConfig config;
  };
  EnvelopeConfig geometric = levelConfig();
  geometric.margin_px = 0;
  const Variant variants[] = {{"default margins", EnvelopeConfig{}}, {"geometric", geometric}};
  for (const Variant& v : variants) {
    const VisibilityEnvelope env = defaultEnvelope(v.config);
    // Also counted within 45 deg of the board's normal (the paper's manual flights reach about
    // that; the envelope does not model how obliquely the board may be seen).
    long n = 0, fixed = 0, towards_origin = 0, towards_balls = 0, fixed_45 = 0, towards_45 = 0;
    for (int i = 0; i <= 94; ++i)
      for (int j = 0; j <= 120; ++j)
        for (int k = 0; k <= 46; ++k) {
          const Eigen::Vector3d p(0.3 + 0.05 * i, -3.0 + 0.05 * j, 0.2 + 0.05 * k);
          ++n;
          const bool f = env.visible(p, kPi);
          const bool t = env.visible(p, std::atan2(0.0 - p.y(), 0.0 - p.x()));
          const Eigen::Vector3d d = p - Eigen::Vector3d(0, 0.05, 0.925);
          const bool within_45 = d.x() >= std::cos(degToRad(45.0)) * d.norm();
          fixed += f;
          towards_origin += t;
          towards_balls += env.visible(p, env.yawTowardsPattern(p));
          fixed_45 += f && within_45;
          towards_45 += t && within_45;
        }
    const double f_fixed = static_cast<double>(fixed) / n;
    const double f_origin = static_cast<double>(towards_origin) / n;
    const double f_balls = static_cast<double>(towards_balls) / n;
    std::printf(
        "visible volume (%s, %ld points): yaw 180 deg %.1f %%, towards the pattern origin "
        "%.1f %%, towards the balls' centre %.1f %%; within 45 deg of the board normal: "
        "%.1f %% and %.1f %%\n",
        v.name, n, 100 * f_fixed, 100 * f_origin, 100 * f_balls,
        100.0 * static_cast<double>(fixed_45) / n, 100.0 * static_cast<double>(towards_45) / n);
    EXPECT_GT(f_fixed, 0.003);
    EXPECT_LT(f_fixed, 0.9);
    EXPECT_GT(f_origin, 4 * f_fixed);
  }
}

}  // namespace
}  // namespace pingpose

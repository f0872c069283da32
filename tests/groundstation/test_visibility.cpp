// The visibility envelope the ground station draws, from the agent's get_config YAML: the
// default configuration gives the margins of an envelope built from the defaults; every key
// that the agent's envelope depends on reaches the GS's; errors name the key; the grids of
// the views and the target check.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "pingpose/common/pattern.hpp"
#include "pingpose/gs/reprojection.hpp"
#include "pingpose/gs/visibility.hpp"

namespace pingpose::gs {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string readFile(const std::string& path) {
  std::ifstream f(path);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The resolved: section as the agent's dumpAgentConfig writes it.
std::string resolvedYaml(const CameraModel& m, const Pattern& p) {
  std::ostringstream os;
  os.precision(17);
  os << "resolved:\n  camera:\n    width_px: " << m.width_px << "\n    height_px: " << m.height_px
     << "\n    fx_px: " << m.fx_px << "\n    fy_px: " << m.fy_px << "\n    cx_px: " << m.cx_px
     << "\n    cy_px: " << m.cy_px << "\n    distortion: [";
  for (int i = 0; i < m.num_distortion; ++i)
    os << (i ? ", " : "") << m.distortion[static_cast<std::size_t>(i)];
  os << "]\n  pattern:\n    ball_diameter_m: " << p.ball_diameter_m << "\n    markers:\n";
  for (std::size_t i = 0; i < 4; ++i)
    os << "      " << kMarkerNames[i] << ": [" << p.markers_m[i].x() << ", " << p.markers_m[i].y()
       << ", " << p.markers_m[i].z() << "]\n";
  return os.str();
}

Pattern defaultPattern() {
  auto p = loadPatternFile(defaultPatternPath());
  EXPECT_TRUE(p) << p.error();
  return p ? p.value() : Pattern{};
}

// Both grids of both envelopes, at a few set-points, must agree exactly.
void expectSameMargins(const VisibilityEnvelope& a, const VisibilityEnvelope& b) {
  const GridAxis x{-0.5, 5.5, 61}, y{-3.5, 3.5, 71}, z{0.0, 3.0, 31};
  std::vector<float> ga, gb;
  for (double yaw : {kPi, 0.8 * kPi, -0.9 * kPi}) {
    for (double h : {0.3, 0.8, 1.6}) {
      ASSERT_TRUE(a.topView(x, y, h, yaw, &ga));
      ASSERT_TRUE(b.topView(x, y, h, yaw, &gb));
      ASSERT_EQ(ga, gb) << "top view at z " << h << " yaw " << yaw;
    }
    for (double lateral : {-0.5, 0.0, 0.4}) {
      ASSERT_TRUE(a.sideView(x, z, lateral, yaw, &ga));
      ASSERT_TRUE(b.sideView(x, z, lateral, yaw, &gb));
      ASSERT_EQ(ga, gb) << "side view at y " << lateral << " yaw " << yaw;
    }
  }
}

TEST(Visibility, DefaultConfigurationGivesTheDefaultEnvelope) {
  const std::string yaml = readFile(std::string(PINGPOSE_RESOURCE_DIR) + "/config/default.yaml") +
                           resolvedYaml(CameraModel::defaultVga(), defaultPattern());
  auto model = envelopeFromAgentConfig(yaml);
  ASSERT_TRUE(model) << model.error();
  const EnvelopeModel& m = model.value();
  EXPECT_TRUE(m.enabled);
  EXPECT_DOUBLE_EQ(m.config.margin_px, EnvelopeConfig{}.margin_px);
  EXPECT_DOUBLE_EQ(m.config.tilt_margin_rad, EnvelopeConfig{}.tilt_margin_rad);
  EXPECT_DOUBLE_EQ(m.rates.speed_xy_m_s, SlewRates{}.speed_xy_m_s);
  EXPECT_DOUBLE_EQ(m.rates.climb_rate_m_s, SlewRates{}.climb_rate_m_s);
  EXPECT_DOUBLE_EQ(m.rates.descent_rate_m_s, SlewRates{}.descent_rate_m_s);
  EXPECT_DOUBLE_EQ(m.rates.yaw_rate_rad_s, SlewRates{}.yaw_rate_rad_s);
  EXPECT_TRUE(m.suggestion_box.isApprox(VisibilityEnvelope::defaultSuggestionBox()));
  const VisibilityEnvelope defaults(CameraModel::defaultVga(), CameraMount{}, defaultPattern(),
                                    PatternPlacement{}, EnvelopeConfig{});
  expectSameMargins(m.envelope(), defaults);
  // The same verdicts on moves, refusals word for word.
  const Eigen::Vector3d hover(1.6, 0.0, 0.8);
  for (const Eigen::Vector3d& to : {Eigen::Vector3d(1.8, 0.1, 0.9), Eigen::Vector3d(1.4, 1.5, 1.0),
                                    Eigen::Vector3d(0.4, 0.0, 0.8)}) {
    const auto gs = checkTarget(m, m.envelope(), {hover, kPi}, {to, kPi});
    const auto expected = defaults.checkMove(hover, kPi, to, kPi, SlewRates{});
    EXPECT_EQ(gs, expected) << to.transpose();
  }
}

TEST(Visibility, EveryKeyOfTheAgentsEnvelopeReachesTheGroundStations) {
  CameraModel camera = CameraModel::defaultVga();
  camera.width_px = 752;
  camera.height_px = 480;
  camera.fx_px = 600;
  camera.fy_px = 602;
  camera.cx_px = 370;
  camera.cy_px = 245;
  camera.distortion = {-0.2, 0.05, 0, 0, 0, 0, 0, 0};
  camera.num_distortion = 5;
  Pattern pattern = defaultPattern();
  pattern.ball_diameter_m = 0.042;
  const std::string yaml = R"(
pattern: {file: "/nonexistent/on/this/host.yaml", origin_world_m: [0, 0.3, 1.2]}
mount: {position_body_m: [0.05, 0.01, -0.02], tilt_up_rad: 0.25}
flight:
  setpoint_speed_xy_m_s: 0.3
  takeoff_rate_m_s: 0.2
  landing_rate_m_s: 0.25
  setpoint_yaw_rate_rad_s: 0.5
  min_takeoff_height_m: 0.3
  max_height_m: 2.0
  envelope: {enabled: false, margin_px: 30, tilt_margin_rad: 0.05, path_step_m: 0.02}
link:
  flight_volume: {x_min_m: 0.5, x_max_m: 4, y_min_m: -2, y_max_m: 2.5, z_min_m: 0, z_max_m: 2.8}
)" + resolvedYaml(camera, pattern);
  auto model = envelopeFromAgentConfig(yaml);
  ASSERT_TRUE(model) << model.error();
  const EnvelopeModel& m = model.value();
  EXPECT_FALSE(m.enabled);
  EXPECT_EQ(m.rig.camera.width_px, 752);
  EXPECT_EQ(m.rig.camera.num_distortion, 5);
  EXPECT_DOUBLE_EQ(m.rig.pattern.ball_diameter_m, 0.042);
  EXPECT_DOUBLE_EQ(m.rates.climb_rate_m_s, 0.2);
  EXPECT_DOUBLE_EQ(m.rates.descent_rate_m_s, 0.25);
  EXPECT_TRUE(m.flight_volume.isApprox(
      Eigen::AlignedBox3d(Eigen::Vector3d(0.5, -2, 0), Eigen::Vector3d(4, 2.5, 2.8))));
  EXPECT_TRUE(m.suggestion_box.isApprox(
      Eigen::AlignedBox3d(Eigen::Vector3d(0.5, -2, 0.3), Eigen::Vector3d(4, 2.5, 2.0))));
  CameraMount mount;
  mount.position_body_m = {0.05, 0.01, -0.02};
  mount.tilt_up_rad = 0.25;
  PatternPlacement placement;
  placement.origin_world_m = {0, 0.3, 1.2};
  EnvelopeConfig config;
  config.margin_px = 30;
  config.tilt_margin_rad = 0.05;
  config.path_step_m = 0.02;
  const VisibilityEnvelope expected(camera, mount, pattern, placement, config, m.suggestion_box);
  expectSameMargins(m.envelope(), expected);
  const VisibilityEnvelope defaults(CameraModel::defaultVga(), CameraMount{}, defaultPattern(),
                                    PatternPlacement{}, EnvelopeConfig{});
  std::vector<float> a, b;
  ASSERT_TRUE(m.envelope().topView({0, 5, 26}, {-3, 3, 31}, 1.0, kPi, &a));
  ASSERT_TRUE(defaults.topView({0, 5, 26}, {-3, 3, 31}, 1.0, kPi, &b));
  EXPECT_NE(a, b);
  SlewRates rates;
  rates.speed_xy_m_s = 0.3;
  rates.climb_rate_m_s = 0.2;
  rates.descent_rate_m_s = 0.25;
  rates.yaw_rate_rad_s = 0.5;
  const Eigen::Vector3d from(1.6, 0.3, 1.2), to(1.5, 1.6, 1.4);
  EXPECT_EQ(checkTarget(m, m.envelope(), {from, kPi}, {to, 0.9 * kPi}),
            expected.checkMove(from, kPi, to, 0.9 * kPi, rates));
}

TEST(Visibility, ErrorsNameTheKey) {
  const std::string resolved = resolvedYaml(CameraModel::defaultVga(), defaultPattern());
  auto r = envelopeFromAgentConfig("flight: {envelope: {margin_px: wide}}\n" + resolved);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("flight.envelope.margin_px"), std::string::npos) << r.error();
  r = envelopeFromAgentConfig("flight: {envelope: {path_step_m: 5}}\n" + resolved);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("path_step_m"), std::string::npos) << r.error();
  r = envelopeFromAgentConfig("link: {flight_volume: {x_min_m: 4, x_max_m: 1}}\n" + resolved);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("x_min_m"), std::string::npos) << r.error();
  r = envelopeFromAgentConfig("resolved: {camera: {width_px: 640, height_px: 480}}\n");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("resolved.camera.fx_px"), std::string::npos) << r.error();
  r = envelopeFromAgentConfig(
      "resolved: {pattern: {ball_diameter_m: 0.04, markers: {L: [0, 0, 0]}}}\n");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("resolved.pattern.markers.M"), std::string::npos) << r.error();
}

TEST(Visibility, ViewGridsAndTheTargetCheck) {
  const EnvelopeModel m;  // the defaults
  const VisibilityEnvelope env = m.envelope();
  const SetpointPose hover{{1.6, 0.0, 0.8}, kPi};
  const VisibilityGrid top = topViewGrid(m, env, hover);
  ASSERT_EQ(top.margin_px.size(), static_cast<std::size_t>(top.a.count) * top.b.count);
  // The grid covers the flight volume and the pattern, grown by 0.5 m, about 4 cm apart.
  EXPECT_NEAR(top.a.min, -0.5, 1e-9);
  EXPECT_NEAR(top.a.max, 5.5, 1e-9);
  EXPECT_NEAR(top.b.min, -3.5, 1e-9);
  EXPECT_LE((top.a.max - top.a.min) / (top.a.count - 1), 0.04 + 1e-9);
  EXPECT_DOUBLE_EQ(top.fixed, 0.8);
  // In view at the hover, not far off to the side, nor behind the pattern.
  EXPECT_GE(top.marginAt(1.6, 0.0), m.config.margin_px);
  // Grid points hold the envelope's margin there (as float).
  const double gx = top.a.at(52), gy = top.b.at(87);
  EXPECT_NEAR(top.marginAt(gx, gy), env.marginPx(Eigen::Vector3d(gx, gy, 0.8), kPi), 1e-3);
  EXPECT_LT(top.marginAt(0.6, 2.5), 0.0);
  EXPECT_LT(top.marginAt(-0.3, 0.0), 0.0);
  EXPECT_TRUE(std::isnan(top.marginAt(9.0, 0.0)));
  const VisibilityGrid side = sideViewGrid(m, env, hover);
  EXPECT_NEAR(side.b.min, 0.0, 1e-9);
  EXPECT_NEAR(side.b.max, 3.5, 1e-9);
  EXPECT_GE(side.marginAt(1.6, 0.8), m.config.margin_px);
  EXPECT_LT(side.marginAt(0.6, 0.1), 0.0);  // too low and near: the pattern is above the view

  EXPECT_FALSE(checkTarget(m, env, hover, {{1.8, 0.1, 0.9}, kPi}));
  const auto refused = checkTarget(m, env, hover, {{1.4, 1.5, 1.0}, kPi});
  ASSERT_TRUE(refused);
  EXPECT_NE(refused->find("pattern"), std::string::npos) << *refused;
}

// flight.yaw_towards_pattern: the agent ignores set-point yaws and faces the centre of the
// balls, so the views shade every point at its heading towards it and targets are checked so.
TEST(Visibility, FacingThePatternShadesEachPointAtItsHeading) {
  auto model = envelopeFromAgentConfig("flight: {yaw_towards_pattern: true}\n" +
                                       resolvedYaml(CameraModel::defaultVga(), defaultPattern()));
  ASSERT_TRUE(model) << model.error();
  const EnvelopeModel& m = model.value();
  ASSERT_TRUE(m.facesPattern());
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& b : m.rig.markersWorld()) centre += b / 4.0;
  EXPECT_TRUE(m.rates.face_point_world_m->isApprox(centre.head<2>()));
  const Eigen::Vector3d off(1.5, 1.0, 1.0);
  EXPECT_NEAR(m.headingAt(off, 0.3), std::atan2(centre.y() - 1.0, centre.x() - 1.5), 1e-12);
  const VisibilityEnvelope env = m.envelope();
  const VisibilityGrid top = topViewGrid(m, env, {{1.6, 0.0, 1.0}, 0.0}, 0.1);
  EXPECT_TRUE(top.facing);
  // Off to the side but facing the pattern: in view (at a fixed yaw of 180 deg it is not).
  const VisibilityGrid fixed =
      topViewGrid(EnvelopeModel{}, EnvelopeModel{}.envelope(), {{1.6, 0.0, 1.0}, kPi}, 0.1);
  EXPECT_FALSE(fixed.facing);
  EXPECT_GE(top.marginAt(1.5, 1.0), m.config.margin_px);
  EXPECT_LT(fixed.marginAt(1.5, 1.0), 0.0);
  // The operator's yaw does not matter: the agent faces the pattern at the target.
  EXPECT_EQ(checkTarget(m, env, {{1.6, 0.0, 1.0}, kPi}, {{1.8, 0.6, 1.0}, 0.0}),
            checkTarget(m, env, {{1.6, 0.0, 1.0}, kPi}, {{1.8, 0.6, 1.0}, 2.0}));
}

TEST(Visibility, TheRigComesFromTheResolvedSection) {
  CameraModel camera = CameraModel::defaultVga();
  camera.width_px = 1280;
  camera.height_px = 960;
  camera.fx_px = 1400;
  camera.fy_px = 1400;
  camera.cx_px = 639.5;
  camera.cy_px = 479.5;
  // The calibration file does not exist here: the resolved camera is what the agent uses.
  auto rig = rigFromAgentConfig("camera: {calibration_file: /agent/host/only/cam.yaml}\n" +
                                resolvedYaml(camera, defaultPattern()));
  ASSERT_TRUE(rig) << rig.error();
  EXPECT_EQ(rig.value().camera.width_px, 1280);
  EXPECT_DOUBLE_EQ(rig.value().camera.fx_px, 1400);
  EXPECT_EQ(rig.value().camera.num_distortion, 0);
  // Without the section (an older agent): the defaults.
  rig = rigFromAgentConfig("camera: {calibration_file: /agent/host/only/cam.yaml}\n");
  ASSERT_TRUE(rig) << rig.error();
  EXPECT_EQ(rig.value().camera.width_px, 640);
}

}  // namespace
}  // namespace pingpose::gs

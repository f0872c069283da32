// The scene views' geometry: the camera's field of view and the vehicle's attitude in W.
#include <gtest/gtest.h>

#include <cmath>

#include "pingpose/gs/scene.hpp"

namespace pingpose::gs {
namespace {

constexpr double kDeg = kPi / 180.0;

TEST(Scene, FieldOfViewOfTheDefaultRigAtTheHover) {
  RigModel rig;  // 640 x 480, 48 deg across the 640 px, mounted with image rows horizontal
  const SceneVehicle v = sceneVehicle(rig, {1.6, 0, 0.8}, 0, 0, kPi);
  // The optical axis looks back at the pattern (-X), tilted 10 deg up.
  EXPECT_NEAR(v.axis.x(), -std::cos(10 * kDeg), 1e-9);
  EXPECT_NEAR(v.axis.z(), std::sin(10 * kDeg), 1e-9);
  EXPECT_NEAR(v.axis.y(), 0, 1e-9);
  EXPECT_NEAR(v.camera_m.x(), 1.6 - 0.06, 1e-9);  // 6 cm in front of the centre, facing -X
  // Top view: the 480 px side (2 atan(240 / fx) = 36.9 deg across the image, 37.5 deg
  // projected onto the floor as the axis is 10 deg up); side view: the 640 px side, 48 deg.
  const double fx = rig.camera.fx_px;
  const auto& top = fovEdgesIn(v, 1);
  const auto& side = fovEdgesIn(v, 2);
  EXPECT_EQ(&top, &v.edges_v);
  EXPECT_EQ(&side, &v.edges_u);
  EXPECT_NEAR(projectedAngle(top[0], top[1], 1), 2 * std::atan(240 / fx / std::cos(10 * kDeg)),
              0.01 * kDeg);
  EXPECT_NEAR(projectedAngle(side[0], side[1], 2), 48 * kDeg, 0.01 * kDeg);
  // The side view's edges are 10 deg +- 24 deg above the horizontal.
  std::array<double, 2> elevation{};
  for (int i = 0; i < 2; ++i)
    elevation[static_cast<std::size_t>(i)] =
        std::atan2(side[static_cast<std::size_t>(i)].z(), -side[static_cast<std::size_t>(i)].x()) /
        kDeg;
  EXPECT_NEAR(std::max(elevation[0], elevation[1]), 34, 0.01);
  EXPECT_NEAR(std::min(elevation[0], elevation[1]), -14, 0.01);
}

TEST(Scene, TheArmsShowTheAttitude) {
  RigModel rig;
  // Level, heading +X: the front arm at +x, the left one at +y.
  SceneVehicle v = sceneVehicle(rig, {1, 0, 1}, 0, 0, 0, 0.2);
  EXPECT_NEAR((v.arm_ends_m[0] - Eigen::Vector3d(1.2, 0, 1)).norm(), 0, 1e-12);
  EXPECT_NEAR((v.arm_ends_m[1] - Eigen::Vector3d(1, 0.2, 1)).norm(), 0, 1e-12);
  // Pitched 10 deg nose down (positive pitch about body y, FLU): the front arm lower.
  v = sceneVehicle(rig, {1, 0, 1}, 0, 10 * kDeg, 0, 0.2);
  EXPECT_NEAR(v.arm_ends_m[0].z(), 1 - 0.2 * std::sin(10 * kDeg), 1e-12);
  EXPECT_NEAR(v.arm_ends_m[2].z(), 1 + 0.2 * std::sin(10 * kDeg), 1e-12);
  // Rolled 10 deg right-side down (positive roll about body x): the left arm higher.
  v = sceneVehicle(rig, {1, 0, 1}, 10 * kDeg, 0, 0, 0.2);
  EXPECT_NEAR(v.arm_ends_m[1].z(), 1 + 0.2 * std::sin(10 * kDeg), 1e-12);
}

}  // namespace
}  // namespace pingpose::gs

#include "pingpose/gs/step_overlay.hpp"

namespace pingpose::gs {
namespace {

// A first-order response in x (time constant tau) to a set-point step at t_step.
void addStep(TelemetryStore& store, double t0, double t1, double t_step, double from, double to,
             double tau) {
  for (double t = t0; t < t1; t += 1.0 / 60) {
    protocol::StateMessage s;
    s.time_us = static_cast<std::uint64_t>(std::llround(t * 1e6));
    s.flight_state = protocol::FlightState::kHovering;
    s.pose_valid = true;
    const bool stepped = t >= t_step;
    s.setpoint_position_m = {stepped ? to : from, 0, 0.8};
    const double x = stepped ? to + (from - to) * std::exp(-(t - t_step) / tau) : from;
    s.position_m = {x, 0, 0.8};
    s.setpoint_yaw_rad = kPi;
    s.rpy_rad = {0, 0, kPi};
    store.add(s);
  }
}

double progressAt(const StepTrace& t, double at_s) {
  for (std::size_t i = 0; i < t.t_s.size(); ++i)
    if (t.t_s[i] >= at_s) return t.progress[i];
  return NAN;
}

TEST(StepOverlay, BeforeAndAfterTheGainChange) {
  TelemetryStore store;
  StepOverlay overlay(ErrorAxis::kX);
  addStep(store, 0, 6, 2, 1.6, 1.8, 0.5);  // the old gains: tau 0.5 s
  EXPECT_TRUE(overlay.update(store, std::nullopt));
  ASSERT_TRUE(overlay.before());
  EXPECT_FALSE(overlay.after());
  EXPECT_NEAR(progressAt(*overlay.before(), 0.5), 1 - std::exp(-1.0), 0.03);
  // Gains changed at 6.5 s; the next step (back to 1.6 m) responds with tau 0.2 s.
  addStep(store, 6, 12, 7, 1.8, 1.6, 0.2);
  EXPECT_TRUE(overlay.update(store, 6.5));
  ASSERT_TRUE(overlay.before() && overlay.after());
  EXPECT_NEAR(overlay.before()->step.to, 1.8, 1e-6);  // the store keeps floats
  EXPECT_NEAR(overlay.after()->step.to, 1.6, 1e-6);
  // Normalised: both rise from 0 to 1 whatever the direction.
  EXPECT_NEAR(progressAt(*overlay.after(), 0.5), 1 - std::exp(-2.5), 0.03);
  EXPECT_NEAR(overlay.after()->progress.back(), 1.0, 0.01);
  EXPECT_FALSE(overlay.update(store, 6.5));  // nothing new
  // Another gain change: the faster response becomes "before".
  EXPECT_TRUE(overlay.update(store, 12.5));
  EXPECT_NEAR(overlay.before()->step.to, 1.6, 1e-6);
  EXPECT_FALSE(overlay.after());
}

}  // namespace
}  // namespace pingpose::gs

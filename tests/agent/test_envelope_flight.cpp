// The visibility envelope in closed loop (rendered camera, estimator, flight manager,
// simulated quadrotor, lockstep): 200 random set-points in the flight volume; those the agent
// accepts are flown and the failsafes counted. PINGPOSE_SWEEP_SEED picks another draw.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>

#include "pingpose/agent/runtime.hpp"
#include "pingpose/common/transforms.hpp"

namespace pingpose::agent {
namespace {

struct SweepResult {
  int accepted = 0, failed = 0;
};

SweepResult sweep(const std::vector<std::string>& overrides) {
  auto c = loadAgentConfig(defaultConfigPath(), overrides);
  EXPECT_TRUE(c.ok()) << c.error();
  if (!c.ok()) return {};
  auto made = AgentRuntime::create(c.value());
  EXPECT_TRUE(made.ok()) << made.error();
  if (!made.ok()) return {};
  AgentRuntime& rt = *made.value();
  FlightManager& fm = rt.agent().flight();
  auto step = [&] { EXPECT_TRUE(rt.step(true)); };
  auto takeOff = [&] {
    for (int i = 0; i < 30; ++i) step();
    EXPECT_TRUE(fm.arm().accepted);
    const CommandResult up = fm.takeOff(0.8);
    EXPECT_TRUE(up.accepted) << up.reason;
    for (int i = 0; i < 60 * 10 && fm.state() != FlightState::kHovering; ++i) step();
    return fm.state() == FlightState::kHovering;
  };
  if (!takeOff()) {
    ADD_FAILURE() << "no take-off: " << fm.lastTransitionReason();
    return {};
  }

  // The part of the flight volume within the envelope's range (flight.envelope.max_distance_m,
  // 2.5 m) and a little beyond it, so that enough draws are in view to fly; the rest of the
  // volume is refused anyway.
  struct {
    double x_min_m = 0.5, x_max_m = 2.8, y_min_m = -1.2, y_max_m = 1.2;
  } v;
  const char* seed_env = std::getenv("PINGPOSE_SWEEP_SEED");
  std::mt19937_64 rng(seed_env ? std::strtoull(seed_env, nullptr, 10) : 2026);
  std::uniform_real_distribution<double> ux(v.x_min_m, v.x_max_m), uy(v.y_min_m, v.y_max_m),
      uz(c->flight.min_takeoff_height_m, 1.6), uyaw(-0.2, 0.2);
  const Eigen::Vector3d pattern = c->estimator.placement.origin_world_m;
  int accepted = 0, failed = 0;
  for (int k = 0; k < 200; ++k) {
    // Anywhere in the volume, heading for the pattern give or take 11 deg, as an operator
    // would send it.
    const double x = ux(rng), y = uy(rng), z = uz(rng);
    const double yaw = std::atan2(pattern.y() - y, pattern.x() - x) + uyaw(rng);
    const Eigen::Vector3d from = fm.setpoint().position_world_m;
    if (!fm.setSetpoint(x, y, z, yaw).accepted) continue;
    ++accepted;
    // Until the set-point has arrived, then 2 s of hover there.
    int settle = 0;
    bool lost = false;
    for (int i = 0; i < 60 * 30 && settle < 120 && fm.state() == FlightState::kHovering; ++i) {
      step();
      lost = lost || !rt.agent().last().pose_found;
      const bool arrived =
          (fm.setpoint().position_world_m - fm.target().position_world_m).norm() < 1e-9 &&
          std::abs(wrapAngle(fm.setpoint().yaw_rad - fm.target().yaw_rad)) < 1e-9;
      settle = arrived ? settle + 1 : 0;
    }
    if (fm.state() != FlightState::kHovering) {
      ++failed;
      std::cout << "set-point " << k << " from (" << from.transpose() << ") to (" << x << ", " << y
                << ", " << z << ", yaw " << radToDeg(yaw) << "): " << fm.lastTransitionReason()
                << "\n";
      // Start again from the floor, so the sweep goes on and counts.
      for (int i = 0;
           i < 60 * 20 && fm.state() != FlightState::kLanded && fm.state() != FlightState::kCrashed;
           ++i)
        step();
      {
        std::lock_guard<std::mutex> lock(rt.agent().commandMutex());
        EXPECT_FALSE(rt.agent().resetLocked());
      }
      if (!takeOff()) return {accepted, failed};
    }
  }
  std::printf("%d of 200 random set-points accepted and flown, %d ended in a failsafe\n", accepted,
              failed);
  return {accepted, failed};
}

TEST(EnvelopeFlight, AcceptedRandomSetpointsRarelyEndInAFailsafe) {
  // With a fixed heading few random set-points are in view from where the last one left the
  // vehicle (5-15 of 200 per seed, docs/envelope.md); the mode below flies many more. No
  // accepted set-point may end in a failsafe.
  const SweepResult r = sweep({});
  EXPECT_GE(r.accepted, 3);
  EXPECT_EQ(r.failed, 0);
}

TEST(EnvelopeFlight, YawTowardsThePatternAcceptsMoreAndRarelyFailsSafe) {
  // Worse than the fixed heading: 2 failsafes in 199 accepted set-points over four seeds are
  // left (docs/envelope.md: the height loop's overshoot after long climbs while turning), so
  // this bounds it rather than asserting none.
  const SweepResult r = sweep({"flight.yaw_towards_pattern=true"});
  EXPECT_GE(r.accepted, 20);
  EXPECT_LE(r.failed, 1);
}

}  // namespace
}  // namespace pingpose::agent

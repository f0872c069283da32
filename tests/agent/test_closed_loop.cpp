// The whole closed loop in lockstep: rendered camera -> estimator -> flight manager and PIDs ->
// simulated quadrotor. Shortened versions of the scenario runs in docs/closed-loop.md.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pingpose/agent/runtime.hpp"
#include "pingpose/agent/scenario.hpp"

namespace pingpose::agent {
namespace {

AgentConfig defaults() {
  auto c = loadAgentConfig(defaultConfigPath());
  EXPECT_TRUE(c.ok()) << c.error();
  return c.value();
}

TEST(ClosedLoop, ShortPaperHoverMeetsTheTargets) {
  ScenarioOptions o;
  o.scenario = Scenario::kPaperHover;
  o.flights = 1;
  o.hover_s = 15.0;
  o.seed = 3;
  auto r = runScenario(defaults(), o);
  ASSERT_TRUE(r.ok()) << r.error();
  std::cout << formatTables(r.value());
  ASSERT_EQ(r->completed, 1);
  EXPECT_EQ(r->crashes, 0);
  EXPECT_LE(r->hover[0].mean, 0.05);
  EXPECT_LE(r->hover[1].mean, 0.05);
  EXPECT_LE(r->hover[2].mean, 0.02);
  EXPECT_LE(r->hover[3].mean, degToRad(2.0));
  EXPECT_LE(r->landing[0].mean, 0.05);
  EXPECT_LE(r->landing[1].mean, 0.05);
  EXPECT_GT(r->flights[0].pose_found_fraction, 0.9);
}

TEST(ClosedLoop, PatternLossLandsWithoutCrash) {
  ScenarioOptions o;
  o.scenario = Scenario::kPatternLoss;
  o.flights = 1;
  o.hover_s = 10.0;
  auto r = runScenario(defaults(), o);
  ASSERT_TRUE(r.ok()) << r.error();
  std::cout << formatTables(r.value());
  EXPECT_EQ(r->crashes, 0);
  EXPECT_EQ(r->completed, 1);
  EXPECT_EQ(r->flights[0].failsafe, "pose_loss");
}

TEST(ClosedLoop, LinkLossHoldsThenLands) {
  ScenarioOptions o;
  o.scenario = Scenario::kLinkLoss;
  o.flights = 1;
  o.hover_s = 10.0;
  auto r = runScenario(defaults(), o);
  ASSERT_TRUE(r.ok()) << r.error();
  std::cout << formatTables(r.value());
  EXPECT_EQ(r->crashes, 0);
  EXPECT_EQ(r->completed, 1);
  EXPECT_EQ(r->flights[0].failsafe, "link_loss");
}

TEST(ClosedLoop, LockstepIsBitForBitRepeatable) {
  AgentConfig c = defaults();
  auto run = [&] {
    auto rt = AgentRuntime::create(c);
    EXPECT_TRUE(rt.ok());
    AgentRuntime& r = *rt.value();
    for (int i = 0; i < 240; ++i) {
      if (i == 30) r.agent().flight().arm();
      if (i == 60) r.agent().flight().takeOff(0.8);
      r.step(true);
    }
    return r.sim()->vehicle().state();
  };
  const auto a = run(), b = run();
  EXPECT_EQ(a.position_world_m, b.position_world_m);
  EXPECT_EQ(a.velocity_world_m_s, b.velocity_world_m_s);
  EXPECT_EQ(a.q_world_body.coeffs(), b.q_world_body.coeffs());
  EXPECT_GT(a.position_world_m.z(), 0.3);  // it did take off
}

// A wall clock that wakes late: up to 3 ms on every tick and 30 ms now and then (what a
// loaded machine does). Seeded, so the test is deterministic.
class LateClock final : public Clock {
 public:
  std::uint64_t nowUs() const override { return now_us_; }
  void waitUntilUs(std::uint64_t t) override {
    const std::uint64_t late = rng_() % 3000 + (rng_() % 20 == 0 ? 30000 : 0);
    now_us_ = std::max(now_us_, t + late);
  }
  bool realtime() const override { return true; }

 private:
  std::uint64_t now_us_ = 0;
  std::mt19937_64 rng_{9};
};

// The simulator advances one frame period per tick whatever the wall clock does, so the
// controllers must run on the frame's time: a simulated flight with late wake-ups flies
// exactly like the lockstep one.
TEST(ClosedLoop, SimulatedFlightIsIndependentOfLateWakeUps) {
  AgentConfig c = defaults();
  auto fly = [&](Clock* clock) {
    SimWorld world(c, c.sim);
    SimCamera camera(&world);
    SimVehicle vehicle(&world);
    Agent agent(c, &camera, &vehicle, clock);
    EXPECT_TRUE(camera.pacedByClock());
    for (int i = 0; i < 300; ++i) {
      if (i == 30) agent.flight().arm();
      if (i == 60) agent.flight().takeOff(0.8);
      const auto t_us = frameTimeUs(static_cast<std::uint64_t>(i), c.camera.rate_hz);
      clock->waitUntilUs(t_us);
      agent.tick(true, t_us);
    }
    return world.vehicle().state();
  };
  LockstepClock lockstep;
  LateClock late;
  const auto a = fly(&lockstep), b = fly(&late);
  EXPECT_GT(late.nowUs(), 4983333u);  // later than the last frame time (299 / 60 s)
  EXPECT_EQ(a.position_world_m, b.position_world_m);
  EXPECT_EQ(a.q_world_body.coeffs(), b.q_world_body.coeffs());
  EXPECT_GT(a.position_world_m.z(), 0.3);
}

TEST(ClosedLoop, ManualFlightEstimateErrorsAreSmall) {
  ScenarioOptions o;
  o.scenario = Scenario::kPaperManual;
  o.flights = 1;
  auto r = runScenario(defaults(), o);
  ASSERT_TRUE(r.ok()) << r.error();
  std::cout << formatTables(r.value());
  EXPECT_EQ(r->crashes, 0);
  EXPECT_EQ(r->completed, 1);
  for (int k = 0; k < 3; ++k) EXPECT_LE(r->estimate[k].mean, 0.01) << k;
  for (int k = 3; k < 6; ++k) EXPECT_LE(r->estimate[k].mean, degToRad(0.5)) << k;
}

}  // namespace
}  // namespace pingpose::agent

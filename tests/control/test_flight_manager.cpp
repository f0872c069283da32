#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <set>

#include "pingpose/common/transforms.hpp"
#include "pingpose/control/flight_manager.hpp"
#include "pingpose/sim/quadrotor.hpp"

namespace pingpose {
namespace {

constexpr double kDt = 1.0 / 60;  // the camera's frame rate
const Eigen::Vector3d kHover(1.6, 0.0, 0.8);

// Closed loop in lockstep: the TRUE simulator state is the state estimate (the camera, the
// estimator and the state-estimation stage are tested elsewhere).
struct Flight {
  explicit Flight(uint64_t seed = 7, const Eigen::Vector3d& start = Eigen::Vector3d(1.6, 0, 0),
                  double yaw = kPi)
      : sim(sim::QuadrotorParams{}, sim::WindParams{}, seed) {
    sim.reset(start, yaw);
  }

  // One tick: pose (unless pose_ok is false), flight manager, simulator.
  void tick() {
    StateEstimate pose;
    pose.valid = pose_ok;
    pose.confidence = confidence;
    pose.T_world_body = sim.state().T_world_body();
    pose.velocity_world_m_s = sim.state().velocity_world_m_s;
    if (inertial) pose.inertial_vertical_velocity_m_s = sim.state().velocity_world_m_s.z() + 0.02;
    out = fm.update(t, pose, link_ok);
    visited.insert(out.state);
    sim.step(out.command, kDt);
    t += kDt;
  }
  void run(double seconds) {
    for (int k = 0, n = static_cast<int>(std::round(seconds / kDt)); k < n; ++k) tick();
  }
  // Runs until pred or the time limit; returns whether pred became true.
  bool runUntil(const std::function<bool()>& pred, double max_s) {
    for (int k = 0, n = static_cast<int>(max_s / kDt); k < n; ++k) {
      if (pred()) return true;
      tick();
    }
    return pred();
  }
  bool reach(FlightState s, double max_s) {
    return runUntil([&] { return fm.state() == s; }, max_s);
  }
  void takeOffToHover() {
    tick();
    ASSERT_TRUE(fm.arm().accepted);
    run(0.2);
    ASSERT_TRUE(fm.takeOff(kHover.z()).accepted);
    ASSERT_TRUE(reach(FlightState::kHovering, 10.0));
    ASSERT_TRUE(fm.setSetpoint(kHover.x(), kHover.y(), kHover.z(), kPi).accepted);
    run(4.0);  // settle
  }
  const sim::VehicleState& truth() const { return sim.state(); }

  sim::Quadrotor sim;
  FlightManager fm;
  FlightOutput out;
  double t = 0;
  bool pose_ok = true;
  double confidence = 1.0;
  bool link_ok = true;
  bool inertial = false;  // report a (slightly biased) inertial vertical speed
  std::set<FlightState> visited;
};

TEST(FlightManagerConfig, DefaultsValidateAndErrorsNameTheKey) {
  EXPECT_FALSE(FlightManagerConfig{}.validate());
  FlightManagerConfig c;
  c.link_timeout_s = 0;
  ASSERT_TRUE(c.validate());
  EXPECT_NE(c.validate()->find("link_timeout_s: must be > 0"), std::string::npos);
}

TEST(FlightManager, TakesOffHoversInWindAndLandsPrecisely) {
  // Start off the hover point and turned, so the setpoint change and the yaw wrap are flown.
  Flight f(7, Eigen::Vector3d(1.4, 0.2, 0.0), 2.9);
  f.takeOffToHover();
  double ex = 0, ey = 0, ez = 0, eyaw = 0;
  int n = 0;
  for (int k = 0; k < static_cast<int>(20.0 / kDt); ++k) {
    f.tick();
    ASSERT_EQ(f.fm.state(), FlightState::kHovering);
    const Eigen::Vector3d e = f.truth().position_world_m - kHover;
    ex += std::abs(e.x());
    ey += std::abs(e.y());
    ez += std::abs(e.z());
    eyaw += std::abs(wrapAngle(rollPitchYaw(f.truth().q_world_body.toRotationMatrix()).z() - kPi));
    ++n;
  }
  ex /= n, ey /= n, ez /= n, eyaw /= n;
  std::cout << "hover mean |error|: x " << ex * 100 << " cm, y " << ey * 100 << " cm, z "
            << ez * 100 << " cm, yaw " << radToDeg(eyaw) << " deg\n";
  EXPECT_LT(ex, 0.025);
  EXPECT_LT(ey, 0.025);
  EXPECT_LT(ez, 0.01);
  EXPECT_LT(radToDeg(eyaw), 1.0);

  ASSERT_TRUE(f.fm.land().accepted);
  ASSERT_TRUE(f.reach(FlightState::kLanded, 10.0));
  f.run(0.5);
  EXPECT_FALSE(f.truth().crashed) << f.truth().crash_reason;
  EXPECT_TRUE(f.truth().on_ground);
  EXPECT_FALSE(f.out.command.motors_on);
  EXPECT_LT((f.truth().position_world_m - kHover).head<2>().norm(), 0.05);
  for (FlightState s : {FlightState::kIdle, FlightState::kArmed, FlightState::kTakingOff,
                        FlightState::kHovering, FlightState::kLanding, FlightState::kLanded})
    EXPECT_EQ(f.visited.count(s), 1u) << toString(s);
  // And it can fly again.
  EXPECT_TRUE(f.fm.arm().accepted);
  EXPECT_EQ(f.fm.state(), FlightState::kArmed);
}

TEST(FlightManager, TakeOffRampsTheSetpointAtTheConfiguredRate) {
  Flight f;
  f.tick();
  f.fm.arm();
  f.tick();
  ASSERT_TRUE(f.fm.takeOff(0.8).accepted);
  f.tick();
  const double z0 = f.fm.setpoint().position_world_m.z();
  f.run(1.0);
  EXPECT_NEAR(f.fm.setpoint().position_world_m.z() - z0, f.fm.config().takeoff_rate_m_s * 1.0,
              1e-9);
  EXPECT_DOUBLE_EQ(f.fm.target().position_world_m.z(), 0.8);
}

// A move that climbs goes on the straight line, its horizontal part at the climb's pace: the
// vehicle tilts less into it (docs/envelope.md, the 200 random set-points).
TEST(FlightManager, AClimbingMoveSlewsOnTheStraightLineAndArrivesAtOnce) {
  Flight f;
  f.takeOffToHover();
  const Eigen::Vector3d from = f.fm.setpoint().position_world_m;
  const Eigen::Vector3d to(from.x() + 0.3, from.y() + 0.1, from.z() + 0.4);
  ASSERT_TRUE(f.fm.setSetpoint(to.x(), to.y(), to.z(), kPi).accepted);
  // xy alone would arrive after 0.63 s at 0.5 m/s; the 0.4 m climb takes 1.0 s at 0.4 m/s.
  const double t_arrive = 0.4 / f.fm.config().takeoff_rate_m_s;
  double worst_off_line = 0, last_fraction = 0;
  const Eigen::Vector3d dir = (to - from).normalized();
  int ticks = 0;
  while ((f.fm.setpoint().position_world_m - to).norm() > 1e-9 && ticks < 600) {
    f.tick();
    ++ticks;
    const Eigen::Vector3d d = f.fm.setpoint().position_world_m - from;
    worst_off_line = std::max(worst_off_line, (d - d.dot(dir) * dir).norm());
    const double fraction = d.norm() / (to - from).norm();
    EXPECT_GE(fraction, last_fraction);
    last_fraction = fraction;
  }
  EXPECT_LT(worst_off_line, 1e-9);
  EXPECT_NEAR(ticks * kDt, t_arrive, 1.5 * kDt);
}

TEST(FlightManager, PoseLossWhileHoveringDescendsLevelAndLandsWithoutCrash) {
  Flight f(11);
  f.takeOffToHover();
  f.pose_ok = false;
  ASSERT_TRUE(f.runUntil([&] { return f.fm.state() == FlightState::kFailsafe; }, 1.0));
  EXPECT_GT(f.t, 0.0);
  EXPECT_EQ(f.fm.failsafeReason(), FailsafeReason::kPoseLoss);
  f.tick();
  EXPECT_EQ(f.out.mode, ControlMode::kLevelDescent);
  EXPECT_DOUBLE_EQ(f.out.command.roll_rad, 0.0);
  EXPECT_DOUBLE_EQ(f.out.command.pitch_rad, 0.0);
  ASSERT_TRUE(f.reach(FlightState::kLanded, f.fm.config().failsafe_max_descent_s + 1));
  f.run(0.5);
  EXPECT_FALSE(f.truth().crashed) << f.truth().crash_reason;
  EXPECT_TRUE(f.truth().on_ground);
  EXPECT_FALSE(f.out.command.motors_on);
}

TEST(FlightManager, InertialPoseLossDescentHoldsItsRate) {
  Flight f(13);
  f.inertial = true;
  f.takeOffToHover();
  f.pose_ok = false;
  ASSERT_TRUE(f.reach(FlightState::kFailsafe, 1.0));
  double max_down = 0;
  while (f.fm.state() == FlightState::kFailsafe && f.t < 60) {
    f.tick();
    if (!f.truth().on_ground) max_down = std::max(max_down, -f.truth().velocity_world_m_s.z());
  }
  EXPECT_EQ(f.fm.state(), FlightState::kLanded);
  EXPECT_FALSE(f.truth().crashed) << f.truth().crash_reason;
  // The descent holds about the configured rate (the reported speed is 2 cm/s off).
  EXPECT_LT(max_down, f.fm.config().failsafe_descent_speed_m_s + 0.15);
  EXPECT_GT(max_down, 0.2);
}

TEST(FlightManager, LowConfidenceCountsAsPoseLoss) {
  Flight f;
  f.takeOffToHover();
  f.confidence = 0.1;
  f.run(0.6);
  EXPECT_EQ(f.fm.state(), FlightState::kFailsafe);
  EXPECT_EQ(f.fm.failsafeReason(), FailsafeReason::kPoseLoss);
}

TEST(FlightManager, ShortPoseDropoutIsRiddenOut) {
  Flight f;
  f.takeOffToHover();
  f.pose_ok = false;
  f.run(0.4);  // below the 0.5 s timeout
  EXPECT_EQ(f.fm.state(), FlightState::kHovering);
  f.pose_ok = true;
  f.run(3.0);
  EXPECT_EQ(f.fm.state(), FlightState::kHovering);
  EXPECT_LT((f.truth().position_world_m - kHover).norm(), 0.1);
}

// A pose gap longer than the coast time but shorter than the failsafe's timeout: the
// vehicle levels out, and with an inertial vertical speed it brakes towards still instead
// of flying on the trim thrust: in the 0.35 s after the coast a climb slows to 0.13 m/s and
// rises 8 cm (on the trim thrust it sped up to 0.39 m/s and rose 13 cm).
TEST(FlightManager, PoseGapBrakesOnTheInertialVerticalSpeed) {
  Flight f(17);
  f.inertial = true;
  f.takeOffToHover();
  ASSERT_TRUE(f.fm.setSetpoint(kHover.x(), kHover.y(), kHover.z() + 0.4, kPi).accepted);
  f.run(0.6);
  ASSERT_GT(f.truth().velocity_world_m_s.z(), 0.2);  // climbing
  f.pose_ok = false;
  f.run(f.fm.config().pose_coast_s + 1e-9);
  const double z0 = f.truth().position_world_m.z();
  f.run(f.fm.config().pose_timeout_s - f.fm.config().pose_coast_s - 0.05);
  EXPECT_EQ(f.fm.state(), FlightState::kHovering);
  EXPECT_EQ(f.out.mode, ControlMode::kCoast);
  EXPECT_DOUBLE_EQ(f.out.command.roll_rad, 0.0);
  EXPECT_LT(std::abs(f.truth().velocity_world_m_s.z()), 0.2);
  EXPECT_LT(std::abs(f.truth().position_world_m.z() - z0), 0.1);
  f.pose_ok = true;
  f.run(4.0);
  EXPECT_EQ(f.fm.state(), FlightState::kHovering);
  EXPECT_LT((f.truth().position_world_m - (kHover + Eigen::Vector3d(0, 0, 0.4))).norm(), 0.1);
}

TEST(FlightManager, PoseBackDuringFailsafeResumesAPositionControlledLanding) {
  Flight f;
  f.takeOffToHover();
  f.pose_ok = false;
  f.run(1.0);
  ASSERT_EQ(f.fm.state(), FlightState::kFailsafe);
  f.pose_ok = true;
  ASSERT_TRUE(f.reach(FlightState::kLanding, 1.0));
  EXPECT_EQ(f.out.mode, ControlMode::kPositionControl);
  ASSERT_TRUE(f.reach(FlightState::kLanded, 10.0));
  f.run(0.5);
  EXPECT_FALSE(f.truth().crashed) << f.truth().crash_reason;
  EXPECT_LT((f.truth().position_world_m - kHover).head<2>().norm(), 0.1);
}

TEST(FlightManager, LinkLossHoldsPositionThenLands) {
  Flight f;
  f.takeOffToHover();
  const double lost_at = f.t;
  f.link_ok = false;
  ASSERT_TRUE(f.reach(FlightState::kFailsafe, 3.0));
  EXPECT_NEAR(f.t - lost_at, f.fm.config().link_timeout_s, 2 * kDt);
  EXPECT_EQ(f.fm.failsafeReason(), FailsafeReason::kLinkLoss);
  // Holding: position control, still at the hover point.
  const double hold_start = f.t;
  while (f.fm.state() == FlightState::kFailsafe && f.t < hold_start + 10) {
    f.tick();
    EXPECT_EQ(f.out.mode, ControlMode::kPositionControl);
    EXPECT_LT((f.truth().position_world_m - kHover).norm(), 0.1);
  }
  EXPECT_EQ(f.fm.state(), FlightState::kLanding);
  EXPECT_NEAR(f.t - hold_start, f.fm.config().link_hold_s, 2 * kDt);
  ASSERT_TRUE(f.reach(FlightState::kLanded, 10.0));
  f.run(0.5);
  EXPECT_FALSE(f.truth().crashed) << f.truth().crash_reason;
  EXPECT_LT((f.truth().position_world_m - kHover).head<2>().norm(), 0.05);
}

TEST(FlightManager, LinkBackDuringTheHoldReturnsToHovering) {
  Flight f;
  f.takeOffToHover();
  f.link_ok = false;
  ASSERT_TRUE(f.reach(FlightState::kFailsafe, 3.0));
  f.run(1.0);
  f.link_ok = true;
  f.tick();
  EXPECT_EQ(f.fm.state(), FlightState::kHovering);
}

TEST(FlightManager, RefusalLeavesStateUntouched) {
  Flight f;
  f.tick();
  auto refused = [&](CommandResult r, FlightState expected) {
    EXPECT_FALSE(r.accepted);
    EXPECT_GT(std::string(r.reason).size(), 0u);
    EXPECT_EQ(f.fm.state(), expected);
  };
  const PositionSetpoint before = f.fm.setpoint();
  refused(f.fm.takeOff(0.8), FlightState::kIdle);  // not armed
  refused(f.fm.land(), FlightState::kIdle);
  refused(f.fm.hold(), FlightState::kIdle);
  refused(f.fm.setSetpoint(1, 0, 1, 0), FlightState::kIdle);
  EXPECT_EQ(f.fm.setpoint().position_world_m, before.position_world_m);
  ASSERT_TRUE(f.fm.arm().accepted);
  refused(f.fm.arm(), FlightState::kArmed);
  refused(f.fm.takeOff(10.0), FlightState::kArmed);  // above max_height_m
  refused(f.fm.takeOff(std::nan("")), FlightState::kArmed);
  refused(f.fm.land(), FlightState::kArmed);
  f.pose_ok = false;
  f.tick();
  refused(f.fm.takeOff(0.8), FlightState::kArmed);  // no pose
  f.pose_ok = true;
  f.tick();
  ASSERT_TRUE(f.fm.takeOff(0.8).accepted);
  f.reach(FlightState::kHovering, 10);
  refused(f.fm.disarm(), FlightState::kHovering);
  refused(f.fm.arm(), FlightState::kHovering);
  refused(f.fm.takeOff(0.8), FlightState::kHovering);
  refused(f.fm.setSetpoint(1, 0, 5.0, 0), FlightState::kHovering);
  const char* reason = f.fm.lastTransitionReason();
  refused(f.fm.setSetpoint(1, std::nan(""), 1, 0), FlightState::kHovering);
  EXPECT_STREQ(f.fm.lastTransitionReason(), reason);
}

TEST(FlightManager, EmergencyStopCutsTheMotorsFromAnyState) {
  // Drives a fresh flight into each state, then stops it.
  auto stopIn = [](FlightState target) {
    Flight f;
    f.tick();
    if (target != FlightState::kIdle) f.fm.arm();
    f.tick();
    if (target == FlightState::kTakingOff || target == FlightState::kHovering ||
        target == FlightState::kLanding || target == FlightState::kFailsafe ||
        target == FlightState::kLanded) {
      f.fm.takeOff(0.8);
      f.run(0.5);
    }
    if (target != FlightState::kTakingOff && target != FlightState::kIdle &&
        target != FlightState::kArmed)
      f.reach(FlightState::kHovering, 10);
    if (target == FlightState::kLanding || target == FlightState::kLanded) f.fm.land();
    if (target == FlightState::kLanding) f.run(0.5);
    if (target == FlightState::kLanded) f.reach(FlightState::kLanded, 10);
    if (target == FlightState::kFailsafe) {
      f.link_ok = false;
      f.reach(FlightState::kFailsafe, 3);
    }
    EXPECT_EQ(f.fm.state(), target) << toString(target);
    EXPECT_TRUE(f.fm.emergencyStop().accepted);
    EXPECT_EQ(f.fm.state(), FlightState::kEmergencyStopped);
    EXPECT_FALSE(f.fm.lastOutput().command.motors_on);
    f.tick();
    EXPECT_FALSE(f.out.command.motors_on);
    EXPECT_EQ(f.out.mode, ControlMode::kMotorsOff);
    f.run(0.5);
    EXPECT_EQ(f.fm.state(), FlightState::kEmergencyStopped);  // latched
  };
  for (FlightState s :
       {FlightState::kIdle, FlightState::kArmed, FlightState::kTakingOff, FlightState::kHovering,
        FlightState::kLanding, FlightState::kLanded, FlightState::kFailsafe})
    stopIn(s);
}

TEST(FlightManager, EmergencyStopLatchesUntilResetThenAFlightCompletes) {
  Flight f;
  f.takeOffToHover();
  ASSERT_TRUE(f.fm.emergencyStop().accepted);
  f.run(2.0);  // falls to the floor
  EXPECT_EQ(f.fm.state(), FlightState::kEmergencyStopped);
  const CommandResult arm = f.fm.arm();
  EXPECT_FALSE(arm.accepted);
  EXPECT_NE(arm.reason.find("reset"), std::string::npos) << arm.reason;
  EXPECT_FALSE(f.fm.takeOff(0.8).accepted);
  EXPECT_FALSE(f.fm.disarm().accepted);
  f.link_ok = false;  // a link loss and return changes nothing
  f.run(3.0);
  f.link_ok = true;
  f.run(1.0);
  EXPECT_EQ(f.fm.state(), FlightState::kEmergencyStopped);
  EXPECT_FALSE(f.out.command.motors_on);
  ASSERT_TRUE(f.fm.reset().accepted);
  EXPECT_EQ(f.fm.state(), FlightState::kIdle);
  f.sim.reset(Eigen::Vector3d(1.6, 0, 0), kPi);
  f.takeOffToHover();
  ASSERT_TRUE(f.fm.land().accepted);
  EXPECT_TRUE(f.reach(FlightState::kLanded, 10.0));
}

TEST(FlightManager, ACrashLatchesAndResetIsRefusedWhileFlying) {
  Flight f;
  f.takeOffToHover();
  EXPECT_FALSE(f.fm.reset().accepted);  // motors on
  {
    const std::string reason = "vehicle crashed: test";  // gone before the log is read
    f.fm.vehicleCrashed(reason);
  }
  EXPECT_EQ(f.fm.state(), FlightState::kCrashed);
  EXPECT_STREQ(f.fm.lastTransitionReason(), "vehicle crashed: test");
  const auto* crash = f.fm.transitionAt(f.fm.transitionCount() - 1);
  ASSERT_NE(crash, nullptr);
  EXPECT_EQ(crash->command, nullptr);  // not made by a command
  EXPECT_FALSE(f.fm.lastOutput().command.motors_on);
  f.tick();
  EXPECT_FALSE(f.out.command.motors_on);
  EXPECT_FALSE(f.fm.arm().accepted);
  EXPECT_TRUE(f.fm.reset().accepted);
  EXPECT_TRUE(f.fm.arm().accepted);
}

// A good pose of the vehicle resting on the floor at the default start.
StateEstimate restingPose(double z = 0.05) {
  StateEstimate pose;
  pose.valid = true;
  pose.confidence = 1;
  pose.T_world_body = makeT_world_body(Eigen::Vector3d(1.6, 0, z), 0, 0, kPi);
  pose.velocity_world_m_s = Eigen::Vector3d::Zero();
  return pose;
}

// One tick at time 0 with pose, then arm and take off to height_m.
void armAndTakeOff(FlightManager& fm, const StateEstimate& pose, double height_m) {
  fm.update(0.0, pose, true);
  ASSERT_TRUE(fm.arm().accepted);
  ASSERT_TRUE(fm.takeOff(height_m).accepted);
}

TEST(FlightManager, TakeOffThatCannotLeaveTheFloorTimesOutWithMotorsOff) {
  // A vehicle held on the floor (its pose stays at the start): the take-off never reaches its
  // height; today's code held full thrust for ever.
  FlightManagerConfig c;
  c.takeoff_timeout_s = 4.0;
  FlightManager fm(c);
  StateEstimate pose = restingPose();
  armAndTakeOff(fm, pose, 0.8);
  double t = 0;
  FlightOutput out;
  for (; t < 10.0 && fm.state() == FlightState::kTakingOff; t += kDt)
    out = fm.update(t, pose, true);
  EXPECT_EQ(fm.state(), FlightState::kLanded);
  EXPECT_NEAR(t, 4.0, 0.1);
  EXPECT_FALSE(out.command.motors_on);
  EXPECT_NE(std::string(fm.lastTransitionReason()).find("take-off timeout"), std::string::npos);
}

TEST(FlightManager, TakeOffTimeoutInTheAirLands) {
  // The pose hangs at 0.5 m, below the 1.5 m target, as for a vehicle too heavy to climb.
  FlightManagerConfig c;
  c.takeoff_timeout_s = 1.5;
  FlightManager fm(c);
  StateEstimate pose = restingPose();
  armAndTakeOff(fm, pose, 1.5);
  double t = 0;
  pose = restingPose(0.5);
  for (; t < 5.0 && fm.state() == FlightState::kTakingOff; t += kDt) fm.update(t, pose, true);
  EXPECT_EQ(fm.state(), FlightState::kLanding);
  EXPECT_NEAR(t, 1.5, 0.1);
}

TEST(FlightManager, LinkLossOnTheFloorEndsLandedAndNeverHovering) {
  // Taking off from a floor the vehicle cannot leave, then the link goes: no hold on the floor.
  FlightManager fm;
  StateEstimate pose = restingPose();
  armAndTakeOff(fm, pose, 0.8);
  double t = 0;
  std::set<FlightState> seen;
  for (; t < 8.0; t += kDt) seen.insert(fm.update(t, pose, t < 1.0).state);
  for (; t < 12.0; t += kDt) seen.insert(fm.update(t, pose, true).state);
  EXPECT_EQ(fm.state(), FlightState::kLanded);
  EXPECT_FALSE(seen.count(FlightState::kHovering));
  EXPECT_FALSE(seen.count(FlightState::kFailsafe));
}

TEST(FlightManager, LinkRestoredAfterTheFailsafeLandedDoesNotHover) {
  // Link-loss hold in the air, then the landing, then the link returns on the floor.
  Flight f;
  f.takeOffToHover();
  f.link_ok = false;
  ASSERT_TRUE(f.reach(FlightState::kLanding, 10.0));
  ASSERT_TRUE(f.reach(FlightState::kLanded, 15.0));
  f.link_ok = true;
  f.run(2.0);
  EXPECT_EQ(f.fm.state(), FlightState::kLanded);
}

TEST(FlightManager, TakeOffAboveTheMaximumHeightNamesTheNumbers) {
  Flight f;
  f.tick();
  ASSERT_TRUE(f.fm.arm().accepted);
  const CommandResult r = f.fm.takeOff(2.7);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason,
            "take_off: height_m = 2.7 outside [0.2, 2.5] (flight.min_takeoff_height_m, "
            "flight.max_height_m)");
}

// A guard that refuses everything beyond x = 2 and, once told to, every vertical segment.
class TestGuard final : public SetpointGuard {
 public:
  bool refuse_vertical = false;
  std::optional<std::string> checkMove(const Eigen::Vector3d&, double, const Eigen::Vector3d& to,
                                       double) const override {
    if (to.x() > 2.0) return "beyond x 2";
    return std::nullopt;
  }
  std::optional<std::string> checkLanding(double, double, double, double, double) const override {
    if (refuse_vertical) return "too low";
    return std::nullopt;
  }
  std::optional<std::string> checkClimb(double, double, double, double, double) const override {
    if (refuse_vertical) return "too low";
    return std::nullopt;
  }
};

TEST(FlightManager, GuardRefusalsReachTheOperatorAndLeaveTheTargetAlone) {
  Flight f;
  TestGuard guard;
  f.fm.setGuard(&guard);
  f.takeOffToHover();
  const CommandResult r = f.fm.setSetpoint(2.5, 0, 0.8, kPi);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason, "set_setpoint refused: beyond x 2");
  EXPECT_NEAR(f.fm.target().position_world_m.x(), kHover.x(), 1e-9);
  guard.refuse_vertical = true;
  const CommandResult l = f.fm.land();
  EXPECT_FALSE(l.accepted);
  EXPECT_EQ(l.reason, "land refused: too low");
  EXPECT_EQ(f.fm.state(), FlightState::kHovering);
}

TEST(FlightManager, TransitionsNameTheCommandThatMadeThem) {
  Flight f;
  f.takeOffToHover();
  ASSERT_TRUE(f.fm.land().accepted);
  ASSERT_TRUE(f.fm.hold().accepted);
  const auto* hold = f.fm.transitionAt(f.fm.transitionCount() - 1);
  const auto* land = f.fm.transitionAt(f.fm.transitionCount() - 2);
  ASSERT_TRUE(hold && land);
  EXPECT_STREQ(hold->command, "hold");
  EXPECT_STREQ(land->command, "land");
  // The take-off's end was the flight manager's own.
  const auto* reached = f.fm.transitionAt(f.fm.transitionCount() - 3);
  ASSERT_NE(reached, nullptr);
  EXPECT_EQ(reached->to, FlightState::kHovering);
  EXPECT_EQ(reached->command, nullptr);
}

TEST(FlightManager, HoldOnTheFloorDuringATakeOffIsRefused) {
  // A hold before the vehicle leaves the floor would hover there for ever (no take-off
  // timeout once hovering).
  FlightManager fm;
  StateEstimate pose = restingPose();
  armAndTakeOff(fm, pose, 0.8);
  fm.update(kDt, pose, true);
  const CommandResult r = fm.hold();
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("still on the ground"), std::string::npos) << r.reason;
  EXPECT_EQ(fm.state(), FlightState::kTakingOff);
}

TEST(FlightManager, TakeOffAfterAResetWaitsForAFreshSteadyPose) {
  // Poses from before a reset (the simulator's vehicle is put back elsewhere, and frames in
  // flight still show the old place) must not start a take-off.
  FlightManager fm;
  StateEstimate pose = restingPose();
  double t = 0;
  for (; t < 1.0; t += kDt) fm.update(t, pose, true);
  ASSERT_TRUE(fm.emergencyStop().accepted);
  ASSERT_TRUE(fm.reset().accepted);
  ASSERT_TRUE(fm.arm().accepted);
  EXPECT_FALSE(fm.takeOff(0.8).accepted);  // no pose since the reset
  fm.update(t, pose, true);
  t += kDt;
  EXPECT_FALSE(fm.takeOff(0.8).accepted);  // one pose is not steady
  for (; t < 1.4; t += kDt) fm.update(t, pose, true);
  EXPECT_TRUE(fm.takeOff(0.8).accepted);
}

TEST(FlightManager, YawTowardsThePatternFacesItWhereverTheSetpointGoes) {
  FlightManagerConfig c;
  c.yaw_towards_pattern = true;
  Flight f;
  f.fm = FlightManager(c);
  f.fm.setFacePoint(Eigen::Vector2d(0.0, 0.05));
  f.takeOffToHover();
  ASSERT_TRUE(f.fm.setSetpoint(1.6, 0.6, 0.8, 0.0).accepted);  // its yaw is ignored
  f.run(6.0);
  const double facing = std::atan2(0.05 - 0.6, 0.0 - 1.6);
  EXPECT_NEAR(wrapAngle(f.fm.setpoint().yaw_rad - facing), 0.0, 1e-6);
  const Eigen::Vector3d rpy = rollPitchYaw(f.truth().q_world_body.toRotationMatrix());
  EXPECT_NEAR(wrapAngle(rpy.z() - facing), 0.0, degToRad(2.0));
}

TEST(FlightManager, HoldDuringLandingStopsTheDescent) {
  Flight f;
  f.takeOffToHover();
  f.fm.land();
  f.run(1.0);
  ASSERT_TRUE(f.fm.hold().accepted);
  EXPECT_EQ(f.fm.state(), FlightState::kHovering);
  const double z = f.fm.setpoint().position_world_m.z();
  EXPECT_LT(z, kHover.z() - 0.2);
  f.run(3.0);
  EXPECT_NEAR(f.truth().position_world_m.z(), z, 0.03);
}

}  // namespace
}  // namespace pingpose

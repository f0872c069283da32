// The MAVLink vehicle link against the simulated autopilot (SimAutopilot: the built-in
// quadrotor behind real UDP sockets, PX4-like and ArduCopter-like mode rules), in lockstep:
// the hand-over, the refusals, the pilot's take-over, link loss, the forced disarm, signing
// and a flood of garbage. The independent emulator (node-mavlink) checks the same rules in
// test_mavlink_emulator.cpp; the closed-loop accuracy is ClosedLoopMavlink.*.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <termios.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <random>

#include "pingpose/agent/autopilot_modes.hpp"
#include "pingpose/agent/mavlink_vehicle.hpp"
#include "pingpose/agent/runtime.hpp"
#include "pingpose/agent/scenario.hpp"
#include "pingpose/common/ned.hpp"
#include "pingpose/common/transforms.hpp"

namespace pingpose::agent {
namespace {

constexpr const char* kKey = "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f";

std::vector<std::string> mavlinkOverrides(const std::string& autopilot) {
  return {"vehicle=mavlink", "vehicle.mavlink.url=udp-listen:127.0.0.1:0",
          "sim.autopilot.type=" + autopilot, "agent.clock=lockstep"};
}

// A lockstep run with the agent, its MAVLink link and the simulated autopilot.
struct Rig {
  std::unique_ptr<AgentRuntime> rt;
  double t = 0;
  std::uint64_t transitions = 0, events = 0;
  std::vector<std::string> log;  // state changes and vehicle events, in order

  explicit Rig(std::vector<std::string> overrides) {
    auto c = loadAgentConfig(defaultConfigPath(), overrides);
    EXPECT_TRUE(c.ok()) << c.error();
    auto made = AgentRuntime::create(c.value());
    EXPECT_TRUE(made.ok()) << made.error();
    rt = std::move(made).value();
  }
  Agent& agent() { return rt->agent(); }
  SimAutopilot& autopilot() { return *rt->simAutopilot(); }
  MavlinkVehicle& link() { return dynamic_cast<MavlinkVehicle&>(rt->vehicle()); }
  FlightState state() { return agent().flight().state(); }
  void step() {
    ASSERT_TRUE(rt->step(true));
    t += 1.0 / 60.0;
    agent().forEachTransitionSince(
        &transitions, [&](const FlightManager::Transition& tr) { log.push_back(toString(tr)); });
    agent().forEachVehicleEventSince(&events, [&](std::uint64_t, const VehicleEvent& e) {
      log.push_back("vehicle: " + e.text);
    });
  }
  // Steps until pred() or the time limit (simulated seconds); returns pred().
  template <class P>
  bool runUntil(P pred, double limit_s) {
    const double end = t + limit_s;
    while (t < end) {
      if (pred()) return true;
      step();
    }
    return pred();
  }
  void run(double s) {
    runUntil([] { return false; }, s);
  }
  bool logHas(const std::string& text) const {
    for (const auto& l : log)
      if (l.find(text) != std::string::npos) return true;
    return false;
  }
  std::string logText() const {
    std::string out;
    for (const auto& l : log) out += l + "\n";
    return out;
  }
  // Arms and takes off to 0.8 m; true once hovering.
  bool takeOffToHover() {
    run(0.5);
    if (!agent().flight().arm().accepted) return false;
    runUntil([&] { return agent().flight().takeOff(0.8).accepted; }, 6.0);
    return runUntil([&] { return state() == FlightState::kHovering; }, 10.0);
  }
};

TEST(MavlinkUrl, ParsesTheThreeFormsAndNamesWhatIsWrong) {
  std::string e;
  auto s = parseMavlinkUrl("serial:/dev/ttyACM0:921600", &e);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->kind, MavlinkUrl::Kind::kSerial);
  EXPECT_EQ(s->device, "/dev/ttyACM0");
  EXPECT_EQ(s->baud, 921600);
  auto l = parseMavlinkUrl("udp-listen:0.0.0.0:14540", &e);
  ASSERT_TRUE(l);
  EXPECT_EQ(l->kind, MavlinkUrl::Kind::kUdpListen);
  EXPECT_EQ(l->address.port, 14540);
  auto u = parseMavlinkUrl("udp:192.168.1.5:14550", &e);
  ASSERT_TRUE(u);
  EXPECT_EQ(u->kind, MavlinkUrl::Kind::kUdp);
  EXPECT_EQ(u->address.host, "192.168.1.5");
  EXPECT_FALSE(parseMavlinkUrl("serial:/dev/ttyACM0:fast", &e));
  EXPECT_NE(e.find("baud"), std::string::npos) << e;
  EXPECT_FALSE(parseMavlinkUrl("udp:host", &e));
  EXPECT_NE(e.find("HOST:PORT"), std::string::npos) << e;
  EXPECT_FALSE(parseMavlinkUrl("udp:host:0", &e));  // port 0 only for listening
  EXPECT_FALSE(parseMavlinkUrl("tcp:host:5760", &e));
  EXPECT_NE(e.find("serial:DEVICE:BAUD"), std::string::npos) << e;
}

TEST(MavlinkConfig, KeysAreCheckedAndNamed) {
  auto bad_key = loadAgentConfig(defaultConfigPath(), {"vehicle.mavlink.signing_key=abc"});
  ASSERT_FALSE(bad_key.ok());
  EXPECT_NE(bad_key.error().find("vehicle.mavlink.signing_key"), std::string::npos)
      << bad_key.error();
  auto bad_url = loadAgentConfig(defaultConfigPath(), {"vehicle.mavlink.url=usb:1"});
  ASSERT_FALSE(bad_url.ok());
  EXPECT_NE(bad_url.error().find("vehicle.mavlink.url"), std::string::npos) << bad_url.error();
  auto bad_type = loadAgentConfig(defaultConfigPath(), {"vehicle=px4"});
  ASSERT_FALSE(bad_type.ok());
  EXPECT_NE(bad_type.error().find("vehicle.type"), std::string::npos) << bad_type.error();
  auto bad_thrust = loadAgentConfig(defaultConfigPath(), {"vehicle.mavlink.hover_thrust=1.5"});
  ASSERT_FALSE(bad_thrust.ok());
  EXPECT_NE(bad_thrust.error().find("vehicle.mavlink.hover_thrust"), std::string::npos);
  // The short form and the section both set vehicle.type.
  auto short_form = loadAgentConfig(defaultConfigPath(), {"vehicle=none"});
  ASSERT_TRUE(short_form.ok()) << short_form.error();
  EXPECT_EQ(short_form.value().vehicle, "none");
  auto long_form = loadAgentConfig(defaultConfigPath(), {"vehicle.type=mavlink"});
  ASSERT_TRUE(long_form.ok()) << long_form.error();
  EXPECT_EQ(long_form.value().vehicle, "mavlink");
}

TEST(NedFrames, HalfTurnAboutXBetweenWorldAndNed) {
  const Eigen::Vector3d v(1.0, 2.0, 3.0);
  EXPECT_TRUE(worldToNed(v).isApprox(Eigen::Vector3d(1.0, -2.0, -3.0)));
  EXPECT_TRUE(nedToWorld(worldToNed(v)).isApprox(v));
  // Yawed by +0.4 rad in W (counter-clockwise from above) is -0.4 rad in NED (clockwise).
  const Eigen::Matrix3d R_ned = worldBodyToNedFrd(fromRollPitchYaw(0, 0, 0.4));
  EXPECT_NEAR(std::atan2(R_ned(1, 0), R_ned(0, 0)), -0.4, 1e-12);
  // A positive pitch in W/FLU puts the nose down; in NED/FRD nose down is a negative pitch.
  const Eigen::Matrix3d P = worldBodyToNedFrd(fromRollPitchYaw(0, 0.2, 0));
  const Eigen::Vector3d nose_ned = P * Eigen::Vector3d::UnitX();
  EXPECT_GT(nose_ned.z(), 0.1);  // +D: down
  // A positive roll raises the left side: the right wing (+y FRD) goes down (+D).
  const Eigen::Matrix3d Rr = worldBodyToNedFrd(fromRollPitchYaw(0.2, 0, 0));
  EXPECT_GT((Rr * Eigen::Vector3d::UnitY()).z(), 0.1);
  // A compass frame whose north lies at W yaw 0.3: its north is that direction in W, its
  // down W's -Z; with north at 0 it is the half turn.
  const Eigen::Matrix3d Rwn = worldFromNedWithNorthAt(0.3);
  EXPECT_TRUE(
      (Rwn * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d(std::cos(0.3), std::sin(0.3), 0)));
  EXPECT_TRUE((Rwn * Eigen::Vector3d::UnitZ()).isApprox(-Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(worldFromNedWithNorthAt(0.0).isApprox(flipYZ()));
  EXPECT_TRUE(nedFrdToWorldBody(worldBodyToNedFrd(fromRollPitchYaw(0.1, -0.2, 2.0)))
                  .isApprox(fromRollPitchYaw(0.1, -0.2, 2.0)));
}

TEST(AutopilotModes, CustomModesOfPx4AndArduCopter) {
  EXPECT_EQ(controlMode(AutopilotKind::kPx4, MavlinkControl::kAttitude), 6u << 16);
  EXPECT_EQ(modeName(AutopilotKind::kPx4, px4::customMode(4, 6)), "AUTO.LAND");
  EXPECT_EQ(controlMode(AutopilotKind::kArduPilot, MavlinkControl::kAttitude), 20u);
  EXPECT_EQ(controlMode(AutopilotKind::kArduPilot, MavlinkControl::kPosition), 4u);
  EXPECT_EQ(modeName(AutopilotKind::kArduPilot, 20), "GUIDED_NOGPS");
  const SetModeParams p = setModeParams(AutopilotKind::kPx4, px4::customMode(4, 6));
  EXPECT_EQ(customModeFromParams(AutopilotKind::kPx4, p.main, p.sub), px4::customMode(4, 6));
  // PX4 compares the main mode only (OFFBOARD has no sub modes).
  EXPECT_TRUE(inControlMode(AutopilotKind::kPx4, MavlinkControl::kPosition, 6u << 16));
  EXPECT_FALSE(inControlMode(AutopilotKind::kPx4, MavlinkControl::kPosition, 3u << 16));
}

TEST(MavlinkVehicleLink, Px4HandOverStreamsThenOffboardThenArm) {
  Rig rig(mavlinkOverrides("px4"));
  rig.run(0.5);
  EXPECT_TRUE(rig.link().status().connected);
  EXPECT_EQ(rig.link().status().mode, "POSCTL");
  // Take-off before the hand-over is refused with the phase.
  ASSERT_TRUE(rig.agent().flight().arm().accepted);
  rig.step();
  const auto early = rig.agent().flight().takeOff(0.8);
  EXPECT_FALSE(early.accepted);
  EXPECT_NE(early.reason.find("waiting for the autopilot"), std::string::npos) << early.reason;
  ASSERT_TRUE(rig.runUntil([&] { return rig.link().status().phase == EngagePhase::kEngaged; }, 5.0))
      << rig.logText();
  EXPECT_EQ(rig.autopilot().modeName(), "OFFBOARD");
  EXPECT_TRUE(rig.autopilot().armed());
  // Both clocks are simulated time here: TIMESYNC finds them equal within a tick.
  EXPECT_TRUE(rig.link().status().have_timesync);
  EXPECT_LT(std::abs(rig.link().status().clock_offset_us), 17000.0);
  // The mode was asked for only after the stream had run for stream_before_mode_s.
  EXPECT_GE(rig.autopilot().setpointsReceived(), 60u);
  std::string refusal;
  ASSERT_TRUE(rig.runUntil(
      [&] {
        const auto r = rig.agent().flight().takeOff(0.8);
        refusal = r.reason;
        return r.accepted;
      },
      1.0))
      << refusal << "\n"
      << rig.logText();
  ASSERT_TRUE(rig.runUntil([&] { return rig.state() == FlightState::kHovering; }, 10.0));
  rig.run(4.0);
  const auto& truth = rig.rt->sim()->vehicle().state();
  EXPECT_NEAR(truth.position_world_m.z(), 0.8, 0.05);
  // Landing ends disarmed: the flight manager's motors-off is a normal disarm.
  ASSERT_TRUE(rig.agent().flight().land().accepted);
  ASSERT_TRUE(rig.runUntil([&] { return !rig.autopilot().armed(); }, 15.0)) << rig.logText();
  rig.run(0.1);
  EXPECT_EQ(rig.state(), FlightState::kLanded);
  EXPECT_TRUE(rig.logHas("autopilot: Disarmed by external command")) << rig.logText();
  EXPECT_EQ(rig.link().stats().commands_failed, 0u);
}

TEST(MavlinkVehicleLink, ArduPilotGuidedNoGpsHandOver) {
  Rig rig(mavlinkOverrides("ardupilot"));
  ASSERT_TRUE(rig.takeOffToHover()) << rig.logText();
  EXPECT_EQ(rig.autopilot().modeName(), "GUIDED_NOGPS");
  EXPECT_EQ(rig.link().status().mode, "GUIDED_NOGPS");
}

TEST(MavlinkVehicleLink, LostCommandsAreSentAgainAndGivenUpOnWithAReason) {
  Rig rig(mavlinkOverrides("px4"));
  rig.run(1.0);  // past the start-up SET_MESSAGE_INTERVAL commands
  // The mode request is lost twice: the third try gets through and the hand-over completes.
  rig.autopilot().loseNextCommands(2);
  ASSERT_TRUE(rig.agent().flight().arm().accepted);
  ASSERT_TRUE(rig.runUntil([&] { return rig.link().status().phase == EngagePhase::kEngaged; }, 6.0))
      << rig.logText();
  EXPECT_EQ(rig.link().stats().command_retries, 2u);
  EXPECT_EQ(rig.link().stats().commands_failed, 0u);
  ASSERT_TRUE(rig.agent().flight().disarm().accepted);
  ASSERT_TRUE(rig.runUntil([&] { return !rig.autopilot().armed(); }, 3.0)) << rig.logText();
  rig.run(0.5);

  // Every try lost (1 + command_retries): the hand-over ends with the reason.
  rig.autopilot().loseNextCommands(100);
  ASSERT_TRUE(rig.agent().flight().arm().accepted);
  ASSERT_TRUE(rig.runUntil([&] { return rig.state() == FlightState::kIdle; }, 8.0))
      << rig.logText();
  const std::string why = rig.agent().flight().lastTransitionReason();
  EXPECT_NE(why.find("no COMMAND_ACK after 4 tries"), std::string::npos) << why;
  EXPECT_EQ(rig.link().status().phase, EngagePhase::kIdle);
}

TEST(MavlinkVehicleLink, ArmRefusedByTheAutopilotGivesItsReason) {
  auto o = mavlinkOverrides("px4");
  o.push_back("sim.autopilot.refuse_arm_reason='Preflight Fail: Accel uncalibrated'");
  Rig rig(o);
  rig.run(0.5);
  ASSERT_TRUE(rig.agent().flight().arm().accepted);
  ASSERT_TRUE(rig.runUntil([&] { return rig.state() == FlightState::kIdle; }, 6.0))
      << rig.logText();
  const std::string why = rig.agent().flight().lastTransitionReason();
  EXPECT_NE(why.find("refused to arm"), std::string::npos) << why;
  EXPECT_NE(why.find("Preflight Fail: Accel uncalibrated"), std::string::npos) << why;
  EXPECT_FALSE(rig.autopilot().armed());
  EXPECT_EQ(rig.link().status().phase, EngagePhase::kIdle);
}

TEST(MavlinkVehicleLink, OffboardRequestedTooEarlyIsRefusedByPx4Rules) {
  auto o = mavlinkOverrides("px4");
  o.push_back("vehicle.mavlink.stream_before_mode_s=0");
  Rig rig(o);
  rig.run(0.5);
  ASSERT_TRUE(rig.agent().flight().arm().accepted);
  ASSERT_TRUE(rig.runUntil([&] { return rig.state() == FlightState::kIdle; }, 6.0))
      << rig.logText();
  const std::string why = rig.agent().flight().lastTransitionReason();
  EXPECT_NE(why.find("refused OFFBOARD"), std::string::npos) << why;
  EXPECT_NE(why.find("no offboard signal"), std::string::npos) << why;
  EXPECT_EQ(rig.autopilot().modeName(), "POSCTL");
}

TEST(MavlinkVehicleLink, PilotTakeOverStopsCommandingAndNeverSwitchesBack) {
  Rig rig(mavlinkOverrides("px4"));
  ASSERT_TRUE(rig.takeOffToHover()) << rig.logText();
  rig.autopilot().pilotSelectsMode(px4::customMode(px4::kMainPosctl));
  ASSERT_TRUE(rig.runUntil([&] { return rig.state() == FlightState::kIdle; }, 3.0))
      << rig.logText();
  EXPECT_NE(std::string(rig.agent().flight().lastTransitionReason()).find("pilot took over"),
            std::string::npos);
  EXPECT_TRUE(rig.logHas("for POSCTL")) << rig.logText();
  const std::uint64_t setpoints = rig.autopilot().setpointsReceived();
  rig.run(3.0);
  EXPECT_EQ(rig.autopilot().setpointsReceived(), setpoints);  // no more commanding
  EXPECT_EQ(rig.autopilot().modeName(), "POSCTL");            // not switched back
  EXPECT_TRUE(rig.autopilot().armed());                       // and not disarmed in the air
}

TEST(MavlinkVehicleLink, HeartbeatLossLandsAndRefusesArming) {
  Rig rig(mavlinkOverrides("px4"));
  ASSERT_TRUE(rig.takeOffToHover()) << rig.logText();
  rig.autopilot().setMuted(true);
  ASSERT_TRUE(rig.runUntil([&] { return rig.state() == FlightState::kLanding; }, 3.0))
      << rig.logText();
  EXPECT_TRUE(rig.logHas("autopilot link lost")) << rig.logText();
  EXPECT_NE(std::string(rig.agent().flight().lastTransitionReason()).find("autopilot link lost"),
            std::string::npos);
  // The set-points keep reaching it: the landing is flown and touches down.
  ASSERT_TRUE(rig.runUntil([&] { return rig.state() == FlightState::kLanded; }, 15.0))
      << rig.logText();
  const auto arm = rig.agent().flight().arm();
  EXPECT_FALSE(arm.accepted);
  EXPECT_NE(arm.reason.find("autopilot link is lost"), std::string::npos) << arm.reason;
  rig.autopilot().setMuted(false);
  ASSERT_TRUE(rig.runUntil([&] { return rig.link().status().connected; }, 2.0));
  EXPECT_TRUE(rig.logHas("autopilot link back")) << rig.logText();
}

TEST(MavlinkVehicleLink, PoseLossInPositionControlHandsTheLandingToTheAutopilot) {
  auto o = mavlinkOverrides("px4");
  o.push_back("vehicle.mavlink.control=position");
  Rig rig(o);
  ASSERT_TRUE(rig.takeOffToHover()) << rig.logText();
  rig.rt->sim()->setPatternHidden(true);
  ASSERT_TRUE(rig.runUntil([&] { return rig.autopilot().modeName() == "AUTO.LAND"; }, 3.0))
      << rig.logText();
  rig.step();  // the link's event of that tick
  EXPECT_TRUE(rig.logHas("the autopilot lands on its own")) << rig.logText();
  ASSERT_TRUE(rig.runUntil([&] { return rig.rt->sim()->vehicle().state().on_ground; }, 10.0));
  // The mode change was the link's own request, not a take-over.
  EXPECT_FALSE(rig.logHas("pilot took over")) << rig.logText();
  EXPECT_FALSE(rig.rt->sim()->vehicle().state().crashed);
}

TEST(MavlinkVehicleLink, EmergencyStopIsAForcedDisarmInTheAir) {
  Rig rig(mavlinkOverrides("px4"));
  ASSERT_TRUE(rig.takeOffToHover()) << rig.logText();
  ASSERT_TRUE(rig.agent().flight().emergencyStop().accepted);
  ASSERT_TRUE(rig.runUntil([&] { return !rig.autopilot().armed(); }, 1.0)) << rig.logText();
  rig.run(0.1);
  EXPECT_TRUE(rig.logHas("Disarmed by force")) << rig.logText();
}

TEST(MavlinkVehicleLink, SignedLinkFliesAndAnUnsignedAutopilotIsNotHeard) {
  auto o = mavlinkOverrides("px4");
  o.push_back(std::string("vehicle.mavlink.signing_key=") + kKey);
  Rig rig(o);
  ASSERT_TRUE(rig.takeOffToHover()) << rig.logText();
  EXPECT_GT(rig.link().parserStats().frames_ok, 100u);
  EXPECT_EQ(rig.link().parserStats().bad_signatures, 0u);

  // The agent signs and requires signatures; this autopilot does not sign.
  auto c = loadAgentConfig(defaultConfigPath(), o);
  ASSERT_TRUE(c.ok());
  auto unsigned_link = MavlinkVehicle::open(c.value().mavlink, 0.57);
  ASSERT_TRUE(unsigned_link.ok()) << unsigned_link.error();
  SimWorld world(c.value(), c.value().sim);
  SimAutopilotOptions ao;
  auto ap = SimAutopilot::open(&world, ao, unsigned_link.value()->transport().localPort());
  ASSERT_TRUE(ap.ok()) << ap.error();
  for (int i = 0; i < 120; ++i) {
    unsigned_link.value()->poll(static_cast<std::uint64_t>(i) * 16667);
    unsigned_link.value()->send(VehicleCommand{}, static_cast<std::uint64_t>(i) * 16667);
    ap.value()->pump();
  }
  EXPECT_FALSE(unsigned_link.value()->status().ever_connected);
  EXPECT_GT(unsigned_link.value()->parserStats().unsigned_rejected, 50u);
  EXPECT_NE(unsigned_link.value()->armRefusal().find("no heartbeat"), std::string::npos);
}

TEST(MavlinkVehicleLink, GarbageFloodOnTheUdpPortNeitherCrashesNorStallsTheLink) {
  Rig rig(mavlinkOverrides("px4"));
  const std::uint16_t port = rig.link().transport().localPort();
  ASSERT_NE(port, 0);
  boost::asio::io_context io;
  boost::asio::ip::udp::socket sock(io, boost::asio::ip::udp::v4());
  const boost::asio::ip::udp::endpoint to(boost::asio::ip::make_address("127.0.0.1"), port);
  std::mt19937 rng(7);
  std::vector<std::uint8_t> junk(1200);
  auto flood = [&](int datagrams) {
    for (int i = 0; i < datagrams; ++i) {
      for (auto& b : junk) b = static_cast<std::uint8_t>(rng());
      // Some start like frames (v2 / v1 magic, plausible lengths), most are noise.
      if (i % 3 == 0) {
        junk[0] = i % 2 ? 0xFD : 0xFE;
        junk[1] = static_cast<std::uint8_t>(rng() % 64);
      }
      const std::size_t n = 1 + rng() % junk.size();
      boost::system::error_code ec;
      sock.send_to(boost::asio::buffer(junk.data(), n), to, 0, ec);
    }
  };
  flood(300);
  // The flood may have cost the first heartbeat (a full socket buffer drops it); the next
  // one gets through.
  ASSERT_TRUE(rig.runUntil([&] { return rig.link().status().connected; }, 2.5));
  const bool hovering = rig.takeOffToHover();
  const auto& ps0 = rig.link().parserStats();
  ASSERT_TRUE(hovering) << rig.logText() << " ok " << ps0.frames_ok << " crc " << ps0.crc_errors
                        << " unknown " << ps0.unknown_ids << " dropped " << ps0.bytes_dropped
                        << " in " << rig.link().transport().stats().bytes_in;
  for (int k = 0; k < 30; ++k) {
    flood(50);
    rig.step();
  }
  EXPECT_EQ(rig.state(), FlightState::kHovering);
  const auto& ps = rig.link().parserStats();
  EXPECT_GT(ps.crc_errors + ps.unknown_ids + ps.bytes_dropped, 100u);
  EXPECT_EQ(rig.link().status().phase, EngagePhase::kEngaged);
}

// The serial transport on a pseudo-terminal (a real tty as the kernel presents a USB or UART
// adapter): frames amid garbage, split at odd places, in both directions.
TEST(MavlinkSerial, FramesAmidGarbageOverAPseudoTerminal) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  termios raw{};
  ASSERT_EQ(::tcgetattr(master, &raw), 0);
  ::cfmakeraw(&raw);
  ASSERT_EQ(::tcsetattr(master, TCSANOW, &raw), 0);
  const std::string slave = ::ptsname(master);

  MavlinkOptions o;
  o.url = "serial:" + slave + ":921600";
  auto link = MavlinkVehicle::open(o, 0.57);
  ASSERT_TRUE(link.ok()) << link.error();

  mavlink::Encoder autopilot(1, 1);
  mavlink::Heartbeat hb;
  hb.type = 2;
  hb.autopilot = 12;  // PX4
  hb.base_mode = 1;
  hb.custom_mode = px4::customMode(px4::kMainPosctl);
  std::vector<std::uint8_t> bytes = {0x00, 0xFD, 0x09, 0x55,
                                     0xFE, 0x10, 0x42};  // junk, false magics
  autopilot.encode(hb, 0, &bytes);
  bytes.insert(bytes.end(), {0xFD, 0x01, 0x00});  // a frame cut off
  autopilot.encode(hb, 0, &bytes);
  // Written in uneven pieces, as a UART delivers them.
  std::size_t at = 0;
  for (std::size_t piece = 3; at < bytes.size(); piece = piece % 7 + 2) {
    const std::size_t n = std::min(piece, bytes.size() - at);
    ASSERT_EQ(::write(master, bytes.data() + at, n), static_cast<ssize_t>(n));
    at += n;
    link.value()->poll(1000 * at);
  }
  for (int i = 0; i < 50 && !link.value()->status().connected; ++i) {
    ::usleep(2000);  // the tty layer hands the bytes over asynchronously
    link.value()->poll(100000);
  }
  EXPECT_TRUE(link.value()->status().connected);
  EXPECT_EQ(link.value()->status().kind, AutopilotKind::kPx4);
  EXPECT_EQ(link.value()->status().mode, "POSCTL");

  // The link's own heartbeat reaches the other end of the line.
  link.value()->send(VehicleCommand{}, 200000);
  link.value()->poll(200000);  // runs the queued write
  mavlink::Parser parser;
  bool heard = false;
  std::array<std::uint8_t, 512> buf{};
  ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  for (int i = 0; i < 50 && !heard; ++i) {
    const auto n = ::read(master, buf.data(), buf.size());
    if (n > 0)
      parser.feed(std::span<const std::uint8_t>(buf.data(), static_cast<std::size_t>(n)), 0,
                  [&](const mavlink::Packet& p) {
                    if (auto h = mavlink::decode<mavlink::Heartbeat>(p))
                      heard = heard || (h->type == 18 && p.component_id == 191);
                  });
    else
      ::usleep(2000);
    link.value()->poll(200000);
  }
  EXPECT_TRUE(heard);
  ::close(master);
}

// The closed loop over MAVLink, paper-hover as in the paper's Table 2/3 (shortened here; the
// 10 x 60 s figures, PX4 and ArduPilot in both control modes, are in docs/closed-loop.md): one
// autopilot per control mode here, PX4 position control flies in MavlinkEmulator.* and in
// PoseLossInPositionControl... above.
ScenarioReport mavlinkHover(const std::string& autopilot, const std::string& control) {
  auto o = mavlinkOverrides(autopilot);
  o.push_back("vehicle.mavlink.control=" + control);
  auto c = loadAgentConfig(defaultConfigPath(), o);
  EXPECT_TRUE(c.ok()) << c.error();
  ScenarioOptions so;
  so.scenario = Scenario::kPaperHover;
  so.flights = 1;
  so.hover_s = 12;
  so.seed = 1;
  auto r = runScenario(c.value(), so);
  EXPECT_TRUE(r.ok()) << r.error();
  return r.value();
}

void expectWithinPaperTargets(const ScenarioReport& r) {
  EXPECT_EQ(r.completed, 1);
  EXPECT_EQ(r.crashes, 0);
  EXPECT_LE(r.hover[0].mean, 0.05);
  EXPECT_LE(r.hover[1].mean, 0.05);
  EXPECT_LE(r.hover[2].mean, 0.02);
  EXPECT_LE(r.hover[3].mean, degToRad(2.0));
  EXPECT_LE(r.landing[0].mean, 0.05);
  EXPECT_LE(r.landing[1].mean, 0.05);
}

TEST(ClosedLoopMavlink, Px4AttitudeControlHoversWithinThePaperTargets) {
  expectWithinPaperTargets(mavlinkHover("px4", "attitude"));
}

TEST(ClosedLoopMavlink, ArduPilotPositionControlHoversWithinThePaperTargets) {
  expectWithinPaperTargets(mavlinkHover("ardupilot", "position"));
}

}  // namespace
}  // namespace pingpose::agent

// The agent's MAVLink link against an autopilot emulator written on node-mavlink
// (scripts/mavlink-check/emulator.mjs, docs/mavlink-emulator.md), an implementation of the
// protocol and of PX4's and ArduPilot's documented mode rules that shares no code with the
// agent. The emulator flies its own rigid body; the agent's rendered camera follows the pose
// it reports (sim.autopilot.type none), so the agent flies it from the images as it would a
// real vehicle. Real time on both sides (the emulator keeps wall-clock rules): the checks are
// on outcomes and reasons, with generous time limits, not on exact figures.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>

#include "pingpose/agent/mavlink_vehicle.hpp"
#include "pingpose/agent/runtime.hpp"

namespace pingpose::agent {
namespace {

// The emulator as a child process: JSON lines on its stdin (control) and stdout (events).
class Emulator {
 public:
  Emulator(const std::string& autopilot, std::uint16_t agent_port,
           std::vector<std::string> extra = {}) {
    int in[2], out[2];
    if (::pipe(in) != 0 || ::pipe(out) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(in[0], 0);
      ::dup2(out[1], 1);
      ::close(in[1]);
      ::close(out[0]);
      const std::string script = std::string(PINGPOSE_MAVLINK_CHECK_DIR) + "/emulator.mjs";
      const std::string agent = "127.0.0.1:" + std::to_string(agent_port);
      std::vector<std::string> args = {"node",    script, "--autopilot", autopilot,
                                       "--agent", agent,  "--listen",    "127.0.0.1:0"};
      for (auto& e : extra) args.push_back(e);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execvp("node", argv.data());
      ::_exit(127);
    }
    ::close(in[0]);
    ::close(out[1]);
    stdin_ = in[1];
    stdout_ = out[0];
    ::fcntl(stdout_, F_SETFL, ::fcntl(stdout_, F_GETFL) | O_NONBLOCK);
  }
  ~Emulator() {
    if (pid_ <= 0) return;
    control(R"({"cmd":"quit"})");
    ::close(stdin_);
    int status = 0;
    for (int i = 0; i < 200 && ::waitpid(pid_, &status, WNOHANG) == 0; ++i) ::usleep(10000);
    if (::waitpid(pid_, &status, WNOHANG) == 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status, 0);
    }
    ::close(stdout_);
  }
  bool started() const { return pid_ > 0; }
  void control(const std::string& json) {
    const std::string line = json + "\n";
    [[maybe_unused]] const auto n = ::write(stdin_, line.data(), line.size());
  }
  // Reads what the emulator printed so far.
  void drain() {
    char buf[4096];
    for (;;) {
      const auto n = ::read(stdout_, buf, sizeof buf);
      if (n <= 0) break;
      output_.append(buf, static_cast<std::size_t>(n));
    }
  }
  bool printed(const std::string& text) {
    drain();
    return output_.find(text) != std::string::npos;
  }
  const std::string& output() {
    drain();
    return output_;
  }

 private:
  pid_t pid_ = -1;
  int stdin_ = -1, stdout_ = -1;
  std::string output_;
};

bool haveNodeMavlink() {
  const std::string cmd = "bash '" + std::string(PINGPOSE_MAVLINK_CHECK_DIR) +
                          "/install.sh' > /dev/null 2>&1 && command -v node > /dev/null";
  return std::system(cmd.c_str()) == 0;
}

struct LiveAgent {
  std::unique_ptr<AgentRuntime> rt;
  std::unique_ptr<Emulator> emu;
  std::uint64_t transitions = 0, events = 0;
  std::string log;

  LiveAgent(const std::string& autopilot, std::vector<std::string> emulator_args = {},
            const std::string& control = "attitude") {
    auto c = loadAgentConfig(
        defaultConfigPath(),
        {"vehicle=mavlink", "vehicle.mavlink.url=udp-listen:127.0.0.1:0", "sim.autopilot.type=none",
         "agent.clock=realtime", "vehicle.mavlink.autopilot=" + autopilot,
         "vehicle.mavlink.control=" + control,
         // The followed pose is one per frame: motion blur would render it several times.
         "sim.render.motion_blur_samples=1",
         // The emulator's north: W's +X in position control (its estimator then takes the
         // vision frame as is, as EKF2 fusing vision yaw), else the heading it boots with
         // faces the pattern (yaw pi), an autopilot frame turned half a turn from W's.
         "sim.autopilot.heading_offset_rad=" +
             std::string(control == "position" ? "0" : "3.141592653589793")});
    EXPECT_TRUE(c.ok()) << c.error();
    auto made = AgentRuntime::create(c.value());
    EXPECT_TRUE(made.ok()) << made.error();
    rt = std::move(made).value();
    const auto& link = dynamic_cast<MavlinkVehicle&>(rt->vehicle());
    emu = std::make_unique<Emulator>(autopilot, link.transport().localPort(),
                                     std::move(emulator_args));
  }
  Agent& agent() { return rt->agent(); }
  FlightState state() { return agent().flight().state(); }
  const MavlinkVehicle& link() { return dynamic_cast<MavlinkVehicle&>(rt->vehicle()); }
  void step() {
    ASSERT_TRUE(rt->step(true));
    agent().forEachTransitionSince(
        &transitions, [&](const FlightManager::Transition& tr) { log += toString(tr) + "\n"; });
    agent().forEachVehicleEventSince(
        &events, [&](std::uint64_t, const VehicleEvent& e) { log += "vehicle: " + e.text + "\n"; });
  }
  // Steps (real time) until pred() or limit_s of wall time.
  template <class P>
  bool runUntil(P pred, double limit_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
    while (std::chrono::steady_clock::now() < end) {
      if (pred()) return true;
      step();
    }
    return pred();
  }
  void run(double s) {
    runUntil([] { return false; }, s);
  }
  std::string dump() { return "agent:\n" + log + "emulator:\n" + emu->output(); }
  // Arms, and takes off to 0.8 m once the autopilot is handed over; true once hovering.
  bool flyToHover() {
    if (!runUntil([&] { return link().status().connected; }, 5.0)) return false;
    run(0.5);
    if (!agent().flight().arm().accepted) return false;
    if (!runUntil([&] { return agent().flight().takeOff(0.8).accepted; }, 8.0)) return false;
    return runUntil([&] { return state() == FlightState::kHovering; }, 12.0);
  }
};

class MavlinkEmulator : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!haveNodeMavlink()) GTEST_SKIP() << "node / node-mavlink not installable here";
  }
};

TEST_F(MavlinkEmulator, Px4ArmOffboardTakeOffHoverLand) {
  LiveAgent a("px4");
  ASSERT_TRUE(a.emu->started());
  ASSERT_TRUE(a.flyToHover()) << a.dump();
  EXPECT_TRUE(a.emu->printed(R"("mode":"OFFBOARD")")) << a.dump();
  a.run(3.0);
  EXPECT_EQ(a.state(), FlightState::kHovering) << a.dump();
  const auto T = a.agent().last().T_world_body_filtered;
  EXPECT_NEAR(T.translation().z(), 0.8, 0.1) << a.dump();
  ASSERT_TRUE(a.agent().flight().land().accepted);
  ASSERT_TRUE(a.runUntil([&] { return a.state() == FlightState::kLanded; }, 12.0)) << a.dump();
  // Disarmed: at once, or after the autopilot's land detector agreed (a refused disarm is
  // asked again while zero-thrust set-points stream).
  ASSERT_TRUE(a.runUntil([&] { return a.emu->printed(R"("event":"disarmed")"); }, 6.0)) << a.dump();
  EXPECT_FALSE(a.emu->printed(R"("what":"arm")")) << a.dump();
  EXPECT_FALSE(a.emu->printed(R"("what":"mode")")) << a.dump();
}

TEST_F(MavlinkEmulator, Px4PositionControlOnTheAgentsVisionPose) {
  // ODOMETRY into the emulator's estimator, SET_POSITION_TARGET_LOCAL_NED from the flight
  // manager's set-point; PX4 grants OFFBOARD position control only with a fresh vision pose.
  LiveAgent a("px4", {"--initial-yaw-deg", "180"}, "position");
  ASSERT_TRUE(a.emu->started());
  ASSERT_TRUE(a.flyToHover()) << a.dump();
  EXPECT_TRUE(a.emu->printed(R"("event":"position_estimate")")) << a.dump();
  a.run(3.0);
  EXPECT_EQ(a.state(), FlightState::kHovering) << a.dump();
  EXPECT_NEAR(a.agent().last().T_world_body_filtered.translation().z(), 0.8, 0.1) << a.dump();
  EXPECT_GT(a.link().stats().vision_out, 200u);
  // The emulator's clock starts at its own start, after the agent's: TIMESYNC measured a
  // negative offset of a few seconds at most, over a loopback round trip.
  ASSERT_TRUE(a.link().status().have_timesync);
  EXPECT_LT(a.link().status().clock_offset_us, 0.0);
  EXPECT_GT(a.link().status().clock_offset_us, -5e6);
  EXPECT_LT(a.link().status().timesync_rtt_us, 50000.0);
  ASSERT_TRUE(a.agent().flight().land().accepted);
  ASSERT_TRUE(a.runUntil([&] { return a.state() == FlightState::kLanded; }, 15.0)) << a.dump();
}

TEST_F(MavlinkEmulator, ArduPilotGuidedNoGpsTakeOffHoverLand) {
  // The agent's thrust is thrust: GUID_OPTIONS bit 3 (docs/hardware.md).
  LiveAgent a("ardupilot", {"--guid-options", "8"});
  ASSERT_TRUE(a.emu->started());
  ASSERT_TRUE(a.flyToHover()) << a.dump();
  EXPECT_TRUE(a.emu->printed(R"("mode":"GUIDED_NOGPS")")) << a.dump();
  a.run(2.0);
  EXPECT_EQ(a.state(), FlightState::kHovering) << a.dump();
  ASSERT_TRUE(a.agent().flight().land().accepted);
  ASSERT_TRUE(a.runUntil([&] { return a.state() == FlightState::kLanded; }, 12.0)) << a.dump();
}

TEST_F(MavlinkEmulator, Px4RefusesToArmAndTheAgentSaysWhy) {
  LiveAgent a("px4");
  ASSERT_TRUE(a.emu->started());
  ASSERT_TRUE(a.runUntil([&] { return a.link().status().connected; }, 5.0)) << a.dump();
  a.emu->control(R"({"cmd":"refuse_arm","reason":"Preflight Fail: Accel Sensor 0 missing"})");
  ASSERT_TRUE(a.runUntil([&] { return a.emu->printed(R"("event":"control")"); }, 3.0));
  ASSERT_TRUE(a.agent().flight().arm().accepted);
  ASSERT_TRUE(a.runUntil([&] { return a.state() == FlightState::kIdle; }, 8.0)) << a.dump();
  const std::string why = a.agent().flight().lastTransitionReason();
  EXPECT_NE(why.find("refused to arm"), std::string::npos) << why;
  EXPECT_NE(why.find("Accel Sensor 0 missing"), std::string::npos) << a.dump();
}

TEST_F(MavlinkEmulator, Px4PilotTakeOverIsReportedAndNotUndone) {
  LiveAgent a("px4");
  ASSERT_TRUE(a.emu->started());
  ASSERT_TRUE(a.flyToHover()) << a.dump();
  a.emu->control(R"({"cmd":"pilot_mode","mode":"POSCTL"})");
  ASSERT_TRUE(a.runUntil([&] { return a.state() == FlightState::kIdle; }, 4.0)) << a.dump();
  EXPECT_NE(std::string(a.agent().flight().lastTransitionReason()).find("pilot took over"),
            std::string::npos)
      << a.dump();
  a.run(2.0);
  // The emulator saw no mode request after the pilot's switch, and no disarm.
  const std::string out = a.emu->output();
  const auto pilot = out.find(R"("reason":"pilot")");
  ASSERT_NE(pilot, std::string::npos) << a.dump();
  EXPECT_EQ(out.find(R"("mode":"OFFBOARD")", pilot), std::string::npos) << a.dump();
  EXPECT_EQ(out.find(R"("event":"disarmed")", pilot), std::string::npos) << a.dump();
}

TEST_F(MavlinkEmulator, Px4OffboardLossWhenTheAgentStopsIsTheAutopilotsFailsafe) {
  // The link lost the other way: the emulator goes silent; the agent lands, and the
  // emulator, still hearing the set-points, stays in OFFBOARD.
  LiveAgent a("px4");
  ASSERT_TRUE(a.emu->started());
  ASSERT_TRUE(a.flyToHover()) << a.dump();
  a.emu->control(R"({"cmd":"mute_heartbeat","seconds":3})");
  ASSERT_TRUE(a.runUntil([&] { return a.state() == FlightState::kLanding; }, 4.0)) << a.dump();
  EXPECT_NE(a.log.find("autopilot link lost"), std::string::npos) << a.dump();
  ASSERT_TRUE(a.runUntil([&] { return a.link().status().connected; }, 5.0)) << a.dump();
  EXPECT_EQ(a.emu->output().find("setpoint_stream_lost"), std::string::npos) << a.dump();
}

}  // namespace
}  // namespace pingpose::agent

// pingpose-ctl as a process against an AgentLink running in this binary (on its own thread,
// joined before the vehicle is inspected).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <thread>

#include "link_fixture.hpp"
#include "test_helpers.hpp"

namespace pingpose::protocol {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr std::uint64_t kSession = 0x0123456789ABCDEFull;

struct RunResult {
  int exit_code = -1;
  std::string out, err;
  double seconds = 0;  // wall time of the run
};

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// The MiniVehicle, plus what the tests check of the commands' arguments, and reset.
class CtlVehicle final : public CommandHandler {
 public:
  explicit CtlVehicle(test::MiniVehicle& v) : v_(v) {}
  Ack handle(const Command& c, const Sender& sender) override {
    if (auto* sp = std::get_if<SetSetpointCmd>(&c.body)) setpoint = *sp;
    if (auto* g = std::get_if<SetGainsCmd>(&c.body)) gains = *g;
    if (c.kind() == CommandKind::kReset) {
      ++v_.executed[CommandKind::kReset];
      if (v_.state != FlightState::kFailsafe && v_.state != FlightState::kEmergencyStopped &&
          v_.state != FlightState::kIdle)
        return Ack::rejected("reset: motors on");
      v_.state = FlightState::kIdle;
      return Ack::accepted("reset: idle");
    }
    return v_.handle(c, sender);
  }
  std::string configYaml() override { return v_.configYaml(); }
  std::optional<SetSetpointCmd> setpoint;
  std::optional<SetGainsCmd> gains;

 private:
  test::MiniVehicle& v_;
};

// An agent of its own on its own thread, signing with `key`.
struct OtherAgent {
  explicit OtherAgent(const Key& key) : handler(vehicle) {
    AgentLinkConfig cfg;
    cfg.listen_host = "127.0.0.1";
    cfg.listen_port = 0;
    link = std::make_unique<AgentLink>(io, cfg, key, handler);
    EXPECT_FALSE(link->open());
    thread = std::thread([this] {
      while (!stop) {
        io.run_for(std::chrono::milliseconds(5));
        if (io.stopped()) io.restart();
      }
    });
  }
  ~OtherAgent() {
    stop = true;
    thread.join();
  }
  boost::asio::io_context io;
  test::MiniVehicle vehicle;
  CtlVehicle handler;
  std::unique_ptr<AgentLink> link;
  std::atomic<bool> stop{false};
  std::thread thread;
};

// A UDP port on loopback with nothing listening on it (bound once, then closed).
std::uint16_t closedPort() {
  boost::asio::io_context io;
  boost::asio::ip::udp::socket s(io, Endpoint(boost::asio::ip::make_address("127.0.0.1"), 0));
  const std::uint16_t port = s.local_endpoint().port();
  s.close();
  return port;
}

// A child process with stdout and stderr in files (for signals: popen's shell would get them).
struct Child {
  pid_t pid = -1;
  std::string out_path, err_path;
  std::string out() const { return readFile(out_path); }
  std::string err() const { return readFile(err_path); }
  // The exit status, or nullopt if it has not exited within `limit` (then it is killed).
  std::optional<int> wait(std::chrono::milliseconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    int status = 0;
    while (::waitpid(pid, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        return std::nullopt;
      }
      std::this_thread::sleep_for(10ms);
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
};

Child spawn(std::vector<std::string> args, const fs::path& dir) {
  Child c;
  c.out_path = (dir / "child.out").string();
  c.err_path = (dir / "child.err").string();
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, c.out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_addopen(&fa, 2, c.err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  EXPECT_EQ(posix_spawn(&c.pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  return c;
}

class CtlTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("pingpose_ctl_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    key_path_ = (dir_ / "link.key").string();
    {
      std::ofstream(key_path_, std::ios::binary)
          .write(reinterpret_cast<const char*>(test::exampleKey().data()), kKeyBytes);
    }
    ::chmod(key_path_.c_str(), 0600);

    AgentLinkConfig cfg;
    cfg.listen_host = "127.0.0.1";
    cfg.listen_port = 0;
    cfg.session_id = kSession;
    cfg.link_timeout_s = 1.0;  // linkAlive() falls within 1 s of a ground station's silence
    agent_ = std::make_unique<AgentLink>(io_, cfg, test::exampleKey(), handler_);
    vehicle_.link = agent_.get();
    ASSERT_FALSE(agent_->open());
    thread_ = std::thread([this] {
      auto next_frame = std::chrono::steady_clock::now();
      std::uint64_t t_us = 0, frame = 0;
      bool alive = false;
      while (!stop_) {
        io_.run_for(std::chrono::milliseconds(2));
        if (io_.stopped()) io_.restart();
        if (std::chrono::steady_clock::now() >= next_frame) {
          next_frame += std::chrono::microseconds(16667);
          t_us += 16667;
          vehicle_.step(1.0 / 60);
          agent_->sendState(vehicle_.telemetry(t_us));
          if (frame++ % 60 == 0) {  // 1 Hz, as the agent
            Heartbeat hb;
            hb.flight_state = vehicle_.state;
            agent_->sendHeartbeat(hb);
            if (with_autopilot_) {  // as the agent: just before the counters
              AutopilotStatus a = test::sampleAutopilot();
              a.time_us = t_us;
              agent_->sendAutopilotStatus(a);
            }
            agent_->sendLinkStats(t_us);
          }
          const bool now_alive = agent_->linkAlive();
          if (now_alive && !alive) ++link_ups_;
          alive = now_alive;
        }
      }
    });
  }
  void TearDown() override {
    stopAgent();
    fs::remove_all(dir_);
  }
  void stopAgent() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

  // pingpose-ctl with the arguments (shell words), stdin from `input`.
  RunResult run(const std::string& args, bool with_agent = true, const std::string& key = {},
                const std::string& input = {}) {
    const std::string err_file = (dir_ / "stderr.txt").string();
    const std::string in_file = (dir_ / "stdin.txt").string();
    std::ofstream(in_file, std::ios::trunc) << input;
    std::string cmd =
        std::string(PINGPOSE_CTL_PATH) + " --key '" + (key.empty() ? key_path_ : key) + "'";
    if (with_agent) cmd += " --agent 127.0.0.1:" + std::to_string(agent_->localPort());
    cmd += " " + args + " 2>" + err_file + " <" + in_file;
    RunResult r;
    const auto start = std::chrono::steady_clock::now();
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    const int status = ::pclose(p);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.err = readFile(err_file);
    return r;
  }
  std::string agentAddress() const { return "127.0.0.1:" + std::to_string(agent_->localPort()); }

  fs::path dir_;
  std::string key_path_;
  boost::asio::io_context io_;
  test::MiniVehicle vehicle_;
  CtlVehicle handler_{vehicle_};
  std::unique_ptr<AgentLink> agent_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<int> link_ups_{0};  // times the agent's linkAlive() went from false to true
  std::atomic<bool> with_autopilot_{false};  // the vehicle has an autopilot (MAVLink)
};

TEST_F(CtlTest, AcceptedCommandsExitZeroAndRejectedOnesExitOneWithTheReason) {
  auto r = run("arm");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("accepted"), std::string::npos) << r.out;
  r = run("take-off 0.8");
  EXPECT_EQ(r.exit_code, 0) << r.err;  // in_progress counts as taken
  EXPECT_NE(r.out.find("in_progress"), std::string::npos) << r.out;
  r = run("setpoint 1.6 0 9 3.14");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("z_m"), std::string::npos) << r.err;
  r = run("arm");  // the state machine refuses: already flying
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("arm: vehicle is"), std::string::npos) << r.err;
  r = run("--json gains roll 0.5 0.01 0.2");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"status\":\"accepted\""), std::string::npos) << r.out;
  r = run("estop");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  stopAgent();
  EXPECT_EQ(vehicle_.executed[CommandKind::kArm], 2);
  EXPECT_EQ(vehicle_.executed[CommandKind::kTakeOff], 1);
  EXPECT_EQ(vehicle_.executed[CommandKind::kSetGains], 1);
  EXPECT_EQ(vehicle_.executed.count(CommandKind::kSetSetpoint), 0u);
  EXPECT_EQ(vehicle_.state, FlightState::kFailsafe);
}

TEST_F(CtlTest, BadArgumentsExitTwo) {
  for (const char* args : {"", "take-off", "take-off high", "setpoint 1 2", "frobnicate",
                           "gains elevator 1 2 3", "--agent nowhere arm"}) {
    const auto r = run(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_FALSE(r.err.empty()) << args;
  }
  stopAgent();
  EXPECT_TRUE(vehicle_.executed.empty());
}

TEST_F(CtlTest, NoAgentMeansTimeoutExitTwo) {
  // A bound socket that never answers.
  boost::asio::io_context io;
  boost::asio::ip::udp::socket silent(io, Endpoint(boost::asio::ip::make_address("127.0.0.1"), 0));
  const std::string addr = "127.0.0.1:" + std::to_string(silent.local_endpoint().port());
  const auto r = run("--agent " + addr + " arm", false);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no acknowledgement"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no answer from " + addr), std::string::npos) << r.err;
}

TEST_F(CtlTest, NothingListeningIsToldApartFromAWrongKeyWithinThreeSeconds) {
  const std::string nobody = "127.0.0.1:" + std::to_string(closedPort());
  for (const char* cmd : {"arm", "status"}) {
    const auto r = run(std::string("--agent ") + nobody + " " + cmd, false);
    EXPECT_EQ(r.exit_code, 2) << cmd;
    EXPECT_NE(r.err.find("no agent at " + nobody), std::string::npos) << cmd << ": " << r.err;
    EXPECT_LT(r.seconds, 3.0) << cmd;
  }
  Key other = test::exampleKey();
  other[5] ^= 0x40;
  OtherAgent agent(other);
  const std::string addr = "127.0.0.1:" + std::to_string(agent.link->localPort());
  for (const char* cmd : {"arm", "status"}) {
    const auto r = run(std::string("--agent ") + addr + " " + cmd, false);
    EXPECT_EQ(r.exit_code, 2) << cmd;
    EXPECT_NE(r.err.find("the agent at " + addr), std::string::npos) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("does not accept this key"), std::string::npos) << cmd << ": " << r.err;
    EXPECT_EQ(r.err.find("no agent at"), std::string::npos) << cmd << ": " << r.err;
    EXPECT_LT(r.seconds, 3.0) << cmd;
  }
  EXPECT_GT(agent.link->counters().droppedBy(DropReason::kBadTag), 0u);
  EXPECT_TRUE(agent.vehicle.executed.empty());
}

TEST_F(CtlTest, AMissingOrBadKeyFileIsAnErrorAndNoFileIsCreated) {
  const std::string typo = (dir_ / "lnik.key").string();
  auto r = run("arm", true, typo);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(typo), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(typo));
  // Also in a directory that does not exist yet: no directory is made either.
  const std::string nested = (dir_ / "new" / "link.key").string();
  r = run("status", true, nested);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(nested), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "new"));
  // The wrong size.
  const std::string short_key = (dir_ / "short.key").string();
  std::ofstream(short_key) << "0011";
  ::chmod(short_key.c_str(), 0600);
  r = run("arm", true, short_key);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(short_key), std::string::npos) << r.err;
  stopAgent();
  EXPECT_TRUE(vehicle_.executed.empty());
  EXPECT_EQ(agent_->counters().received, 0u);
}

TEST_F(CtlTest, KeyFileReadableByOthersIsRefused) {
  ::chmod(key_path_.c_str(), 0644);
  const auto r = run("arm");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(key_path_), std::string::npos) << r.err;
}

TEST_F(CtlTest, WrongKeyIsNotObeyed) {
  Key other = test::exampleKey();
  other[0] ^= 1;
  {
    std::ofstream(key_path_, std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(other.data()), kKeyBytes);
  }
  const auto r = run("arm");
  EXPECT_EQ(r.exit_code, 2);
  stopAgent();
  EXPECT_TRUE(vehicle_.executed.empty());
  EXPECT_GT(agent_->counters().droppedBy(DropReason::kBadTag), 0u);
}

TEST_F(CtlTest, WatchJsonPrintsOneObjectPerStateAndKeepsTheLinkAlive) {
  const auto r = run("watch --json --seconds 1.2");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    ++n;
    EXPECT_EQ(line.front(), '{') << line;
    EXPECT_EQ(line.back(), '}') << line;
    EXPECT_NE(line.find("\"state\":\"idle\""), std::string::npos) << line;
    EXPECT_NE(line.find("\"time_us\":"), std::string::npos) << line;
    EXPECT_NE(line.find("\"position\":[1.6,0,0]"), std::string::npos) << line;
  }
  EXPECT_GT(n, 0);
  stopAgent();
  // Heartbeats were all the watcher sent, and they were taken.
  EXPECT_GE(agent_->counters().accepted, 2u);
  EXPECT_TRUE(vehicle_.executed.empty());
}

TEST_F(CtlTest, ResetLeavesTheEmergencyStop) {
  const auto help = run("--help");
  EXPECT_NE(help.out.find("reset"), std::string::npos) << help.out;
  auto r = run("estop");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run("arm");
  EXPECT_EQ(r.exit_code, 1);  // latched
  r = run("reset");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("reset: accepted"), std::string::npos) << r.out;
  r = run("arm");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  stopAgent();
  EXPECT_EQ(vehicle_.executed[CommandKind::kReset], 1);
  EXPECT_EQ(vehicle_.state, FlightState::kArmed);
}

TEST_F(CtlTest, SetpointYawIsTypedInDegrees) {
  const auto help = run("--help");
  EXPECT_NE(help.out.find("setpoint X Y Z YAW_DEG"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("degrees"), std::string::npos) << help.out;
  const auto r = run("setpoint 1.6 0 0.8 90");  // the mini vehicle is idle: refused by it
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("not hovering"), std::string::npos) << r.err;
  stopAgent();
  ASSERT_TRUE(handler_.setpoint);
  EXPECT_NEAR(handler_.setpoint->yaw_rad, M_PI / 2, 1e-6);
  EXPECT_NEAR(handler_.setpoint->z_m, 0.8, 1e-6);
}

TEST_F(CtlTest, GainsTakeAnIntegralLimit) {
  const auto help = run("--help");
  EXPECT_NE(help.out.find("[MIN MAX INTEGRAL_LIMIT]"), std::string::npos) << help.out;
  EXPECT_EQ(help.out.find("ILIM"), std::string::npos) << help.out;
  auto r = run("gains pitch 0.5 0.01 0.2 -0.3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("INTEGRAL_LIMIT"), std::string::npos) << r.err;
  r = run("gains pitch 0.5 0.01 0.2 -0.3 0.3 0.1");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  stopAgent();
  ASSERT_TRUE(handler_.gains);
  EXPECT_EQ(handler_.gains->axis, Axis::kPitch);
  EXPECT_TRUE(handler_.gains->limits_given);
  EXPECT_NEAR(handler_.gains->output_min, -0.3, 1e-6);
  EXPECT_NEAR(handler_.gains->output_max, 0.3, 1e-6);
  EXPECT_NEAR(handler_.gains->integral_limit, 0.1, 1e-6);
}

TEST_F(CtlTest, StatusPrintsTheAgentsLinkCountersAndSession) {
  // One datagram the agent drops as too short.
  boost::asio::io_context io;
  boost::asio::ip::udp::socket s(io, Endpoint(boost::asio::ip::make_address("127.0.0.1"), 0));
  const std::uint8_t junk[3] = {0xB5, 2, 1};
  s.send_to(boost::asio::buffer(junk),
            Endpoint(boost::asio::ip::make_address("127.0.0.1"), agent_->localPort()));
  const auto deadline = std::chrono::steady_clock::now() + 2s;
  while (agent_->counters().droppedBy(DropReason::kTooShort) == 0 &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(5ms);
  ASSERT_EQ(agent_->counters().droppedBy(DropReason::kTooShort), 1u);

  auto r = run("status");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("session 0123456789abcdef"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("link: received "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("dropped: too_short 1"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("bad_tag"), std::string::npos) << r.out;  // zero: not listed

  r = run("status --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto l = lines(r.out);
  ASSERT_EQ(l.size(), 1u) << r.out;
  EXPECT_EQ(l[0].front(), '{');
  EXPECT_EQ(l[0].back(), '}');
  EXPECT_NE(l[0].find("\"state\":\"idle\""), std::string::npos) << l[0];
  EXPECT_NE(l[0].find("\"session_id\":\"0123456789abcdef\""), std::string::npos) << l[0];
  EXPECT_NE(l[0].find("\"link\":{\"received\":"), std::string::npos) << l[0];
  EXPECT_NE(l[0].find("\"duplicate_commands\":0,\"ground_stations\":"), std::string::npos) << l[0];
  EXPECT_NE(l[0].find("\"dropped\":{\"too_short\":1,"), std::string::npos) << l[0];
  // Every reason, zeros included.
  for (int k = 1; k < kDropReasonCount; ++k) {
    const std::string name = toString(static_cast<DropReason>(k));
    const std::string want = "\"" + name + "\":" + (k == 1 ? "1" : "0");
    EXPECT_NE(l[0].find(want), std::string::npos) << want << " in " << l[0];
  }
}

TEST_F(CtlTest, StatusPrintsTheAutopilotInOneLineAndAsItsFieldList) {
  auto r = run("status");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\nautopilot: none reported\n"), std::string::npos) << r.out;
  r = run("status --json");
  EXPECT_NE(r.out.find(",\"autopilot\":null}"), std::string::npos) << r.out;

  with_autopilot_ = true;
  r = run("status");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\nautopilot PX4 connected, mode OFFBOARD (custom_mode 393216), armed, "
                       "system active, landed state in_air, battery 16.20 V 87 %, hand-over "
                       "engaged, link udp-listen:0.0.0.0:14540\n"),
            std::string::npos)
      << r.out;
  r = run("status --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto l = lines(r.out);
  ASSERT_EQ(l.size(), 1u) << r.out;
  EXPECT_NE(l[0].find(",\"autopilot\":{\"time_us\":"), std::string::npos) << l[0];
  EXPECT_NE(l[0].find("\"connected\":true,\"armed\":true,\"system_status\":\"active\","
                      "\"landed_state\":\"in_air\",\"custom_mode\":393216,"
                      "\"battery_voltage\":16.2,\"battery_remaining_pct\":87,"
                      "\"autopilot\":\"PX4\",\"mode\":\"OFFBOARD\",\"phase\":\"engaged\","
                      "\"link\":\"udp-listen:0.0.0.0:14540\"}}"),
            std::string::npos)
      << l[0];
}

TEST_F(CtlTest, WatchPrintsTheAutopilotStatusAsItArrives) {
  with_autopilot_ = true;
  auto r = run("watch --json --seconds 1.5");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  int autopilot = 0;
  for (const auto& line : lines(r.out))
    if (line.rfind("{\"type\":\"autopilot\",\"time_us\":", 0) == 0) ++autopilot;
  EXPECT_GE(autopilot, 1) << r.out;
  r = run("watch --seconds 1.5");
  EXPECT_NE(r.out.find("\nautopilot PX4 connected, mode OFFBOARD"), std::string::npos) << r.out;
}

TEST_F(CtlTest, StatusWithoutStateSaysWhy) {
  const std::string nobody = "127.0.0.1:" + std::to_string(closedPort());
  const auto r = run("--agent " + nobody + " status", false);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no agent at " + nobody), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST_F(CtlTest, FlyRunsTheScriptAsOneGroundStationThatStaysConnected) {
  // The waits are longer than the agent's 1 s link window: heartbeats must go on throughout.
  const auto r = run("fly 'arm; take-off 0.8; wait 1.5; wait-state hovering 5\nland; disarm'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const int ups = link_ups_;
  const auto l = lines(r.out);
  ASSERT_EQ(l.size(), 6u) << r.out;
  EXPECT_EQ(l[0], "[1/6] arm: accepted");
  EXPECT_EQ(l[1].rfind("[2/6] take-off 0.8: done after ", 0), 0u) << l[1];
  EXPECT_EQ(l[2], "[3/6] wait 1.5: done");
  EXPECT_EQ(l[3].rfind("[4/6] wait-state hovering 5: reached after ", 0), 0u) << l[3];
  EXPECT_EQ(l[4].rfind("[5/6] land: done after ", 0), 0u) << l[4];
  EXPECT_EQ(l[5], "[6/6] disarm: done");
  stopAgent();
  EXPECT_EQ(ups, 1) << "the agent's link went silent during the script";
  EXPECT_EQ(vehicle_.state, FlightState::kIdle);
  EXPECT_EQ(vehicle_.executed[CommandKind::kTakeOff], 1);
  EXPECT_EQ(vehicle_.executed[CommandKind::kLand], 1);
}

TEST_F(CtlTest, FlyJsonPrintsOneObjectPerStepInSiUnits) {
  const auto r = run("--json fly 'arm; take-off 0.8; setpoint 1.6 0 1.0 -90; land'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto l = lines(r.out);
  ASSERT_EQ(l.size(), 4u) << r.out;
  for (const auto& line : l) {
    EXPECT_EQ(line.rfind("{\"type\":\"step\",", 0), 0u) << line;
    EXPECT_EQ(line.back(), '}') << line;
  }
  EXPECT_NE(l[1].find("\"command\":\"take_off\""), std::string::npos) << l[1];
  EXPECT_NE(l[1].find("\"status\":\"done\""), std::string::npos) << l[1];
  EXPECT_NE(l[2].find("\"setpoint\":{\"position\":[1.6,0,1],\"yaw\":-1.5707963"), std::string::npos)
      << l[2];
  EXPECT_NE(l[3].find("\"status\":\"done\""), std::string::npos) << l[3];
  stopAgent();
  ASSERT_TRUE(handler_.setpoint);
  EXPECT_NEAR(handler_.setpoint->yaw_rad, -M_PI / 2, 1e-6);
  EXPECT_EQ(vehicle_.state, FlightState::kLanded);
}

TEST_F(CtlTest, FlyReadsTheScriptFromStdin) {
  const auto r = run("fly -", true, {}, "# a comment\narm\n\ndisarm   # back\n");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines(r.out).size(), 2u) << r.out;
  stopAgent();
  EXPECT_EQ(vehicle_.executed[CommandKind::kArm], 1);
  EXPECT_EQ(vehicle_.executed[CommandKind::kDisarm], 1);
}

TEST_F(CtlTest, FlyStopsAtTheFirstRejectionWithItsReason) {
  const auto r = run("fly 'take-off 0.8; land'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("step 1/2 (take-off 0.8)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("take_off: not armed"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.out).size(), 1u) << r.out;
  stopAgent();
  EXPECT_EQ(vehicle_.executed.count(CommandKind::kLand), 0u);
}

TEST_F(CtlTest, FlyWaitStateTimesOutWithExitTwo) {
  const auto r = run("fly 'arm; wait-state hovering 0.5; disarm'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not hovering within 0.5 s: the state is armed"), std::string::npos)
      << r.err;
  stopAgent();
  EXPECT_EQ(vehicle_.executed.count(CommandKind::kDisarm), 0u);
}

TEST_F(CtlTest, FlyChecksTheWholeScriptBeforeSendingAnything) {
  for (const char* script : {"'arm; jump 3'", "'arm; take-off'", "'arm; wait-state hover'",
                             "'arm; setpoint 1 2 3'", "'arm; wait -1'", "';;'"}) {
    const auto r = run(std::string("fly ") + script);
    EXPECT_EQ(r.exit_code, 2) << script;
    EXPECT_NE(r.err.find("nothing was sent"), std::string::npos) << script << ": " << r.err;
  }
  stopAgent();
  EXPECT_TRUE(vehicle_.executed.empty());
  EXPECT_EQ(agent_->counters().received, 0u);
}

TEST_F(CtlTest, FlyWithoutAnAgentSaysWhy) {
  const std::string nobody = "127.0.0.1:" + std::to_string(closedPort());
  const auto r = run("--agent " + nobody + " fly 'arm; take-off 0.8'", false);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no agent at " + nobody), std::string::npos) << r.err;
  EXPECT_LT(r.seconds, 3.0);
}

TEST_F(CtlTest, CtrlCStopsTheScriptAndLeavesTheVehicleToTheFailsafe) {
  Child c = spawn({PINGPOSE_CTL_PATH, "--key", key_path_, "--agent", agentAddress(), "fly",
                   "arm; take-off 0.8; wait 60; land"},
                  dir_);
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (c.out().find("[2/4] take-off 0.8: done") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(10ms);
  ASSERT_NE(c.out().find("[2/4] take-off 0.8: done"), std::string::npos) << c.err();
  ::kill(c.pid, SIGINT);
  const auto status = c.wait(5s);
  ASSERT_TRUE(status) << "still running 5 s after SIGINT";
  EXPECT_EQ(*status, 130) << c.err();
  EXPECT_NE(c.out().find("[3/4] wait 60: interrupted"), std::string::npos) << c.out();
  EXPECT_NE(c.err().find("fly interrupted at step 3/4"), std::string::npos) << c.err();
  EXPECT_NE(c.err().find("keeps its last command (it is hovering)"), std::string::npos) << c.err();
  EXPECT_NE(c.err().find("link-loss failsafe"), std::string::npos) << c.err();
  stopAgent();
  EXPECT_EQ(vehicle_.executed.count(CommandKind::kLand), 0u);
}

TEST_F(CtlTest, StatusPrintsTheLatestState) {
  auto r = run("status --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"state\":\"idle\""), std::string::npos) << r.out;
  r = run("status");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("state idle"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace pingpose::protocol

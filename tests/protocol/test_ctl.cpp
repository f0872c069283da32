// pingpose-ctl as a process against an AgentLink running in this binary (on its own thread,
// joined before the vehicle is inspected).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "link_fixture.hpp"
#include "test_helpers.hpp"

namespace pingpose::protocol {
namespace {

namespace fs = std::filesystem;

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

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
    agent_ = std::make_unique<AgentLink>(io_, cfg, test::exampleKey(), vehicle_);
    vehicle_.link = agent_.get();
    ASSERT_FALSE(agent_->open());
    thread_ = std::thread([this] {
      auto next_frame = std::chrono::steady_clock::now();
      std::uint64_t t_us = 0;
      while (!stop_) {
        io_.run_for(std::chrono::milliseconds(2));
        if (io_.stopped()) io_.restart();
        if (std::chrono::steady_clock::now() >= next_frame) {
          next_frame += std::chrono::microseconds(16667);
          t_us += 16667;
          vehicle_.step(1.0 / 60);
          agent_->sendState(vehicle_.telemetry(t_us));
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

  RunResult run(const std::string& args, bool with_agent = true) {
    const std::string err_file = (dir_ / "stderr.txt").string();
    std::string cmd = std::string(PINGPOSE_CTL_PATH) + " --key " + key_path_;
    if (with_agent) cmd += " --agent 127.0.0.1:" + std::to_string(agent_->localPort());
    cmd += " " + args + " 2>" + err_file;
    RunResult r;
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    const int status = ::pclose(p);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream e(err_file);
    std::stringstream ss;
    ss << e.rdbuf();
    r.err = ss.str();
    return r;
  }

  fs::path dir_;
  std::string key_path_;
  boost::asio::io_context io_;
  test::MiniVehicle vehicle_;
  std::unique_ptr<AgentLink> agent_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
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
  const auto r =
      run("--agent 127.0.0.1:" + std::to_string(silent.local_endpoint().port()) + " arm", false);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no acknowledgement"), std::string::npos) << r.err;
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

// The agent's onboard log: every tick's telemetry at full rate, and crash safety when the
// agent process is killed with SIGKILL.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <cmath>

#include <chrono>
#include <filesystem>
#include <thread>

#include "pingpose/agent/onboard_log.hpp"
#include "pingpose/agent/runtime.hpp"
#include "pingpose/session/reader.hpp"

extern char** environ;

namespace pingpose::agent {
namespace {

namespace fs = std::filesystem;
using session::ItemKind;
using session::SessionReader;

TEST(OnboardLog, HoldsEveryTickTheThumbnailsAndTheConfig) {
  auto c = loadAgentConfig(defaultConfigPath());
  ASSERT_TRUE(c.ok()) << c.error();
  const fs::path path = fs::temp_directory_path() / "pingpose_onboard_log.ppsession";
  fs::remove(path);
  auto rt = AgentRuntime::create(c.value());
  ASSERT_TRUE(rt.ok());
  TelemetryBuilder telemetry(&rt.value()->agent(), rt.value()->sim(), 10.0, 160, 120, 70);
  {
    auto log = OnboardLog::create(path.string(), c.value());
    ASSERT_TRUE(log.ok()) << log.error();
    for (int i = 0; i < 300; ++i) {
      if (i == 30) rt.value()->agent().flight().arm();
      ASSERT_TRUE(rt.value()->step(true));
      log.value()->write(telemetry.build(rt.value()->agent().last()));
    }
  }
  auto r = SessionReader::open(path.string());
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_TRUE(r.value()->clean());
  EXPECT_EQ(r.value()->countOf(ItemKind::kState), 300u);
  EXPECT_EQ(r.value()->countOf(ItemKind::kThumbnail), 50u);  // 10 Hz of 5 s
  EXPECT_GE(r.value()->countOf(ItemKind::kEvent), 1u);       // idle -> armed
  const auto& meta = r.value()->metadata();
  ASSERT_TRUE(meta.count("config"));
  EXPECT_NE(meta.at("config").find("control:"), std::string::npos);
  EXPECT_NE(meta.at("pattern").find("markers"), std::string::npos);
  // Refuses to overwrite an existing log.
  EXPECT_FALSE(OnboardLog::create(path.string(), c.value()).ok());
}

// Arm and take-off between two ticks (a script sends them back to back): both state changes
// reach the telemetry as events, not only the net one.
TEST(Telemetry, EveryFlightStateChangeBecomesAnEvent) {
  auto c = loadAgentConfig(defaultConfigPath(), {"agent.clock=lockstep"});
  ASSERT_TRUE(c.ok()) << c.error();
  auto rt = AgentRuntime::create(c.value());
  ASSERT_TRUE(rt.ok());
  TelemetryBuilder telemetry(&rt.value()->agent(), rt.value()->sim(), 0.0, 160, 120, 70);
  std::vector<std::string> texts;
  for (int i = 0; i < 90; ++i) {
    if (i == 30) {
      ASSERT_TRUE(rt.value()->agent().flight().arm().accepted);
      ASSERT_TRUE(rt.value()->agent().flight().takeOff(0.8).accepted);
    }
    ASSERT_TRUE(rt.value()->step(true));
    for (const auto& e : telemetry.build(rt.value()->agent().last()).events)
      if (e.text.rfind("flight state", 0) == 0) texts.push_back(e.text);
  }
  ASSERT_EQ(texts.size(), 2u);
  EXPECT_EQ(texts[0], "flight state idle -> armed (armed by command)");
  EXPECT_EQ(texts[1].rfind("flight state armed -> taking_off", 0), 0u) << texts[1];
}

TEST(OnboardLog, SurvivesKillNineLosingAtMostTheLastSecond) {
  const fs::path path = fs::temp_directory_path() / "pingpose_onboard_kill.ppsession";
  fs::remove(path);
  const std::string log_arg = path.string();
  std::vector<std::string> args = {
      PINGPOSE_AGENT_BIN, "--sim", "--realtime", "--no-link", "--log", log_arg, "--seconds", "60"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  const int spawned = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ASSERT_EQ(spawned, 0);
  const auto start = std::chrono::steady_clock::now();
  // Wait (bounded) until the log holds two seconds of states, then kill the agent.
  std::size_t states = 0;
  for (int i = 0; i < 400 && states < 120; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (auto r = SessionReader::open(path.string()); r.ok())
      states = r.value()->countOf(ItemKind::kState);
  }
  ASSERT_GE(states, 120u) << "the agent did not log";
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // mid-flight, mid-buffer
  const double killed_after_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));

  auto r = SessionReader::open(path.string());
  ASSERT_TRUE(r.ok()) << r.error();
  const auto& idx = r.value()->itemsOf(ItemKind::kState);
  ASSERT_FALSE(idx.empty());
  // No holes: the simulator's frame k is at k / 60 s of agent time, however late the
  // process ran, so the states are exactly one frame apart.
  std::uint64_t prev = 0;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const auto item = r.value()->item(idx[k]);
    ASSERT_TRUE(item);
    const auto& s = std::get<protocol::StateMessage>(item->value);
    ASSERT_EQ(s.time_us, static_cast<std::uint64_t>(std::llround(k * 1e6 / 60.0)))
        << "hole before state " << k;
    prev = s.time_us;
  }
  // At most the last second is missing (the agent's clock starts a little after spawn).
  EXPECT_GT(prev * 1e-6, killed_after_s - 1.5) << idx.size() << " states";
}

}  // namespace
}  // namespace pingpose::agent

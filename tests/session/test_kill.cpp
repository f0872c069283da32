// Crash safety with real processes killed by SIGKILL mid-recording: a recorder that writes
// like the agent's onboard log, and `pingpose-ctl record` receiving telemetry from a real
// AgentLink in this test. Both files must read back with no loss older than the flush
// interval and at most a truncated tail.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <fstream>
#include <sstream>

#include "pingpose/protocol/link.hpp"
#include "test_helpers.hpp"

extern char** environ;

namespace pingpose::session {
namespace {

namespace pp = pingpose::protocol;
using test::TempDir;

// A spawned process; killed (SIGKILL) and reaped at destruction if still there, so a failed
// assertion leaves no orphan behind.
struct Child {
  pid_t pid = -1;
  int stdout_fd = -1;
  Child() = default;
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  Child(Child&& o) noexcept : pid(o.pid), stdout_fd(o.stdout_fd) { o.pid = o.stdout_fd = -1; }
  ~Child() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
    if (stdout_fd >= 0) ::close(stdout_fd);
  }
};

// extra_env: NAME=VALUE entries added to (and overriding) this process's environment.
Child spawn(const std::vector<std::string>& args, bool capture_stdout,
            const std::vector<std::string>& extra_env = {}) {
  Child c;
  int pipefd[2] = {-1, -1};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (capture_stdout) {
    EXPECT_EQ(::pipe(pipefd), 0);
    posix_spawn_file_actions_adddup2(&actions, pipefd[1], 1);
    posix_spawn_file_actions_addclose(&actions, pipefd[0]);
  }
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<std::string> env_strings = extra_env;
  for (char** e = environ; *e; ++e) {
    const std::string entry(*e);
    const std::string name = entry.substr(0, entry.find('='));
    bool overridden = false;
    for (const auto& x : extra_env) overridden |= x.rfind(name + "=", 0) == 0;
    if (!overridden) env_strings.push_back(entry);
  }
  std::vector<char*> envp;
  for (auto& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  EXPECT_EQ(posix_spawn(&c.pid, argv[0], &actions, nullptr, argv.data(), envp.data()), 0)
      << args[0];
  posix_spawn_file_actions_destroy(&actions);
  if (capture_stdout) {
    ::close(pipefd[1]);
    c.stdout_fd = pipefd[0];
  }
  return c;
}

// Kills with SIGKILL and reaps; true if the child died of that signal.
bool killHard(Child& c) {
  ::kill(c.pid, SIGKILL);
  int status = 0;
  ::waitpid(c.pid, &status, 0);
  c.pid = -1;
  return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
}

void expectAtMostATruncatedTail(const SessionReader& s) {
  ASSERT_LE(s.issues().size(), 1u);
  if (!s.issues().empty()) {
    EXPECT_EQ(s.issues()[0].kind, ReadIssue::Kind::kTruncatedTail) << s.issues()[0].message;
  }
}

// State indices (carried in time_us) of a session, in time order.
std::vector<std::uint64_t> stateIndices(const SessionReader& s) {
  std::vector<std::uint64_t> v;
  for (std::size_t i : s.itemsOf(ItemKind::kState))
    v.push_back(std::get<pp::StateMessage>(s.item(i)->value).time_us);
  return v;
}

TEST(KillNine, OnboardStyleRecorderLosesNothingOlderThanTheFlushInterval) {
  for (std::uint64_t target : {700u, 2300u, 4100u}) {
    TempDir dir;
    const std::string path = dir.file("onboard.ppsession");
    Child c = spawn({PINGPOSE_CRASH_WRITER, path}, true);
    // Read the child's reports until it has written state `target`, then kill it while it
    // keeps writing.
    std::string pending;
    std::uint64_t last = 0;
    bool reached = false;
    char buf[4096];
    while (!reached) {
      const ssize_t n = ::read(c.stdout_fd, buf, sizeof buf);
      ASSERT_GT(n, 0) << "the writer exited early";
      pending.append(buf, static_cast<std::size_t>(n));
      std::size_t nl;
      while ((nl = pending.find('\n')) != std::string::npos) {
        last = std::stoull(pending.substr(0, nl));
        pending.erase(0, nl + 1);
        if (last >= target) reached = true;
      }
    }
    ASSERT_TRUE(killHard(c));

    auto r = SessionReader::open(path);
    ASSERT_TRUE(r.ok()) << r.error();
    expectAtMostATruncatedTail(*r.value());
    const auto states = stateIndices(*r.value());
    // No holes: exactly 0 .. n-1.
    for (std::size_t i = 0; i < states.size(); ++i) ASSERT_EQ(states[i], i);
    // Every state at least 0.5 s (30 frames) older than the last reported one is there.
    EXPECT_GE(states.size(), last - 29) << "last reported " << last;
    EXPECT_GE(r.value()->countOf(ItemKind::kThumbnail), (last - 29) / 6);
    EXPECT_GE(r.value()->countOf(ItemKind::kEvent), (last - 29) / 60);
  }
}

// The agent side for pingpose-ctl: accepts everything, answers get_config.
class AcceptingHandler final : public pp::CommandHandler {
 public:
  pp::Ack handle(const pp::Command&, const pp::Sender&) override { return pp::Ack::accepted(); }
  std::string configYaml() override { return "agent:\n  name: kill-test\n"; }
};

#ifdef PINGPOSE_CTL
TEST(KillNine, PingposeCtlRecordKeepsEverythingOlderThanTheFlushInterval) {
  TempDir dir;
  const std::string key_path = dir.file("link.key");
  {
    std::ofstream k(key_path);
    k << std::string(64, 'a') << "\n";
  }
  ::chmod(key_path.c_str(), 0600);
  pp::Key key;
  key.fill(0xAA);

  boost::asio::io_context io;
  pp::AgentLinkConfig cfg;
  cfg.listen_host = "127.0.0.1";
  cfg.listen_port = 0;
  AcceptingHandler handler;
  pp::AgentLink agent(io, cfg, key, handler);
  ASSERT_FALSE(agent.open().has_value());

  const std::string path = dir.file("gs.ppsession");
  Child c = spawn({PINGPOSE_CTL, "--agent", "127.0.0.1:" + std::to_string(agent.localPort()),
                   "--key", key_path, "record", path},
                  false);
  auto pumpUntil = [&](const std::function<bool()>& done, std::chrono::seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (!done() && std::chrono::steady_clock::now() < deadline)
      io.run_one_for(std::chrono::milliseconds(5));
    return done();
  };
  // The recorder's first heartbeat makes it a live ground station.
  ASSERT_TRUE(
      pumpUntil([&] { return agent.groundStationCount(std::chrono::steady_clock::now()) > 0; },
                std::chrono::seconds(20)));

  auto sendBurst = [&](std::uint64_t from, std::uint64_t to) {
    for (std::uint64_t i = from; i < to; ++i) {
      pp::StateMessage s;
      s.time_us = i;
      s.flight_state = pp::FlightState::kHovering;
      s.pose_valid = true;
      agent.sendState(s);
      if (i % 10 == 0) agent.sendEvent({i, pp::Severity::kInfo, "tick " + std::to_string(i)});
      if (i % 6 == 0) agent.sendThumbnail({i, 160, 120, std::vector<std::uint8_t>(3000, 0x42)});
      // About 200 Hz: the recorder's socket buffer (about 90 loopback datagrams) is never
      // the limit, and the recorder's heartbeats and get_config are served meanwhile.
      const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(5);
      while (std::chrono::steady_clock::now() < until) io.run_one_until(until);
    }
  };
  // Phase 1: 120 states, then nothing more: the recorder's clock-driven flush must hand them
  // to the kernel although no further record arrives.
  sendBurst(0, 120);
  auto fileStates = [&]() -> std::size_t {
    auto r = SessionReader::open(path);
    return r.ok() ? r.value()->countOf(ItemKind::kState) : 0;
  };
  ASSERT_TRUE(pumpUntil([&] { return fileStates() >= 120; }, std::chrono::seconds(20)))
      << "only " << fileStates() << " states reached the file";
  // Phase 2: more telemetry, killed while it is arriving.
  sendBurst(120, 180);
  ASSERT_TRUE(killHard(c));

  auto r = SessionReader::open(path);
  ASSERT_TRUE(r.ok()) << r.error();
  const auto& s = *r.value();
  expectAtMostATruncatedTail(s);
  const auto states = stateIndices(s);
  ASSERT_GE(states.size(), 120u);
  // Loopback UDP loses nothing at this rate, so the recording is 0 .. n-1 without holes.
  for (std::size_t i = 0; i < states.size(); ++i) ASSERT_EQ(states[i], i);
  EXPECT_GE(s.countOf(ItemKind::kEvent), 12u);
  EXPECT_GE(s.countOf(ItemKind::kThumbnail), 20u);
  EXPECT_EQ(s.metadata().at("role"), "ground_station");
  EXPECT_EQ(s.header().writer_name, "pingpose-ctl");
  // The recorder asked for the agent's configuration: command, ack and text are recorded.
  EXPECT_EQ(s.countOf(ItemKind::kCommand), 1u);
  EXPECT_GE(s.countOf(ItemKind::kAck), 1u);
  ASSERT_EQ(s.countOf(ItemKind::kConfig), 1u);
  EXPECT_EQ(std::get<pp::ConfigText>(s.item(s.itemsOf(ItemKind::kConfig)[0])->value).yaml,
            handler.configYaml());
}
#endif

#ifdef PINGPOSE_GS
// The ground station itself (offscreen, `--record`) killed while telemetry arrives: its
// recording reads back with every state older than the flush interval and at most a
// truncated tail.
TEST(KillNine, GroundStationRecordingKeepsEverythingOlderThanTheFlushInterval) {
  TempDir dir;
  const std::string key_path = dir.file("link.key");
  {
    std::ofstream k(key_path);
    k << std::string(64, 'a') << "\n";
  }
  ::chmod(key_path.c_str(), 0600);
  pp::Key key;
  key.fill(0xAA);

  boost::asio::io_context io;
  pp::AgentLinkConfig cfg;
  cfg.listen_host = "127.0.0.1";
  cfg.listen_port = 0;
  AcceptingHandler handler;
  pp::AgentLink agent(io, cfg, key, handler);
  ASSERT_FALSE(agent.open().has_value());

  // HOME in the temp dir: the window's settings start empty and its session folder is
  // HOME/pingpose-sessions.
  const std::string home = dir.file("home");
  std::filesystem::create_directories(home + "/run");
  ::chmod((home + "/run").c_str(), 0700);
  Child c = spawn({PINGPOSE_GS, "--connect", "127.0.0.1:" + std::to_string(agent.localPort()),
                   "--key", key_path, "--record"},
                  false,
                  {"HOME=" + home, "QT_QPA_PLATFORM=offscreen",
                   "XDG_CONFIG_HOME=" + home + "/.config", "XDG_RUNTIME_DIR=" + home + "/run"});
  auto pumpUntil = [&](const std::function<bool()>& done, std::chrono::seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (!done() && std::chrono::steady_clock::now() < deadline)
      io.run_one_for(std::chrono::milliseconds(5));
    return done();
  };
  ASSERT_TRUE(
      pumpUntil([&] { return agent.groundStationCount(std::chrono::steady_clock::now()) > 0; },
                std::chrono::seconds(30)))
      << "pingpose-gs never sent a heartbeat";
  const std::filesystem::path folder = std::filesystem::path(home) / "pingpose-sessions";
  std::string path;
  auto findFile = [&] {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(folder, ec))
      if (e.path().extension() == ".ppsession") path = e.path().string();
    return !path.empty();
  };
  ASSERT_TRUE(pumpUntil(findFile, std::chrono::seconds(20))) << "no session file in " << folder;

  auto sendBurst = [&](std::uint64_t from, std::uint64_t to) {
    for (std::uint64_t i = from; i < to; ++i) {
      pp::StateMessage s;
      s.time_us = i;
      s.flight_state = pp::FlightState::kHovering;
      s.pose_valid = true;
      agent.sendState(s);
      if (i % 10 == 0) agent.sendEvent({i, pp::Severity::kInfo, "tick " + std::to_string(i)});
      // About 100 Hz, served in between (the window's heartbeats and get_config).
      const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(10);
      while (std::chrono::steady_clock::now() < until) io.run_one_until(until);
    }
  };
  sendBurst(0, 120);
  auto fileStates = [&]() -> std::size_t {
    auto r = SessionReader::open(path);
    return r.ok() ? r.value()->countOf(ItemKind::kState) : 0;
  };
  auto missing = [&] {
    std::ostringstream m;
    auto r = SessionReader::open(path);
    if (!r.ok()) return r.error();
    std::uint64_t next = 0;
    for (auto x : stateIndices(*r.value())) {
      for (; next < x; ++next) m << ' ' << next;
      next = x + 1;
    }
    return m.str();
  };
  ASSERT_TRUE(pumpUntil([&] { return fileStates() >= 120; }, std::chrono::seconds(20)))
      << "only " << fileStates() << " states reached the file; missing:" << missing();
  sendBurst(120, 180);
  ASSERT_TRUE(killHard(c));

  auto r = SessionReader::open(path);
  ASSERT_TRUE(r.ok()) << r.error();
  const auto& s = *r.value();
  expectAtMostATruncatedTail(s);
  const auto states = stateIndices(s);
  ASSERT_GE(states.size(), 120u);
  for (std::size_t i = 0; i < states.size(); ++i) ASSERT_EQ(states[i], i);
  EXPECT_GE(s.countOf(ItemKind::kEvent), 12u);
  EXPECT_EQ(s.metadata().at("role"), "ground_station");
  EXPECT_EQ(s.header().writer_name, "pingpose-gs");
}
#endif

}  // namespace
}  // namespace pingpose::session

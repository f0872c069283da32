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
#include <functional>
#include <memory>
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

// The agent side for the ground-station recorders: accepts everything, answers get_config.
class AcceptingHandler final : public pp::CommandHandler {
 public:
  pp::Ack handle(const pp::Command&, const pp::Sender&) override { return pp::Ack::accepted(); }
  std::string configYaml() override { return "agent:\n  name: kill-test\n"; }
};

// An AgentLink in this process sending telemetry to a recorder process (pingpose-ctl record,
// pingpose-gs --record) that the test spawns and kills.
struct RecorderRig {
  TempDir dir;
  std::string key_path = dir.file("link.key");
  boost::asio::io_context io;
  AcceptingHandler handler;
  std::unique_ptr<pp::AgentLink> agent;

  RecorderRig() {
    {
      std::ofstream k(key_path);
      k << std::string(64, 'a') << "\n";
    }
    ::chmod(key_path.c_str(), 0600);
    pp::Key key;
    key.fill(0xAA);
    pp::AgentLinkConfig cfg;
    cfg.listen_host = "127.0.0.1";
    cfg.listen_port = 0;
    agent = std::make_unique<pp::AgentLink>(io, cfg, key, handler);
    EXPECT_FALSE(agent->open().has_value());
  }
  std::string address() const { return "127.0.0.1:" + std::to_string(agent->localPort()); }

  // Serves the link until done() or the limit (a bound, not a wait for time to pass).
  bool pumpUntil(const std::function<bool()>& done, std::chrono::seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (!done() && std::chrono::steady_clock::now() < deadline)
      io.run_one_for(std::chrono::milliseconds(5));
    return done();
  }
  bool recorderConnected(std::chrono::seconds limit) {
    return pumpUntil(
        [&] { return agent->groundStationCount(std::chrono::steady_clock::now()) > 0; }, limit);
  }
  // States from..to-1 (time_us = index), an event every 10th and, if asked, a thumbnail every
  // 6th, one per period; the recorder's heartbeats and get_config are served meanwhile.
  void sendBurst(std::uint64_t from, std::uint64_t to, std::chrono::milliseconds period,
                 bool thumbnails) {
    for (std::uint64_t i = from; i < to; ++i) {
      pp::StateMessage s;
      s.time_us = i;
      s.flight_state = pp::FlightState::kHovering;
      s.pose_valid = true;
      agent->sendState(s);
      if (i % 10 == 0) agent->sendEvent({i, pp::Severity::kInfo, "tick " + std::to_string(i)});
      if (thumbnails && i % 6 == 0)
        agent->sendThumbnail({i, 160, 120, std::vector<std::uint8_t>(3000, 0x42)});
      const auto until = std::chrono::steady_clock::now() + period;
      while (std::chrono::steady_clock::now() < until) io.run_one_until(until);
    }
  }
};

std::size_t statesIn(const std::string& path) {
  auto r = SessionReader::open(path);
  return r.ok() ? r.value()->countOf(ItemKind::kState) : 0;
}

// The state indices missing from a session file (for failure messages).
std::string missingStates(const std::string& path) {
  auto r = SessionReader::open(path);
  if (!r.ok()) return r.error();
  std::ostringstream m;
  std::uint64_t next = 0;
  for (auto x : stateIndices(*r.value())) {
    for (; next < x; ++next) m << ' ' << next;
    next = x + 1;
  }
  return m.str();
}

// Phase 1: states 0..119, then nothing more until all of them are in the file (the
// recorder's clock-driven flush must hand them to the kernel although no further record
// arrives). Phase 2: states 120..179, and the recorder is killed while they arrive.
::testing::AssertionResult recordThenKill(RecorderRig& rig, Child& recorder,
                                          const std::string& path, std::chrono::milliseconds period,
                                          bool thumbnails) {
  rig.sendBurst(0, 120, period, thumbnails);
  if (!rig.pumpUntil([&] { return statesIn(path) >= 120; }, std::chrono::seconds(20)))
    return ::testing::AssertionFailure()
           << "only " << statesIn(path)
           << " states reached the file; missing:" << missingStates(path);
  rig.sendBurst(120, 180, period, thumbnails);
  if (!killHard(recorder)) return ::testing::AssertionFailure() << "not killed by SIGKILL";
  return ::testing::AssertionSuccess();
}

// Reads back a recorder's file after the kill: at most a truncated tail, states 0 .. n-1
// without holes (loopback UDP loses nothing at these rates), at least min_states of them.
void expectCompleteRecording(const std::string& path, std::size_t min_states,
                             const std::string& writer) {
  auto r = SessionReader::open(path);
  ASSERT_TRUE(r.ok()) << r.error();
  const auto& s = *r.value();
  expectAtMostATruncatedTail(s);
  const auto states = stateIndices(s);
  ASSERT_GE(states.size(), min_states);
  for (std::size_t i = 0; i < states.size(); ++i) ASSERT_EQ(states[i], i);
  EXPECT_GE(s.countOf(ItemKind::kEvent), min_states / 10);
  EXPECT_EQ(s.metadata().at("role"), "ground_station");
  EXPECT_EQ(s.header().writer_name, writer);
}

#ifdef PINGPOSE_CTL
TEST(KillNine, PingposeCtlRecordKeepsEverythingOlderThanTheFlushInterval) {
  RecorderRig rig;
  const std::string path = rig.dir.file("gs.ppsession");
  Child c =
      spawn({PINGPOSE_CTL, "--agent", rig.address(), "--key", rig.key_path, "record", path}, false);
  // The recorder's first heartbeat makes it a live ground station.
  ASSERT_TRUE(rig.recorderConnected(std::chrono::seconds(20)));
  // About 200 Hz with thumbnails: the recorder's socket buffer (about 90 loopback
  // datagrams) is never the limit.
  ASSERT_TRUE(recordThenKill(rig, c, path, std::chrono::milliseconds(5), true));

  expectCompleteRecording(path, 120, "pingpose-ctl");
  auto r = SessionReader::open(path);
  ASSERT_TRUE(r.ok()) << r.error();
  const auto& s = *r.value();
  EXPECT_GE(s.countOf(ItemKind::kThumbnail), 20u);
  // The recorder asked for the agent's configuration: command, ack and text are recorded.
  EXPECT_EQ(s.countOf(ItemKind::kCommand), 1u);
  EXPECT_GE(s.countOf(ItemKind::kAck), 1u);
  ASSERT_EQ(s.countOf(ItemKind::kConfig), 1u);
  EXPECT_EQ(std::get<pp::ConfigText>(s.item(s.itemsOf(ItemKind::kConfig)[0])->value).yaml,
            rig.handler.configYaml());
}
#endif

#ifdef PINGPOSE_GS
// The ground station itself (offscreen, `--record`) killed while telemetry arrives.
TEST(KillNine, GroundStationRecordingKeepsEverythingOlderThanTheFlushInterval) {
  RecorderRig rig;
  // HOME in the temp dir: the window's settings start empty and its session folder is
  // HOME/pingpose-sessions.
  const std::string home = rig.dir.file("home");
  std::filesystem::create_directories(home + "/run");
  ::chmod((home + "/run").c_str(), 0700);
  Child c =
      spawn({PINGPOSE_GS, "--connect", rig.address(), "--key", rig.key_path, "--record"}, false,
            {"HOME=" + home, "QT_QPA_PLATFORM=offscreen", "XDG_CONFIG_HOME=" + home + "/.config",
             "XDG_RUNTIME_DIR=" + home + "/run"});
  ASSERT_TRUE(rig.recorderConnected(std::chrono::seconds(30)))
      << "pingpose-gs never sent a heartbeat";
  const std::filesystem::path folder = std::filesystem::path(home) / "pingpose-sessions";
  std::string path;
  auto findFile = [&] {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(folder, ec))
      if (e.path().extension() == ".ppsession") path = e.path().string();
    return !path.empty();
  };
  ASSERT_TRUE(rig.pumpUntil(findFile, std::chrono::seconds(20))) << "no session in " << folder;
  ASSERT_TRUE(recordThenKill(rig, c, path, std::chrono::milliseconds(10), false));
  expectCompleteRecording(path, 120, "pingpose-gs");
}
#endif

}  // namespace
}  // namespace pingpose::session

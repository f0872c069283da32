// agent.realtime: the keys, and the fallback when the process may not have real-time
// scheduling (docs/realtime.md). The privileged paths run in forked children that first drop
// root and set RLIMIT_RTPRIO / RLIMIT_MEMLOCK to 0, as an ordinary user's session has them.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "pingpose/agent/agent.hpp"
#include "pingpose/agent/config.hpp"
#include "pingpose/agent/realtime.hpp"
#include "pingpose/agent/sim_world.hpp"

namespace pingpose::agent {
namespace {

constexpr int kCannotDrop = 77;  // the child could not give up its privileges
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kRealMlock = false;  // ASan intercepts mlockall() as a no-op that succeeds
#else
constexpr bool kRealMlock = true;
#endif

// Gives up what lets root (or a user with raised limits) have real-time scheduling and
// locked memory: root becomes nobody (its capabilities go with it), both limits become 0.
bool dropRealtimePrivileges() {
  if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) return false;
  const rlimit zero{0, 0};
  return setrlimit(RLIMIT_RTPRIO, &zero) == 0 && setrlimit(RLIMIT_MEMLOCK, &zero) == 0;
}

struct ChildResult {
  int exit_code = -1;  // -1: killed by a signal
  std::string err;     // what it wrote to stderr
};

// Runs body() in a forked child without real-time privileges; its return value is the exit
// code.
ChildResult runUnprivileged(const std::function<int()>& body) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    dup2(fds[1], STDERR_FILENO);
    close(fds[1]);
    _exit(dropRealtimePrivileges() ? body() : kCannotDrop);
  }
  close(fds[1]);
  ChildResult r;
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) r.err.append(buf, buf + n);
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  return r;
}

int countOf(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

TEST(AgentRealtime, KeysParse) {
  auto c = loadAgentConfig(defaultConfigPath(),
                           {"agent.realtime.priority=80", "agent.realtime.lock_memory=true",
                            "agent.realtime.cpus=[1, 0]", "agent.realtime.prefault_stack_kb=64",
                            "agent.realtime.required=true"});
  ASSERT_TRUE(c.ok()) << c.error();
  EXPECT_EQ(c->realtime.priority, 80);
  EXPECT_TRUE(c->realtime.lock_memory);
  EXPECT_EQ(c->realtime.cpus, (std::vector<int>{1, 0}));
  EXPECT_EQ(c->realtime.prefault_stack_kb, 64);
  EXPECT_TRUE(c->realtime.required);
  const std::string dumped = dumpAgentConfig(c.value());
  EXPECT_NE(dumped.find("cpus: [1, 0]"), std::string::npos) << dumped;
  // The defaults change nothing but the stack.
  const RealtimeOptions d;
  EXPECT_FALSE(d.any());
  EXPECT_TRUE(d.cpus.empty());
}

TEST(AgentRealtime, ErrorsNameTheKey) {
  auto error = [](const std::string& assignment) {
    auto c = loadAgentConfig("", {assignment});
    return c.ok() ? std::string("accepted") : c.error();
  };
  EXPECT_EQ(error("agent.realtime.priority=100"),
            "--set agent.realtime.priority=100: agent.realtime.priority: must be in 0..99");
  EXPECT_EQ(error("agent.realtime.priority=high"),
            "--set agent.realtime.priority=high: agent.realtime.priority: expected a whole number");
  EXPECT_EQ(error("agent.realtime.cpus=1"),
            "--set agent.realtime.cpus=1: agent.realtime.cpus: expected a list of whole numbers "
            "([] or [0, 1])");
  EXPECT_EQ(error("agent.realtime.cpus=[0, x]"),
            "--set agent.realtime.cpus=[0, x]: agent.realtime.cpus: expected a list of whole "
            "numbers ([] or [0, 1])");
  EXPECT_EQ(error("agent.realtime.cpus=[2048]"),
            "--set agent.realtime.cpus=[2048]: agent.realtime.cpus: each element must be in "
            "0..1023");
  EXPECT_EQ(error("agent.realtime.cpus=[1, 1]"),
            "--set agent.realtime.cpus=[1, 1]: agent.realtime.cpus: CPU 1 listed twice");
  EXPECT_EQ(error("agent.realtime.lock_memory=maybe"),
            "--set agent.realtime.lock_memory=maybe: agent.realtime.lock_memory: expected true "
            "or false");
  EXPECT_EQ(error("agent.realtime.prefault_stack_kb=-1"),
            "--set agent.realtime.prefault_stack_kb=-1: agent.realtime.prefault_stack_kb: must "
            "be in 0..4096");
  EXPECT_EQ(error("agent.realtime.prio=1"),
            "--set agent.realtime.prio=1: agent.realtime.prio: unknown key");
  // From a file: the file is named.
  const auto f = (std::filesystem::temp_directory_path() / "pingpose_agent_rt.yaml").string();
  std::ofstream(f) << "agent:\n  realtime:\n    priority: -5\n";
  auto c = loadAgentConfig(f);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error(), f + ": agent.realtime.priority: must be in 0..99");
  // validate() names the full key.
  AgentConfig v;
  v.realtime.cpus = {3, 3};
  EXPECT_EQ(v.validate().value_or(""), "agent.realtime.cpus: CPU 3 listed twice");
  v.realtime.cpus = {};
  v.realtime.priority = 120;
  EXPECT_EQ(v.validate().value_or(""), "agent.realtime.priority: must be in 0..99");
}

// Each setting the process may not have gets one line naming its key, the error and what to
// grant, and is left as it was; the rest goes on.
TEST(AgentRealtime, UnprivilegedFallsBackWithOneMessagePerSetting) {
  const ChildResult r = runUnprivileged([] {
    RealtimeOptions o;
    o.priority = 50;
    o.lock_memory = kRealMlock;
    o.cpus = {1023};  // no such CPU here
    o.prefault_stack_kb = 64;
    RealtimeReport rep;
    if (lockProcessMemory(o, &rep)) return 10;
    if (applyLoopThreadSettings(o, &rep)) return 11;
    for (const auto& f : rep.failed) std::fprintf(stderr, "%s\n", f.c_str());
    if (rep.fifo || sched_getscheduler(0) != SCHED_OTHER) return 12;
    if (rep.applied != std::vector<std::string>{"stack 64 KiB pre-faulted"}) return 13;
    return rep.failed.size() == (kRealMlock ? 3u : 2u) ? 0 : 14;
  });
  if (r.exit_code == kCannotDrop) GTEST_SKIP() << "cannot drop privileges here";
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(countOf(r.err, "\n"), kRealMlock ? 3 : 2) << r.err;
  EXPECT_NE(r.err.find("agent.realtime.priority: cannot run the loop thread at SCHED_FIFO "
                       "priority 50: Operation not permitted; grant CAP_SYS_NICE or an "
                       "RLIMIT_RTPRIO of at least 50 (now 0;"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("continuing with normal scheduling"), std::string::npos) << r.err;
  if (kRealMlock) {
    EXPECT_NE(r.err.find("agent.realtime.lock_memory: mlockall(MCL_CURRENT | MCL_FUTURE): "),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("grant CAP_IPC_LOCK or an RLIMIT_MEMLOCK"), std::string::npos) << r.err;
  }
  EXPECT_NE(r.err.find("agent.realtime.cpus: cannot pin the loop thread to CPUs 1023: Invalid "
                       "argument"),
            std::string::npos)
      << r.err;
}

TEST(AgentRealtime, RequiredStopsAtTheFirstSettingThatCannotBeApplied) {
  const ChildResult r = runUnprivileged([] {
    RealtimeOptions o;
    o.priority = 10;
    o.required = true;
    RealtimeReport rep;
    const auto error = applyLoopThreadSettings(o, &rep);
    if (!error) return 10;
    std::fprintf(stderr, "%s\n", error->c_str());
    return rep.applied.empty() ? 0 : 11;  // the stack comes after the priority
  });
  if (r.exit_code == kCannotDrop) GTEST_SKIP() << "cannot drop privileges here";
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.rfind("agent.realtime.priority: cannot run the loop thread", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("; stopping (agent.realtime.required)"), std::string::npos) << r.err;
}

// The agent itself: one line for the setting, then it flies on (or, required, stops with 2).
TEST(AgentRealtime, AgentWithoutPrivilegesSaysSoAndRuns) {
  auto run = [](const char* required) {
    return runUnprivileged([required] {
      execl(PINGPOSE_AGENT_BIN, PINGPOSE_AGENT_BIN, "--sim", "--realtime", "--no-link", "--no-log",
            "--seconds", "0.2", "--set", "agent.realtime.priority=20", "--set", required,
            static_cast<char*>(nullptr));
      return 20;
    });
  };
  const ChildResult soft = run("agent.realtime.required=false");
  if (soft.exit_code == kCannotDrop) GTEST_SKIP() << "cannot drop privileges here";
  EXPECT_EQ(soft.exit_code, 0) << soft.err;
  EXPECT_EQ(countOf(soft.err, "agent.realtime"), 1) << soft.err;
  // (Other lines may come from libraries that could not lock memory either.)
  EXPECT_NE(soft.err.find("pingpose-agent: agent.realtime.priority: cannot run the loop thread "
                          "at SCHED_FIFO priority 20: Operation not permitted"),
            std::string::npos)
      << soft.err;
  const ChildResult hard = run("agent.realtime.required=true");
  EXPECT_EQ(hard.exit_code, 2) << hard.err;
  EXPECT_NE(hard.err.find("; stopping (agent.realtime.required)"), std::string::npos) << hard.err;
}

TEST(AgentRealtime, PrefaultLargerThanTheStackIsRefusedNotACrash) {
  RealtimeOptions o;
  o.prefault_stack_kb = 4096;
  RealtimeReport rep;
  // A thread with a 1 MiB stack: 4 MiB would run off its end.
  std::optional<std::string> error;
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, 1 << 20);
  struct Args {
    RealtimeOptions* o;
    RealtimeReport* rep;
    std::optional<std::string>* error;
  } args{&o, &rep, &error};
  pthread_t t;
  ASSERT_EQ(pthread_create(
                &t, &attr,
                [](void* p) -> void* {
                  auto* a = static_cast<Args*>(p);
                  *a->error = applyLoopThreadSettings(*a->o, a->rep);
                  return nullptr;
                },
                &args),
            0);
  pthread_join(t, nullptr);
  pthread_attr_destroy(&attr);
  EXPECT_FALSE(error);
  ASSERT_EQ(rep.failed.size(), 1u);
  EXPECT_EQ(rep.failed[0].rfind("agent.realtime.prefault_stack_kb: 4096 KiB is more than half "
                                "the loop thread's stack (1024 KiB)",
                                0),
            0u)
      << rep.failed[0];
}

// Scheduling policy of each thread of a process (SCHED_OTHER 0, SCHED_FIFO 1), from
// /proc/PID/task/TID/stat (field 41).
std::map<int, int> threadPolicies(pid_t pid) {
  std::map<int, int> out;
  const auto dir = std::filesystem::path("/proc") / std::to_string(pid) / "task";
  std::error_code ec;
  for (const auto& t : std::filesystem::directory_iterator(dir, ec)) {
    std::ifstream in(t.path() / "stat");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto paren = text.rfind(')');
    if (paren == std::string::npos) continue;
    std::istringstream fields(text.substr(paren + 2));  // from field 3, the state
    std::string f;
    for (int k = 3; k <= 41 && fields >> f; ++k)
      if (k == 41) out[std::stoi(t.path().filename().string())] = std::stoi(f);
  }
  return out;
}

// Live, with the link and the log: the loop thread (main's) runs SCHED_FIFO, the link
// server's and the log writer's threads keep normal scheduling.
TEST(AgentRealtime, OnlyTheLoopThreadGetsThePriority) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root for SCHED_FIFO";
  const auto dir = std::filesystem::temp_directory_path() / "pingpose_agent_rt_threads";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string log = (dir / "agent.ppsession").string();
  const std::string out = (dir / "agent.txt").string();
  const pid_t pid = fork();
  if (pid == 0) {
    setenv("XDG_CONFIG_HOME", dir.c_str(), 1);  // the link key it creates goes there
    const int fd = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    dup2(fd, 1);
    dup2(fd, 2);
    execl(PINGPOSE_AGENT_BIN, PINGPOSE_AGENT_BIN, "--sim", "--realtime", "--listen", "127.0.0.1:0",
          "--log", log.c_str(), "--seconds", "10", "--set", "agent.realtime.priority=10",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  ASSERT_GT(pid, 0);
  const std::string said = "loop thread: SCHED_FIFO priority 10, OpenCV on this thread only";
  auto output = [&] {
    std::ifstream in(out);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  std::map<int, int> policies;
  // Until the loop runs and has said so (the line follows the setting; slower under a
  // sanitizer), at most 10 s.
  for (int i = 0; i < 200; ++i) {
    policies = threadPolicies(pid);
    if (policies[pid] == SCHED_FIFO && output().find(said) != std::string::npos) break;
    usleep(50000);
  }
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  const std::string text = output();
  EXPECT_EQ(policies[pid], SCHED_FIFO) << text;
  int others = 0;
  for (const auto& [tid, policy] : policies) {
    if (tid == pid) continue;
    EXPECT_EQ(policy, SCHED_OTHER) << "thread " << tid;
    ++others;
  }
  EXPECT_GE(others, 2) << "the link's and the log's threads";
  EXPECT_NE(text.find(said), std::string::npos) << text;
}

// A wall clock that wakes when told: tick 5 a frame and a bit late, the others on time.
class ScriptedClock final : public Clock {
 public:
  std::uint64_t nowUs() const override { return now_us_; }
  void waitUntilUs(std::uint64_t t) override {
    now_us_ = std::max(now_us_, t + (waits_++ == 5 ? 20000 : 0));
  }
  bool realtime() const override { return true; }

 private:
  std::uint64_t now_us_ = 0;
  int waits_ = 0;
};

TEST(AgentRealtime, TickLatenessIsTheStartAfterTheFrameTime) {
  auto c = loadAgentConfig(defaultConfigPath());
  ASSERT_TRUE(c.ok()) << c.error();
  auto fly = [&](Clock* clock) {
    SimWorld world(c.value(), c->sim);
    SimCamera camera(&world);
    SimVehicle vehicle(&world);
    Agent agent(c.value(), &camera, &vehicle, clock);
    for (int i = 0; i < 10; ++i) {
      const auto t_us = frameTimeUs(static_cast<std::uint64_t>(i), c->camera.rate_hz);
      clock->waitUntilUs(t_us);
      agent.tick(true, t_us);
    }
    return agent.timing();
  };
  ScriptedClock scripted;
  const AgentTiming late = fly(&scripted);
  EXPECT_EQ(late.lateness.count(), 10u);
  EXPECT_EQ(late.lateness.max(), 20000.0);
  EXPECT_EQ(late.ticks_late_over_one_frame, 1u);  // tick 6 starts 3.3 ms late: not counted
  LockstepClock lockstep;
  const AgentTiming none = fly(&lockstep);
  EXPECT_EQ(none.lateness.count(), 0u);
  EXPECT_EQ(none.ticks_late_over_one_frame, 0u);
}

}  // namespace
}  // namespace pingpose::agent

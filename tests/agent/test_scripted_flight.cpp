// The README's scripted flight against the real agent: pingpose-agent (simulator, real time)
// and pingpose-ctl as child processes on loopback, the flight flown by `pingpose-ctl fly`.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using SteadyClock = std::chrono::steady_clock;

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A child process with stdout and stderr in files.
class Child {
 public:
  Child(std::vector<std::string> args, const fs::path& dir, const std::string& name)
      : out_(dir / (name + ".out")), err_(dir / (name + ".err")) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string out = out_.string(), err = err_.string();
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Child() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  bool started() const { return pid_ > 0; }
  bool running() const { return pid_ > 0 && !status_; }
  std::string out() const { return readFile(out_); }
  std::string err() const { return readFile(err_); }
  void signal(int sig) const {
    if (running()) ::kill(pid_, sig);
  }
  // The exit status (128 + signal if killed by one), or nullopt if still running at the
  // deadline.
  std::optional<int> waitUntil(SteadyClock::time_point deadline) {
    while (running()) {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        break;
      }
      if (r < 0 || SteadyClock::now() >= deadline) return std::nullopt;
      std::this_thread::sleep_for(10ms);
    }
    return status_;
  }

 private:
  fs::path out_, err_;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

// Runs pingpose-ctl to completion (bounded); {exit status or -1, stdout, stderr}.
struct CtlRun {
  int status = -1;
  std::string out, err;
};
CtlRun ctl(const std::vector<std::string>& args, const fs::path& dir,
           SteadyClock::time_point deadline) {
  std::vector<std::string> argv{PINGPOSE_CTL_PATH};
  argv.insert(argv.end(), args.begin(), args.end());
  Child c(argv, dir, "ctl");
  CtlRun r;
  if (!c.started()) return r;
  r.status = c.waitUntil(deadline).value_or(-1);
  r.out = c.out();
  r.err = c.err();
  return r;
}

// The script of the README's `pingpose-ctl fly '...'` line, so the test flies what it says.
std::string readmeScript() {
  std::ifstream in(std::string(PINGPOSE_RESOURCE_DIR) + "/../README.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(R"(pingpose-ctl fly '([^']+)')"))) return {};
  return m[1].str();
}

TEST(ScriptedFlight, TheReadmeFlightCompletesAgainstTheRealAgent) {
  const std::string script = readmeScript();
  ASSERT_FALSE(script.empty()) << "no `pingpose-ctl fly '...'` line in README.md";
  const int steps = static_cast<int>(std::count(script.begin(), script.end(), ';')) + 1;
  const auto test_deadline = SteadyClock::now() + 60s;
  const fs::path dir =
      fs::temp_directory_path() / ("pingpose_scripted_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string key = (dir / "link.key").string();
  {
    const int fd = ::open(key.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
    ASSERT_GE(fd, 0);
    std::string hex;
    for (int i = 0; i < 32; ++i) {
      char b[3];
      std::snprintf(b, sizeof b, "%02x", (i * 37 + 11) & 0xff);
      hex += b;
    }
    hex += "\n";
    ASSERT_EQ(::write(fd, hex.data(), hex.size()), static_cast<ssize_t>(hex.size()));
    ::close(fd);
  }

  Child agent({PINGPOSE_AGENT_BIN, "--sim", "--realtime", "--no-log", "--listen", "127.0.0.1:0",
               "--key", key},
              dir, "agent");
  ASSERT_TRUE(agent.started());
  // "pingpose-agent: link on 127.0.0.1:0 (port N), key ..."
  const std::regex link_line(R"(link on \S+ \(port (\d+)\))");
  std::smatch m;
  std::string out;
  const auto up_deadline = std::min(test_deadline, SteadyClock::now() + 15s);
  while (!std::regex_search(out = agent.out(), m, link_line) && agent.running() &&
         SteadyClock::now() < up_deadline) {
    agent.waitUntil(SteadyClock::now() + 20ms);
  }
  ASSERT_TRUE(std::regex_search(out, m, link_line)) << "no link line from the agent\nstdout:\n"
                                                    << out << "\nstderr:\n"
                                                    << agent.err();
  const std::string address = "127.0.0.1:" + m[1].str();

  const CtlRun fly = ctl({"--agent", address, "--key", key, "fly", script}, dir,
                         std::min(test_deadline, SteadyClock::now() + 45s));
  EXPECT_EQ(fly.status, 0) << "fly stdout:\n"
                           << fly.out << "fly stderr:\n"
                           << fly.err << "agent stderr:\n"
                           << agent.err();
  EXPECT_NE(fly.out.find("take-off 0.8: done"), std::string::npos) << fly.out;
  char last[64];
  std::snprintf(last, sizeof last, "[%d/%d] land: done", steps, steps);
  EXPECT_NE(fly.out.find(last), std::string::npos) << fly.out;

  const CtlRun status = ctl({"--agent", address, "--key", key, "status", "--json"}, dir,
                            std::min(test_deadline, SteadyClock::now() + 6s));
  EXPECT_EQ(status.status, 0) << status.err;
  EXPECT_NE(status.out.find("\"state\":\"landed\""), std::string::npos) << status.out;
  EXPECT_NE(status.out.find("\"link\":{\"received\":"), std::string::npos) << status.out;

  agent.signal(SIGTERM);
  const auto agent_status = agent.waitUntil(SteadyClock::now() + 5s);
  ASSERT_TRUE(agent_status) << "the agent did not exit on SIGTERM";
  EXPECT_EQ(*agent_status, 0) << agent.err();
  fs::remove_all(dir);
}

}  // namespace

// A command captured in one run of the real agent binary, replayed from another socket after
// the agent restarted on the same port with the same key, within seconds of its stamp, must
// not act: it is bound to the first run's session (PROTOCOL.md, "Sessions").
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>

#include "pingpose/protocol/auth.hpp"
#include "pingpose/protocol/link.hpp"

namespace pingpose::agent {
namespace {

namespace fs = std::filesystem;
namespace asio = boost::asio;
using namespace std::chrono_literals;

// Records the datagrams a link sends, passing them on.
class Capture final : public protocol::DatagramFilter {
 public:
  std::vector<std::vector<std::uint8_t>> sent;
  void send(std::span<const std::uint8_t> d, const protocol::Endpoint& to,
            const protocol::EmitFn& emit) override {
    sent.emplace_back(d.begin(), d.end());
    emit(d, to);
  }
};

class AgentProcess {
 public:
  AgentProcess(std::uint16_t port, const std::string& key, const fs::path& out) {
    pid_ = ::fork();
    if (pid_ == 0) {
      const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      const std::string listen = "127.0.0.1:" + std::to_string(port);
      ::execl(PINGPOSE_AGENT_BIN, PINGPOSE_AGENT_BIN, "--sim", "--realtime", "--no-log", "--listen",
              listen.c_str(), "--key", key.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~AgentProcess() { stop(); }
  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

std::uint16_t freePort() {
  asio::io_context io;
  asio::ip::udp::socket s(io, asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  return s.local_endpoint().port();
}

// Runs the link until pred holds, at most limit of wall time (the agent runs in real time).
bool pump(asio::io_context& io, protocol::GroundLink& gs, const std::function<bool()>& pred,
          std::chrono::milliseconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    io.run_for(5ms);
    io.restart();
    gs.tick();
  }
  return true;
}

std::optional<protocol::Ack> send(asio::io_context& io, protocol::GroundLink& gs,
                                  const protocol::CommandBody& body) {
  std::optional<protocol::Ack> ack;
  bool done = false;
  gs.sendCommand(body, [&](const std::optional<protocol::Ack>& a) {
    ack = a;
    done = true;
  });
  pump(
      io, gs, [&] { return done; }, 5000ms);
  return ack;
}

TEST(ReplayAcrossRestart, ACapturedArmFromTheLastRunIsRefused) {
  const fs::path dir = fs::temp_directory_path() / ("pingpose_replay_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string key_path = (dir / "link.key").string();
  protocol::Key key{};
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<std::uint8_t>(7 * i + 1);
  {
    std::ofstream(key_path, std::ios::binary)
        .write(reinterpret_cast<const char*>(key.data()), static_cast<std::streamsize>(key.size()));
  }
  ::chmod(key_path.c_str(), 0600);
  const std::uint16_t port = freePort();

  asio::io_context io;
  protocol::GroundLinkConfig gc;
  gc.agent_port = port;
  Capture capture;
  std::vector<std::uint8_t> arm_datagram;
  std::uint64_t first_session = 0;
  {
    AgentProcess agent(port, key_path, dir / "agent1.txt");
    protocol::GroundLink gs(io, gc, key);
    gs.setSendFilter(&capture);
    ASSERT_FALSE(gs.open());
    ASSERT_TRUE(pump(
        io, gs, [&] { return gs.diagnose().status == protocol::AgentLinkStatus::kConnected; },
        10000ms))
        << gs.diagnose().text;
    first_session = *gs.stats().session_id;
    auto arm = send(io, gs, protocol::ArmCmd{});
    ASSERT_TRUE(arm);
    ASSERT_EQ(arm->status, protocol::AckStatus::kAccepted) << arm->reason;
    for (const auto& d : capture.sent)
      if (d.size() > 2 && d[2] == static_cast<std::uint8_t>(protocol::MessageType::kCommand))
        arm_datagram = d;
    ASSERT_FALSE(arm_datagram.empty());
    auto disarm = send(io, gs, protocol::DisarmCmd{});
    ASSERT_TRUE(disarm);
    ASSERT_EQ(disarm->status, protocol::AckStatus::kAccepted) << disarm->reason;
    agent.stop();
  }

  AgentProcess agent(port, key_path, dir / "agent2.txt");
  protocol::GroundLink gs(io, gc, key);
  ASSERT_FALSE(gs.open());
  ASSERT_TRUE(pump(
      io, gs,
      [&] {
        return gs.diagnose().status == protocol::AgentLinkStatus::kConnected &&
               gs.latestState().has_value();
      },
      10000ms))
      << gs.diagnose().text;
  EXPECT_NE(*gs.stats().session_id, first_session);
  ASSERT_EQ(gs.latestState()->flight_state, FlightState::kIdle);

  // The replay, seconds after its stamp, from a socket of its own.
  asio::ip::udp::socket attacker(io, asio::ip::udp::v4());
  attacker.send_to(asio::buffer(arm_datagram),
                   asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  const auto bad_tag = static_cast<std::size_t>(protocol::DropReason::kBadTag) - 1;
  ASSERT_TRUE(pump(
      io, gs,
      [&] {
        const auto& s = gs.stats().agent_link_stats;
        return s && s->dropped.size() > bad_tag && s->dropped[bad_tag] >= 1;
      },
      5000ms))
      << "the agent never counted the replay";
  // Two more state messages later the vehicle is still idle.
  const std::uint64_t seen = gs.stats().states_received;
  ASSERT_TRUE(pump(
      io, gs, [&] { return gs.stats().states_received >= seen + 30; }, 3000ms));
  EXPECT_EQ(gs.latestState()->flight_state, FlightState::kIdle);
  agent.stop();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pingpose::agent

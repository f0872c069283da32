// pingpose-ctl: commands and telemetry from the command line; a ground station like the GUI
// (it sends heartbeats while it runs). Exit status: 0 acked as accepted (or in progress /
// done), 1 rejected (reason on stderr), 2 timeout or bad arguments.
#include <unistd.h>
#include <boost/asio/io_context.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "pingpose/protocol/auth.hpp"
#include "pingpose/protocol/json.hpp"
#include "pingpose/protocol/link.hpp"
#include "pingpose/session/writer.hpp"

namespace pp = pingpose::protocol;

namespace {

constexpr int kExitAccepted = 0;
constexpr int kExitRejected = 1;
constexpr int kExitTimeout = 2;

std::atomic<bool> g_interrupted{false};
void onSignal(int) {
  g_interrupted = true;
}

const char* kUsage =
    "usage: pingpose-ctl [--agent HOST:PORT] [--key FILE] [--json] COMMAND\n"
    "  status                      latest state (one JSON object with --json)\n"
    "  arm | disarm | land | hold | estop\n"
    "  take-off H                  height in metres\n"
    "  setpoint X Y Z YAW          world frame, metres and radians\n"
    "  gains AXIS KP KI KD [MIN MAX ILIM]   AXIS: roll pitch yaw thrust\n"
    "  thumbnails RATE_HZ W H      camera thumbnails (rate 0 = off)\n"
    "  colour HMIN HMAX SMIN VMIN  marker colour thresholds (degrees, [0,1])\n"
    "  get-config                  print the agent's configuration (YAML)\n"
    "  watch [--json] [--seconds N]  print state messages (N seconds, or until Ctrl-C)\n"
    "  record FILE [--seconds N]   record telemetry to a session file (docs/session-format.md)\n"
    "defaults: --agent 127.0.0.1:14650, --key $XDG_CONFIG_HOME/pingpose/link.key\n"
    "exit status: 0 accepted, 1 rejected, 2 timeout or bad arguments\n";

int badArgs(const std::string& message) {
  std::cerr << "pingpose-ctl: " << message << "\n" << kUsage;
  return kExitTimeout;
}

std::optional<double> parseNumber(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size()) return std::nullopt;
  return v;
}

// "host:port" or "[v6]:port".
bool parseHostPort(const std::string& s, std::string* host, std::uint16_t* port) {
  const auto colon = s.rfind(':');
  if (colon == std::string::npos || colon == 0) return false;
  std::string h = s.substr(0, colon);
  if (h.size() > 2 && h.front() == '[' && h.back() == ']') h = h.substr(1, h.size() - 2);
  const auto p = parseNumber(s.substr(colon + 1));
  if (!p || *p < 1 || *p > 65535 || *p != std::floor(*p)) return false;
  *host = h;
  *port = static_cast<std::uint16_t>(*p);
  return true;
}

std::string summary(const pp::StateMessage& s) {
  constexpr double kDeg = 180.0 / M_PI;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "state %s  t %.3f s  pose %s  conf %.2f\n"
                "position (%.3f, %.3f, %.3f) m  rpy (%.1f, %.1f, %.1f) deg  velocity (%.2f, "
                "%.2f, %.2f) m/s\n"
                "setpoint (%.3f, %.3f, %.3f) m yaw %.1f deg  motors %s  thrust %.2f N\n",
                pp::toString(s.flight_state), static_cast<double>(s.time_us) * 1e-6,
                s.pose_valid ? "valid" : "invalid", s.confidence, s.position_m[0], s.position_m[1],
                s.position_m[2], s.rpy_rad[0] * kDeg, s.rpy_rad[1] * kDeg, s.rpy_rad[2] * kDeg,
                s.velocity_m_s[0], s.velocity_m_s[1], s.velocity_m_s[2], s.setpoint_position_m[0],
                s.setpoint_position_m[1], s.setpoint_position_m[2], s.setpoint_yaw_rad * kDeg,
                s.command.motors_on ? "on" : "off", s.command.thrust_n);
  return buf;
}

struct Options {
  std::string host = "127.0.0.1";
  std::uint16_t port = pp::kDefaultPort;
  std::string key_path;
  bool json = false;
  std::optional<double> seconds;
  std::vector<std::string> words;  // command and its arguments
};

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  opt.key_path = pp::defaultKeyPath();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::optional<std::string> {
      if (i + 1 >= argc) return std::nullopt;
      return std::string(argv[++i]);
    };
    if (a == "--agent") {
      auto v = next();
      if (!v || !parseHostPort(*v, &opt.host, &opt.port)) return badArgs("--agent takes HOST:PORT");
    } else if (a == "--key") {
      auto v = next();
      if (!v) return badArgs("--key takes a file name");
      opt.key_path = *v;
    } else if (a == "--json") {
      opt.json = true;
    } else if (a == "--seconds") {
      auto v = next();
      auto n = v ? parseNumber(*v) : std::nullopt;
      if (!n || !(*n > 0)) return badArgs("--seconds takes a positive number");
      opt.seconds = *n;
    } else if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return kExitAccepted;
    } else if (a.size() > 1 && a[0] == '-' && !parseNumber(a)) {
      return badArgs("unknown option " + a);
    } else {
      opt.words.push_back(a);
    }
  }
  if (opt.words.empty()) return badArgs("no command");
  const std::string cmd = opt.words[0];
  std::vector<double> nums;
  for (std::size_t i = 1; i < opt.words.size(); ++i) {
    if ((cmd == "gains" || cmd == "record") && i == 1) continue;
    auto n = parseNumber(opt.words[i]);
    if (!n) return badArgs(cmd + ": '" + opt.words[i] + "' is not a number");
    nums.push_back(*n);
  }
  const std::size_t nargs = opt.words.size() - 1;
  auto wantArgs = [&](std::size_t n) { return nargs == n; };

  std::optional<pp::CommandBody> body;
  if (cmd == "status" || cmd == "watch") {
    if (!wantArgs(0)) return badArgs(cmd + " takes no arguments");
  } else if (cmd == "record") {
    if (!wantArgs(1)) return badArgs("record takes the session FILE");
  } else if (cmd == "arm" || cmd == "disarm" || cmd == "land" || cmd == "hold" || cmd == "estop" ||
             cmd == "get-config") {
    if (!wantArgs(0)) return badArgs(cmd + " takes no arguments");
    if (cmd == "arm") body = pp::ArmCmd{};
    if (cmd == "disarm") body = pp::DisarmCmd{};
    if (cmd == "land") body = pp::LandCmd{};
    if (cmd == "hold") body = pp::HoldCmd{};
    if (cmd == "estop") body = pp::EmergencyStopCmd{};
    if (cmd == "get-config") body = pp::GetConfigCmd{};
  } else if (cmd == "take-off") {
    if (!wantArgs(1)) return badArgs("take-off takes the height H in metres");
    body = pp::TakeOffCmd{nums[0]};
  } else if (cmd == "setpoint") {
    if (!wantArgs(4)) return badArgs("setpoint takes X Y Z YAW");
    body = pp::SetSetpointCmd{nums[0], nums[1], nums[2], nums[3]};
  } else if (cmd == "gains") {
    if (!wantArgs(4) && !wantArgs(7)) return badArgs("gains takes AXIS KP KI KD [MIN MAX ILIM]");
    auto axis = pp::axisFromString(opt.words[1]);
    if (!axis) return badArgs("gains: AXIS is one of roll, pitch, yaw, thrust");
    pp::SetGainsCmd g;
    g.axis = *axis;
    g.kp = nums[0];
    g.ki = nums[1];
    g.kd = nums[2];
    if (nums.size() == 6) {
      g.limits_given = true;
      g.output_min = nums[3];
      g.output_max = nums[4];
      g.integral_limit = nums[5];
    }
    body = g;
  } else if (cmd == "thumbnails") {
    if (!wantArgs(3)) return badArgs("thumbnails takes RATE_HZ W H");
    if (nums[1] < 0 || nums[1] > 65535 || nums[2] < 0 || nums[2] > 65535)
      return badArgs("thumbnails: W and H must be in [0, 65535]");
    body = pp::SetThumbnailsCmd{nums[0], static_cast<std::uint16_t>(nums[1]),
                                static_cast<std::uint16_t>(nums[2])};
  } else if (cmd == "colour") {
    if (!wantArgs(4)) return badArgs("colour takes HMIN HMAX SMIN VMIN");
    body = pp::SetColourThresholdsCmd{nums[0], nums[1], nums[2], nums[3]};
  } else {
    return badArgs("unknown command '" + cmd + "'");
  }

  auto key = pp::loadOrCreateKeyFile(opt.key_path);
  if (!key) {
    std::cerr << "pingpose-ctl: " << key.error() << "\n";
    return kExitTimeout;
  }
  boost::asio::io_context io;
  pp::GroundLinkConfig cfg;
  cfg.agent_host = opt.host;
  cfg.agent_port = opt.port;
  pp::GroundLink link(io, cfg, key.value());
  if (auto e = link.open()) {
    std::cerr << "pingpose-ctl: " << *e << "\n";
    return kExitTimeout;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);

  using SteadyClock = std::chrono::steady_clock;
  auto pump = [&](SteadyClock::time_point deadline, const auto& done) {
    while (!done() && !g_interrupted && SteadyClock::now() < deadline) {
      io.run_one_for(std::chrono::milliseconds(20));
      link.tick();
    }
  };

  if (cmd == "status") {
    pump(SteadyClock::now() + std::chrono::seconds(3),
         [&] { return link.latestState().has_value(); });
    if (!link.latestState()) {
      std::cerr << "pingpose-ctl: no state from " << opt.host << ":" << opt.port << " within 3 s\n";
      return kExitTimeout;
    }
    std::cout << (opt.json ? pp::stateToJson(*link.latestState()) + "\n"
                           : summary(*link.latestState()));
    return kExitAccepted;
  }

  if (cmd == "watch") {
    std::uint64_t printed = 0;
    link.onState([&](const pp::StateMessage& s) {
      if (opt.json)
        std::cout << pp::stateToJson(s) << "\n";
      else
        std::cout << summary(s) << "\n";
      std::cout.flush();
      ++printed;
    });
    link.onEvent([&](const pp::Event& e) {
      if (!opt.json) std::cout << "[" << pp::toString(e.severity) << "] " << e.text << "\n";
    });
    const auto deadline =
        opt.seconds ? SteadyClock::now() +
                          std::chrono::microseconds(static_cast<std::int64_t>(*opt.seconds * 1e6))
                    : SteadyClock::time_point::max();
    pump(deadline, [] { return false; });
    if (printed == 0) {
      std::cerr << "pingpose-ctl: no state from " << opt.host << ":" << opt.port << "\n";
      return kExitTimeout;
    }
    return kExitAccepted;
  }

  if (cmd == "record") {
    // Records what the link delivers (decoded messages, reassembled thumbnails), stamped
    // with the receive time; the writer hands records to the kernel within 0.5 s, so a
    // killed recorder loses at most that.
    namespace ps = pingpose::session;
    ps::SessionWriterConfig wcfg;
    wcfg.writer_name = "pingpose-ctl";
    auto created = ps::SessionWriter::create(opt.words[1], wcfg);
    if (!created) {
      std::cerr << "pingpose-ctl: " << created.error() << "\n";
      return kExitTimeout;
    }
    ps::SessionWriter& w = *created.value();
    char host[256] = "";
    ::gethostname(host, sizeof host - 1);
    w.writeMetadata(w.nowUs(), {{"role", "ground_station"},
                                {"host", host},
                                {"agent_address", opt.host + ":" + std::to_string(opt.port)}});
    std::uint64_t states = 0, thumbnails = 0, events = 0;
    link.onState([&](const pp::StateMessage& s) {
      w.writeMessage(w.nowUs(), s);
      ++states;
    });
    link.onEvent([&](const pp::Event& e) {
      w.writeMessage(w.nowUs(), e);
      ++events;
    });
    link.onThumbnail([&](const pp::Thumbnail& t) {
      w.writeThumbnail(w.nowUs(), t);
      ++thumbnails;
    });
    link.onConfig([&](const pp::ConfigText& c) { w.writeConfig(w.nowUs(), c); });
    link.onAnyAck([&](const pp::Ack& a) { w.writeMessage(w.nowUs(), a); });
    // The agent's configuration belongs to the session: ask for it once.
    const pp::CommandBody get_config = pp::GetConfigCmd{};
    const std::uint64_t sent_us = w.nowUs();
    std::uint32_t config_id = 0;
    config_id = link.sendCommand(get_config, [&](const std::optional<pp::Ack>& a) {
      if (!a) w.writeCommandTimeout(w.nowUs(), config_id);
    });
    w.writeCommand(sent_us, pp::Command{config_id, get_config});
    const auto deadline =
        opt.seconds ? SteadyClock::now() +
                          std::chrono::microseconds(static_cast<std::int64_t>(*opt.seconds * 1e6))
                    : SteadyClock::time_point::max();
    pump(deadline, [] { return false; });
    w.close();
    const auto failed = w.stats().failed_records;
    std::cerr << "pingpose-ctl: recorded " << states << " states, " << events << " events, "
              << thumbnails << " thumbnails to " << opt.words[1] << "\n";
    if (failed > 0) {
      std::cerr << "pingpose-ctl: " << failed
                << " records not written: " << w.lastError().value_or("?") << "\n";
      return kExitTimeout;
    }
    if (states == 0) {
      std::cerr << "pingpose-ctl: no state from " << opt.host << ":" << opt.port << "\n";
      return kExitTimeout;
    }
    return kExitAccepted;
  }

  std::optional<pp::Ack> ack;
  bool finished = false;
  std::string config_yaml;
  link.onConfig([&](const pp::ConfigText& c) { config_yaml = c.yaml; });
  link.sendCommand(*body, [&](const std::optional<pp::Ack>& a) {
    ack = a;
    finished = true;
  });
  pump(SteadyClock::time_point::max(), [&] { return finished; });
  if (!ack) {
    std::cerr << "pingpose-ctl: " << cmd << ": no acknowledgement from " << opt.host << ":"
              << opt.port << "\n";
    return kExitTimeout;
  }
  if (opt.json) std::cout << pp::ackToJson(*ack) << "\n";
  if (ack->status == pp::AckStatus::kRejected) {
    std::cerr << "pingpose-ctl: " << cmd << " rejected: " << ack->reason << "\n";
    return kExitRejected;
  }
  if (cmd == "get-config") {
    std::cout << config_yaml;
    if (!config_yaml.empty() && config_yaml.back() != '\n') std::cout << "\n";
  } else if (!opt.json) {
    std::cout << cmd << ": " << pp::toString(ack->status)
              << (ack->reason.empty() ? "" : " (" + ack->reason + ")") << "\n";
  }
  return kExitAccepted;
}

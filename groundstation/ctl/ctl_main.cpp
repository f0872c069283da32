// pingpose-ctl: commands, scripted flights and telemetry from the command line; a ground
// station like the GUI (it sends heartbeats while it runs). PROTOCOL.md, section 8, is its
// manual. Exit status: 0 acked as accepted (or in progress / done), 1 rejected (reason on
// stderr), 2 timeout, no agent, bad arguments or an unusable key file, 130 interrupted (fly).
#include <unistd.h>
#include <boost/asio/io_context.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <iterator>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "pingpose/common/host_port.hpp"
#include "pingpose/common/json.hpp"
#include "pingpose/protocol/auth.hpp"
#include "pingpose/protocol/json.hpp"
#include "pingpose/protocol/link.hpp"
#include "pingpose/session/writer.hpp"

namespace pp = pingpose::protocol;

namespace {

constexpr int kExitAccepted = 0;
constexpr int kExitRejected = 1;
constexpr int kExitTimeout = 2;
constexpr int kExitInterrupted = 130;

// fly: how long take-off and land may take to their final ack, and wait-state's default.
constexpr double kFinalAckTimeoutS = 60.0;
constexpr double kWaitStateTimeoutS = 30.0;
// A diagnosis that cannot get better by waiting (ICMP refused, the agent signs with another
// key) ends a wait once the link has been open this long.
constexpr double kHopelessAfterS = 1.0;

std::atomic<int> g_signal{0};
void onSignal(int s) {
  g_signal = s;
}
bool interrupted() {
  return g_signal != 0;
}

const char* kUsage =
    "usage: pingpose-ctl [--agent HOST:PORT] [--key FILE] [--json] COMMAND\n"
    "  status                      latest state, the agent's link counters and session id,\n"
    "                              its vehicle's autopilot (a vehicle with one)\n"
    "  arm | disarm | land | hold | estop\n"
    "  reset                       leave emergency_stopped or crashed (motors off) for idle\n"
    "  take-off H                  height in metres\n"
    "  setpoint X Y Z YAW_DEG      world frame; X Y Z in metres, yaw in degrees\n"
    "  gains AXIS KP KI KD [MIN MAX INTEGRAL_LIMIT]   AXIS: roll pitch yaw thrust\n"
    "  sim place X Y YAW_DEG       the simulated vehicle on the floor there (a reset)\n"
    "  sim wind on|off             the configured wind, or still air\n"
    "  sim gust SPEED DIR_DEG S    one gust, m/s, blowing towards DIR_DEG in W, S seconds\n"
    "  thumbnails RATE_HZ W H      camera thumbnails (rate 0 = off)\n"
    "  colour HMIN HMAX SMIN VMIN  marker colour thresholds (degrees, [0,1])\n"
    "  get-config                  print the agent's configuration (YAML)\n"
    "  get-schema                  print the configuration schema: every key's type, unit,\n"
    "                              range, default, live or after restart, description (YAML)\n"
    "  watch [--seconds N]         print state messages, events and the autopilot's status\n"
    "                              (N seconds, or until Ctrl-C)\n"
    "  record FILE [--seconds N]   record telemetry to a session file (docs/session-format.md)\n"
    "  fly SCRIPT                  fly a script as one ground station (link kept alive);\n"
    "                              SCRIPT: steps separated by ';' or newlines, '-' reads stdin\n"
    "fly steps: arm | disarm | take-off H | land | hold | setpoint X Y Z YAW_DEG | reset |\n"
    "  estop | wait S | wait-state STATE [TIMEOUT_S]   (take-off and land wait until done)\n"
    "  Ctrl-C stops the script: the vehicle keeps its last command and the agent's\n"
    "  link-loss failsafe takes over\n"
    "--json prints JSON in SI units: metres, seconds, radians (also the yaw given in degrees)\n"
    "defaults: --agent 127.0.0.1:14650, --key $XDG_CONFIG_HOME/pingpose/link.key (never\n"
    "  created here: copy the agent's key, mode 0600)\n"
    "exit status: 0 accepted/done, 1 rejected, 2 timeout, no agent, bad arguments or key file,\n"
    "  130 fly interrupted\n";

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

// Degrees as a person types them -> radians on the wire, wrapped to [-pi, pi].
double yawDegToRad(double deg) {
  return std::remainder(deg, 360.0) * M_PI / 180.0;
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

// LinkStats::dropped[i] counts DropReason code i + 1; codes this build does not know (a newer
// agent) are named by number.
std::string dropName(std::size_t code) {
  if (code >= 1 && code < static_cast<std::size_t>(pp::kDropReasonCount))
    return pp::toString(static_cast<pp::DropReason>(code));
  return "code_" + std::to_string(code);
}

// Text form: only the reasons that dropped something.
std::string linkText(const pp::LinkStats& ls) {
  std::string s = "link: received " + std::to_string(ls.received) + ", accepted " +
                  std::to_string(ls.accepted) + ", duplicate commands " +
                  std::to_string(ls.duplicate_commands) + ", ground stations " +
                  std::to_string(ls.ground_stations) + "; dropped:";
  bool any = false;
  for (std::size_t i = 0; i < ls.dropped.size(); ++i) {
    if (!ls.dropped[i]) continue;
    s += (any ? ", " : " ") + dropName(i + 1) + " " + std::to_string(ls.dropped[i]);
    any = true;
  }
  return s + (any ? "" : " none") + "\n";
}

// JSON form: every reason, zeros included.
std::string linkJson(const pp::LinkStats& ls) {
  pingpose::JsonWriter w;
  w.beginObject();
  w.key("received").value(static_cast<unsigned long long>(ls.received));
  w.key("accepted").value(static_cast<unsigned long long>(ls.accepted));
  w.key("duplicate_commands").value(static_cast<unsigned long long>(ls.duplicate_commands));
  w.key("ground_stations").value(static_cast<unsigned long long>(ls.ground_stations));
  w.key("dropped").beginObject();
  const std::size_t n =
      std::max(ls.dropped.size(), static_cast<std::size_t>(pp::kDropReasonCount - 1));
  for (std::size_t i = 0; i < n; ++i)
    w.key(dropName(i + 1))
        .value(static_cast<unsigned long long>(i < ls.dropped.size() ? ls.dropped[i] : 0));
  w.endObject();
  w.endObject();
  return w.str();
}

bool flying(pingpose::FlightState s) {
  using pingpose::FlightState;
  return s == FlightState::kTakingOff || s == FlightState::kHovering ||
         s == FlightState::kLanding || s == FlightState::kFailsafe;
}

struct Options {
  std::string host = "127.0.0.1";
  std::uint16_t port = pp::kDefaultPort;
  std::string key_path;
  bool json = false;
  std::optional<double> seconds;
  std::vector<std::string> words;  // command and its arguments
};

using SteadyClock = std::chrono::steady_clock;
SteadyClock::time_point after(double seconds) {
  return SteadyClock::now() +
         std::chrono::microseconds(static_cast<std::int64_t>(std::min(seconds, 1e9) * 1e6));
}
double secondsSince(SteadyClock::time_point t) {
  return std::chrono::duration<double>(SteadyClock::now() - t).count();
}

// The ground station of this process: the link and the loop that keeps it alive.
class Station {
 public:
  Station(const Options& opt, const pp::Key& key) {
    cfg_.agent_host = opt.host;
    cfg_.agent_port = opt.port;
    link_ = std::make_unique<pp::GroundLink>(io_, cfg_, key);
  }
  std::optional<std::string> open() {
    opened_ = SteadyClock::now();
    return link_->open();
  }
  pp::GroundLink& link() { return *link_; }

  // Runs the link (heartbeats, retries, receiving) until done() holds (true), the deadline
  // passes or a signal arrives (false). abort_if_hopeless: also stop (false) on a diagnosis
  // that waiting cannot change.
  template <class Done>
  bool pumpUntil(SteadyClock::time_point deadline, const Done& done,
                 bool abort_if_hopeless = false) {
    for (;;) {
      if (done()) return true;
      if (interrupted() || SteadyClock::now() >= deadline) return false;
      if (abort_if_hopeless && hopeless()) return false;
      if (io_.stopped()) io_.restart();
      io_.run_one_for(std::chrono::milliseconds(20));
      link_->tick();
      if (report_changes_) reportChange();
    }
  }

  // No agent listens there, or it signs with another key.
  bool hopeless() const {
    if (secondsSince(opened_) < kHopelessAfterS) return false;
    const auto s = link_->diagnose().status;
    return s == pp::AgentLinkStatus::kNoAgent || s == pp::AgentLinkStatus::kKeyRejected;
  }

  // The diagnosis once it is more than "connecting" (at most agent_timeout_s after open()).
  pp::AgentDiagnosis settledDiagnosis() {
    const auto settled =
        opened_ +
        std::chrono::microseconds(static_cast<std::int64_t>((cfg_.agent_timeout_s + 0.3) * 1e6));
    pumpUntil(settled,
              [&] { return link_->diagnose().status != pp::AgentLinkStatus::kConnecting; });
    return link_->diagnose();
  }

  // While pumping, print changes of the link's diagnosis on stderr (lost, back, no agent).
  void reportChanges(bool on) {
    report_changes_ = on;
    if (on) last_status_ = link_->diagnose().status;
  }

 private:
  void reportChange() {
    const pp::AgentDiagnosis d = link_->diagnose();
    if (d.status == last_status_ || d.status == pp::AgentLinkStatus::kConnecting) return;
    last_status_ = d.status;
    if (d.status == pp::AgentLinkStatus::kConnected && !reported_problem_) return;
    reported_problem_ = d.status != pp::AgentLinkStatus::kConnected;
    std::cerr << "pingpose-ctl: " << d.text << std::endl;
  }

  boost::asio::io_context io_;
  pp::GroundLinkConfig cfg_;
  std::unique_ptr<pp::GroundLink> link_;
  SteadyClock::time_point opened_ = SteadyClock::now();
  bool report_changes_ = false, reported_problem_ = false;
  pp::AgentLinkStatus last_status_ = pp::AgentLinkStatus::kConnecting;
};

// One command to its first ack, or (wait_final) to its final one: done or rejected.
struct CommandOutcome {
  enum class Kind { kAcked, kNoAck, kNoFinalAck, kInterrupted } kind = Kind::kNoAck;
  std::optional<pp::Ack> ack;  // the final (or latest) one
  std::uint32_t command_id = 0;
};

CommandOutcome runCommand(Station& st, const pp::CommandBody& body, bool wait_final,
                          double final_timeout_s) {
  CommandOutcome out;
  // Shared with the link's callbacks, which can outlive this call (late acks, a give-up).
  struct Shared {
    bool answered = false;
    std::optional<pp::Ack> first, final_ack;
    std::uint32_t id = 0;
  };
  const auto shared = std::make_shared<Shared>();
  bool& answered = shared->answered;
  std::optional<pp::Ack>& first = shared->first;
  std::optional<pp::Ack>& final_ack = shared->final_ack;
  std::uint32_t& id = shared->id;
  st.link().onAnyAck([shared](const pp::Ack& a) {
    if (shared->id != 0 && a.command_id == shared->id && a.status != pp::AckStatus::kInProgress)
      shared->final_ack = a;
  });
  id = st.link().sendCommand(body, [shared](const std::optional<pp::Ack>& a) {
    shared->first = a;
    shared->answered = true;
  });
  out.command_id = id;
  // The link gives up after its retries (GroundLinkConfig::max_attempts); the deadline only
  // bounds the loop.
  st.pumpUntil(
      after(10.0), [&] { return answered; }, /*abort_if_hopeless=*/true);
  if (!answered) {
    out.kind = interrupted() ? CommandOutcome::Kind::kInterrupted : CommandOutcome::Kind::kNoAck;
    return out;
  }
  if (!first) return out;  // kNoAck
  out.ack = first;
  out.kind = CommandOutcome::Kind::kAcked;
  if (!wait_final || first->status != pp::AckStatus::kInProgress) return out;
  st.pumpUntil(
      after(final_timeout_s), [&] { return final_ack.has_value(); },
      /*abort_if_hopeless=*/true);
  if (final_ack) {
    out.ack = final_ack;
  } else {
    out.kind =
        interrupted() ? CommandOutcome::Kind::kInterrupted : CommandOutcome::Kind::kNoFinalAck;
  }
  return out;
}

// --- fly ---

struct Step {
  enum class Kind { kCommand, kWait, kWaitState } kind = Kind::kCommand;
  std::string text;  // as typed, whitespace normalised
  std::optional<pp::CommandBody> body;
  bool wait_final = false;  // take-off, land
  double seconds = 0;       // wait; wait-state timeout
  pingpose::FlightState state = pingpose::FlightState::kIdle;
};

const char* kStepList =
    "arm, disarm, take-off H, land, hold, setpoint X Y Z YAW_DEG, reset, estop, wait S, "
    "wait-state STATE [TIMEOUT_S]";

// Parses one step; empty optional with *error set when it is not one.
std::optional<Step> parseStep(const std::string& line, std::string* error) {
  std::istringstream in(line);
  std::vector<std::string> w{std::istream_iterator<std::string>(in),
                             std::istream_iterator<std::string>()};
  Step s;
  for (const auto& word : w) s.text += (s.text.empty() ? "" : " ") + word;
  const std::string& name = w[0];
  const std::size_t nargs = w.size() - 1;
  std::vector<double> nums;
  auto numbers = [&](std::size_t from) {
    for (std::size_t i = from; i < w.size(); ++i) {
      auto n = parseNumber(w[i]);
      if (!n || !std::isfinite(*n)) {
        *error = "'" + w[i] + "' is not a finite number";
        return false;
      }
      nums.push_back(*n);
    }
    return true;
  };
  auto arity = [&](std::size_t n, const char* what) {
    if (nargs == n) return true;
    *error = name + " takes " + what;
    return false;
  };
  if (name == "arm" || name == "disarm" || name == "land" || name == "hold" || name == "reset" ||
      name == "estop") {
    if (!arity(0, "no arguments")) return std::nullopt;
    if (name == "arm") s.body = pp::ArmCmd{};
    if (name == "disarm") s.body = pp::DisarmCmd{};
    if (name == "land") s.body = pp::LandCmd{};
    if (name == "hold") s.body = pp::HoldCmd{};
    if (name == "reset") s.body = pp::ResetCmd{};
    if (name == "estop") s.body = pp::EmergencyStopCmd{};
    s.wait_final = name == "land";
  } else if (name == "take-off") {
    if (!arity(1, "the height H in metres") || !numbers(1)) return std::nullopt;
    s.body = pp::TakeOffCmd{nums[0]};
    s.wait_final = true;
  } else if (name == "setpoint") {
    if (!arity(4, "X Y Z (metres) YAW_DEG (degrees)") || !numbers(1)) return std::nullopt;
    s.body = pp::SetSetpointCmd{nums[0], nums[1], nums[2], yawDegToRad(nums[3])};
  } else if (name == "wait") {
    if (!arity(1, "S, seconds") || !numbers(1)) return std::nullopt;
    if (nums[0] < 0) {
      *error = "wait takes a duration >= 0";
      return std::nullopt;
    }
    s.kind = Step::Kind::kWait;
    s.seconds = nums[0];
  } else if (name == "wait-state") {
    if (nargs != 1 && nargs != 2) {
      *error = "wait-state takes STATE [TIMEOUT_S]";
      return std::nullopt;
    }
    const auto state = pp::flightStateFromString(w[1]);
    if (!state) {
      std::string names;
      for (int i = 0; i < pp::kFlightStateCount; ++i)
        names += std::string(i ? ", " : "") + pp::toString(static_cast<pp::FlightState>(i));
      *error = "'" + w[1] + "' is not a flight state (" + names + ")";
      return std::nullopt;
    }
    if (!numbers(2)) return std::nullopt;
    if (!nums.empty() && !(nums[0] > 0)) {
      *error = "wait-state takes a positive TIMEOUT_S";
      return std::nullopt;
    }
    s.kind = Step::Kind::kWaitState;
    s.state = *state;
    s.seconds = nums.empty() ? kWaitStateTimeoutS : nums[0];
  } else {
    *error = "unknown step '" + name + "' (steps: " + kStepList + ")";
    return std::nullopt;
  }
  return s;
}

// The whole script is checked before anything is sent.
bool parseScript(const std::string& script, std::vector<Step>* steps, std::string* error) {
  std::string line;
  auto take = [&]() {
    const auto hash = line.find('#');  // comments, for scripts in files
    if (hash != std::string::npos) line.erase(hash);
    if (line.find_first_not_of(" \t\r") == std::string::npos) return true;
    std::string why;
    auto s = parseStep(line, &why);
    if (!s) {
      *error = "step " + std::to_string(steps->size() + 1) + " ('" +
               line.substr(line.find_first_not_of(" \t\r")) + "'): " + why;
      return false;
    }
    steps->push_back(std::move(*s));
    return true;
  };
  for (char c : script) {
    if (c == ';' || c == '\n') {
      if (!take()) return false;
      line.clear();
    } else {
      line += c;
    }
  }
  if (!take()) return false;
  if (steps->empty()) {
    *error = "the script has no steps";
    return false;
  }
  return true;
}

struct StepReport {
  std::string status;  // accepted, done, in_progress, rejected, timeout, interrupted, reached
  std::string reason;
  double elapsed_s = 0;
  std::optional<std::uint32_t> command_id;
};

void printStep(const Options& opt, const Step& step, std::size_t index, std::size_t count,
               const StepReport& r) {
  if (opt.json) {
    pingpose::JsonWriter w;
    w.beginObject();
    w.key("type").value("step");
    w.key("index").value(static_cast<unsigned long long>(index));
    w.key("of").value(static_cast<unsigned long long>(count));
    w.key("step").value(step.text);
    if (step.body) {
      const pp::Command c{r.command_id.value_or(0), *step.body};
      w.key("command").value(pp::toString(c.kind()));
      if (r.command_id) w.key("command_id").value(static_cast<unsigned long long>(*r.command_id));
      if (const auto* sp = std::get_if<pp::SetSetpointCmd>(&*step.body)) {
        const double p[3] = {sp->x_m, sp->y_m, sp->z_m};
        w.key("setpoint").beginObject();
        w.key("position").numberArray(p, p + 3);
        w.key("yaw").value(sp->yaw_rad);  // radians, as all JSON output
        w.endObject();
      } else if (const auto* t = std::get_if<pp::TakeOffCmd>(&*step.body)) {
        w.key("height").value(t->height_m);
      }
    } else if (step.kind == Step::Kind::kWaitState) {
      w.key("state").value(pp::toString(step.state));
    }
    w.key("status").value(r.status);
    w.key("reason").value(r.reason);
    w.key("elapsed_s").value(std::round(r.elapsed_s * 1000.0) / 1000.0);
    w.endObject();
    std::cout << w.str() << std::endl;
    return;
  }
  char elapsed[32] = "";
  if (step.wait_final || step.kind == Step::Kind::kWaitState)
    std::snprintf(elapsed, sizeof elapsed, " after %.1f s", r.elapsed_s);
  std::cout << "[" << index << "/" << count << "] " << step.text << ": " << r.status
            << (r.reason.empty() ? "" : " (" + r.reason + ")") << elapsed << std::endl;
}

// What becomes of the vehicle when this station stops talking to it.
std::string leftBehind(const pp::GroundLink& link) {
  const auto& s = link.latestState();
  const std::string state = s ? std::string(" (it is ") + pp::toString(s->flight_state) + ")" : "";
  return "no further commands are sent; the vehicle keeps its last command" + state +
         ", and once this station falls silent the agent's link-loss failsafe takes over "
         "(after flight.link_timeout_s: hold position, then land)";
}

int fly(const Options& opt, Station& st, const std::vector<Step>& steps) {
  pp::GroundLink& link = st.link();
  // Connected (session known) and a state received, or why not.
  const bool up = st.pumpUntil(
      after(3.5),
      [&] {
        return link.diagnose().status == pp::AgentLinkStatus::kConnected &&
               link.latestState().has_value();
      },
      /*abort_if_hopeless=*/true);
  if (!up) {
    if (interrupted()) {
      std::cerr << "pingpose-ctl: fly interrupted before the first step; nothing was sent\n";
      return kExitInterrupted;
    }
    std::cerr << "pingpose-ctl: fly: not connected, nothing sent: " << st.settledDiagnosis().text
              << "\n";
    return kExitTimeout;
  }
  st.reportChanges(true);
  const std::size_t n = steps.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Step& step = steps[i];
    const auto start = SteadyClock::now();
    StepReport r;
    int fail = kExitAccepted;
    std::string why;  // for stderr
    if (step.kind == Step::Kind::kCommand) {
      const CommandOutcome o = runCommand(st, *step.body, step.wait_final, kFinalAckTimeoutS);
      r.command_id = o.command_id;
      if (o.ack) {
        r.status = pp::toString(o.ack->status);
        r.reason = o.ack->reason;
      }
      switch (o.kind) {
        case CommandOutcome::Kind::kAcked:
          if (o.ack->status == pp::AckStatus::kRejected) {
            fail = kExitRejected;
            why = "rejected: " + o.ack->reason;
          }
          break;
        case CommandOutcome::Kind::kNoAck:
          r.status = "timeout";
          r.reason = "no acknowledgement: " + st.settledDiagnosis().text;
          fail = kExitTimeout;
          why = r.reason;
          break;
        case CommandOutcome::Kind::kNoFinalAck: {
          char buf[64];
          std::snprintf(buf, sizeof buf, "not done within %.0f s", kFinalAckTimeoutS);
          r.status = "timeout";
          r.reason = std::string(buf) + (link.agentAlive() ? "" : ": " + link.diagnose().text);
          if (link.latestState())
            r.reason +=
                std::string(" (state ") + pp::toString(link.latestState()->flight_state) + ")";
          fail = kExitTimeout;
          why = r.reason;
          break;
        }
        case CommandOutcome::Kind::kInterrupted:
          r.status = "interrupted";
          fail = kExitInterrupted;
          break;
      }
    } else if (step.kind == Step::Kind::kWait) {
      st.pumpUntil(after(step.seconds), [] { return false; });
      r.status = "done";
      if (interrupted()) {
        r.status = "interrupted";
        fail = kExitInterrupted;
      }
    } else {
      const bool reached = st.pumpUntil(after(step.seconds), [&] {
        return link.latestState() && link.latestState()->flight_state == step.state;
      });
      if (reached) {
        r.status = "reached";
      } else if (interrupted()) {
        r.status = "interrupted";
        fail = kExitInterrupted;
      } else {
        char buf[96];
        std::snprintf(buf, sizeof buf, "not %s within %g s", pp::toString(step.state),
                      step.seconds);
        r.status = "timeout";
        r.reason = buf;
        if (link.latestState())
          r.reason +=
              std::string(": the state is ") + pp::toString(link.latestState()->flight_state);
        if (!link.agentAlive()) r.reason += ": " + link.diagnose().text;
        fail = kExitTimeout;
        why = r.reason;
      }
    }
    r.elapsed_s = secondsSince(start);
    printStep(opt, step, i + 1, n, r);
    if (fail == kExitInterrupted) {
      std::cerr << "pingpose-ctl: fly interrupted at step " << i + 1 << "/" << n << " ("
                << step.text << "): " << leftBehind(link) << "\n";
      return kExitInterrupted;
    }
    if (fail != kExitAccepted) {
      std::cerr << "pingpose-ctl: fly stopped at step " << i + 1 << "/" << n << " (" << step.text
                << "): " << why << "\n";
      if (link.latestState() && flying(link.latestState()->flight_state))
        std::cerr << "pingpose-ctl: " << leftBehind(link) << "\n";
      return fail;
    }
  }
  return kExitAccepted;
}

int noState(Station& st, const std::string& cmd) {
  std::cerr << "pingpose-ctl: " << cmd << ": no state: " << st.settledDiagnosis().text << "\n";
  return kExitTimeout;
}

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
      const auto hp = v ? pingpose::parseHostPort(*v) : std::nullopt;
      if (!hp) return badArgs("--agent takes HOST:PORT (port 1..65535)");
      opt.host = hp->host;
      opt.port = hp->port;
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
  const std::size_t nargs = opt.words.size() - 1;
  auto wantArgs = [&](std::size_t n) { return nargs == n; };
  // The numeric arguments from word `from` on.
  std::vector<double> nums;
  auto numbers = [&](std::size_t from) -> std::optional<std::string> {
    for (std::size_t i = from; i < opt.words.size(); ++i) {
      auto n = parseNumber(opt.words[i]);
      if (!n) return cmd + ": '" + opt.words[i] + "' is not a number";
      nums.push_back(*n);
    }
    return std::nullopt;
  };

  std::optional<pp::CommandBody> body;
  std::vector<Step> script;
  if (cmd == "status" || cmd == "watch") {
    if (!wantArgs(0)) return badArgs(cmd + " takes no arguments");
  } else if (cmd == "record") {
    if (!wantArgs(1)) return badArgs("record takes the session FILE");
  } else if (cmd == "fly") {
    if (!wantArgs(1)) return badArgs("fly takes one SCRIPT argument (quote it), or - for stdin");
    std::string text = opt.words[1];
    if (text == "-") {
      std::ostringstream in;
      in << std::cin.rdbuf();
      text = in.str();
    }
    std::string error;
    if (!parseScript(text, &script, &error)) {
      std::cerr << "pingpose-ctl: fly: " << error << " (nothing was sent)\n";
      return kExitTimeout;
    }
  } else if (cmd == "arm" || cmd == "disarm" || cmd == "land" || cmd == "hold" || cmd == "estop" ||
             cmd == "reset" || cmd == "get-config" || cmd == "get-schema") {
    if (!wantArgs(0)) return badArgs(cmd + " takes no arguments");
    if (cmd == "arm") body = pp::ArmCmd{};
    if (cmd == "disarm") body = pp::DisarmCmd{};
    if (cmd == "land") body = pp::LandCmd{};
    if (cmd == "hold") body = pp::HoldCmd{};
    if (cmd == "estop") body = pp::EmergencyStopCmd{};
    if (cmd == "reset") body = pp::ResetCmd{};
    if (cmd == "get-config") body = pp::GetConfigCmd{};
    if (cmd == "get-schema") body = pp::GetSchemaCmd{};
  } else if (cmd == "take-off") {
    if (!wantArgs(1)) return badArgs("take-off takes the height H in metres");
    if (auto e = numbers(1)) return badArgs(*e);
    body = pp::TakeOffCmd{nums[0]};
  } else if (cmd == "setpoint") {
    if (!wantArgs(4)) return badArgs("setpoint takes X Y Z (metres) YAW_DEG (degrees)");
    if (auto e = numbers(1)) return badArgs(*e);
    if (!std::isfinite(nums[3])) return badArgs("setpoint: YAW_DEG must be finite");
    body = pp::SetSetpointCmd{nums[0], nums[1], nums[2], yawDegToRad(nums[3])};
  } else if (cmd == "gains") {
    if (!wantArgs(4) && !wantArgs(7))
      return badArgs("gains takes AXIS KP KI KD [MIN MAX INTEGRAL_LIMIT]");
    auto axis = pp::axisFromString(opt.words[1]);
    if (!axis) return badArgs("gains: AXIS is one of roll, pitch, yaw, thrust");
    if (auto e = numbers(2)) return badArgs(*e);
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
  } else if (cmd == "sim") {
    // The simulator's operator controls (PROTOCOL.md 5.7); yaw and direction in degrees.
    const std::string what = opt.words.size() > 1 ? opt.words[1] : "";
    pp::SimulatorCmd c;
    if (what == "place" && wantArgs(4)) {
      if (auto e = numbers(2)) return badArgs(*e);
      c.action = pp::SimAction::kPlace;
      c.x_m = nums[0];
      c.y_m = nums[1];
      c.yaw_rad = yawDegToRad(nums[2]);
    } else if (what == "wind" && wantArgs(2) && (opt.words[2] == "on" || opt.words[2] == "off")) {
      c.action = opt.words[2] == "on" ? pp::SimAction::kWindOn : pp::SimAction::kWindOff;
    } else if (what == "gust" && wantArgs(4)) {
      if (auto e = numbers(2)) return badArgs(*e);
      c.action = pp::SimAction::kGust;
      c.speed_m_s = nums[0];
      c.direction_rad = yawDegToRad(nums[1]);
      c.duration_s = nums[2];
    } else {
      return badArgs("sim takes place X Y YAW_DEG | wind on|off | gust SPEED DIR_DEG SECONDS");
    }
    body = c;
  } else if (cmd == "thumbnails") {
    if (!wantArgs(3)) return badArgs("thumbnails takes RATE_HZ W H");
    if (auto e = numbers(1)) return badArgs(*e);
    if (nums[1] < 0 || nums[1] > 65535 || nums[2] < 0 || nums[2] > 65535)
      return badArgs("thumbnails: W and H must be in [0, 65535]");
    body = pp::SetThumbnailsCmd{nums[0], static_cast<std::uint16_t>(nums[1]),
                                static_cast<std::uint16_t>(nums[2])};
  } else if (cmd == "colour") {
    if (!wantArgs(4)) return badArgs("colour takes HMIN HMAX SMIN VMIN");
    if (auto e = numbers(1)) return badArgs(*e);
    body = pp::SetColourThresholdsCmd{nums[0], nums[1], nums[2], nums[3]};
  } else {
    return badArgs("unknown command '" + cmd + "'");
  }

  // The key is the agent's: a ground station never makes one up (it could not talk with it).
  auto key = pp::loadKeyFile(opt.key_path);
  if (!key) {
    std::cerr << "pingpose-ctl: " << key.error();
    if (key.error().find(opt.key_path) == std::string::npos)
      std::cerr << " (" << opt.key_path << ")";
    std::cerr << "\npingpose-ctl: the key is not created here: copy the agent's key file to "
              << opt.key_path << " (mode 0600) or pass --key FILE\n";
    return kExitTimeout;
  }
  Station st(opt, key.value());
  if (auto e = st.open()) {
    std::cerr << "pingpose-ctl: " << *e << "\n";
    return kExitTimeout;
  }
  pp::GroundLink& link = st.link();
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);

  if (cmd == "fly") return fly(opt, st, script);

  if (cmd == "status") {
    // The agent sends its link counters at 1 Hz: wait for both (3 s at most).
    // The agent sends its autopilot status (a vehicle with one) just before the counters.
    st.pumpUntil(
        after(3.0), [&] { return link.latestState().has_value() && link.stats().agent_link_stats; },
        /*abort_if_hopeless=*/true);
    if (!link.latestState()) return noState(st, cmd);
    const pp::GroundLinkStats stats = link.stats();
    const auto& autopilot = link.latestAutopilot();
    if (opt.json) {
      std::string j = pp::stateToJson(*link.latestState());
      j.pop_back();  // the closing brace: status adds the session, counters and autopilot
      j += ",\"session_id\":";
      j += stats.session_id ? "\"" + pp::sessionIdText(*stats.session_id) + "\""
                            : std::string("null");
      j += ",\"link\":";
      j += stats.agent_link_stats ? linkJson(*stats.agent_link_stats) : std::string("null");
      j += ",\"autopilot\":";
      j += autopilot ? pp::autopilotFieldsToJson(*autopilot) : std::string("null");
      std::cout << j << "}\n";
    } else {
      std::cout << summary(*link.latestState());
      std::cout << "session "
                << (stats.session_id ? pp::sessionIdText(*stats.session_id) : "unknown") << "\n";
      std::cout << (stats.agent_link_stats ? linkText(*stats.agent_link_stats)
                                           : "link: no counters from the agent yet\n");
      std::cout << (autopilot ? pp::describe(*autopilot) : std::string("autopilot: none reported"))
                << "\n";
    }
    return kExitAccepted;
  }

  const auto until = opt.seconds ? after(*opt.seconds) : SteadyClock::time_point::max();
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
    link.onAutopilotStatus([&](const pp::AutopilotStatus& a) {
      std::cout << (opt.json ? pp::autopilotToJson(a) : pp::describe(a)) << "\n";
      std::cout.flush();
    });
    st.reportChanges(true);
    st.pumpUntil(until, [] { return false; });
    if (printed == 0) return noState(st, cmd);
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
    link.onAutopilotStatus([&](const pp::AutopilotStatus& a) { w.writeMessage(w.nowUs(), a); });
    // The agent's configuration belongs to the session: ask for it once.
    const pp::CommandBody get_config = pp::GetConfigCmd{};
    const std::uint64_t sent_us = w.nowUs();
    std::uint32_t config_id = 0;
    config_id = link.sendCommand(get_config, [&](const std::optional<pp::Ack>& a) {
      if (!a) w.writeCommandTimeout(w.nowUs(), config_id);
    });
    w.writeCommand(sent_us, pp::Command{config_id, get_config});
    st.reportChanges(true);
    st.pumpUntil(until, [] { return false; });
    w.close();
    const auto failed = w.stats().failed_records;
    std::cerr << "pingpose-ctl: recorded " << states << " states, " << events << " events, "
              << thumbnails << " thumbnails to " << opt.words[1] << "\n";
    if (failed > 0) {
      std::cerr << "pingpose-ctl: " << failed
                << " records not written: " << w.lastError().value_or("?") << "\n";
      return kExitTimeout;
    }
    if (states == 0) return noState(st, cmd);
    return kExitAccepted;
  }

  std::string config_yaml;
  link.onConfig([&](const pp::ConfigText& c) { config_yaml = c.yaml; });
  link.onSchema([&](const pp::ConfigText& c) { config_yaml = c.yaml; });
  if (cmd == "get-schema") {
    // Page by page (PROTOCOL.md 4.2): page 0 says how many; printed as one document.
    std::string keys;
    std::size_t pages = 1;
    for (std::size_t page = 0; page < pages; ++page) {
      config_yaml.clear();
      const CommandOutcome p =
          runCommand(st, pp::GetSchemaCmd{static_cast<std::uint16_t>(page)}, false, 0);
      if (p.kind == CommandOutcome::Kind::kInterrupted) {
        std::cerr << "pingpose-ctl: get-schema: interrupted before an acknowledgement\n";
        return kExitInterrupted;
      }
      if (!p.ack) {
        std::cerr << "pingpose-ctl: get-schema: no acknowledgement: " << st.settledDiagnosis().text
                  << "\n";
        return kExitTimeout;
      }
      if (p.ack->status == pp::AckStatus::kRejected) {
        std::cerr << "pingpose-ctl: get-schema rejected: " << p.ack->reason << "\n";
        return kExitRejected;
      }
      const std::size_t at = config_yaml.find("\npages: ");
      if (page == 0 && at != std::string::npos)
        pages = std::strtoul(config_yaml.c_str() + at + 8, nullptr, 10);
      const std::size_t list = config_yaml.find("\nkeys:\n");
      if (list != std::string::npos) keys += config_yaml.substr(list + 7);
    }
    std::cout << "schema_version: 1\nkeys:\n" << keys;
    return kExitAccepted;
  }
  const CommandOutcome o = runCommand(st, *body, /*wait_final=*/false, 0);
  if (o.kind == CommandOutcome::Kind::kInterrupted) {
    std::cerr << "pingpose-ctl: " << cmd << ": interrupted before an acknowledgement\n";
    return kExitInterrupted;
  }
  if (!o.ack) {
    std::cerr << "pingpose-ctl: " << cmd << ": no acknowledgement: " << st.settledDiagnosis().text
              << "\n";
    return kExitTimeout;
  }
  const pp::Ack& ack = *o.ack;
  if (opt.json) std::cout << pp::ackToJson(ack) << "\n";
  if (ack.status == pp::AckStatus::kRejected) {
    std::cerr << "pingpose-ctl: " << cmd << " rejected: " << ack.reason << "\n";
    return kExitRejected;
  }
  if (cmd == "get-config") {
    std::cout << config_yaml;
    if (!config_yaml.empty() && config_yaml.back() != '\n') std::cout << "\n";
  } else if (!opt.json) {
    std::cout << cmd << ": " << pp::toString(ack.status)
              << (ack.reason.empty() ? "" : " (" + ack.reason + ")") << "\n";
  }
  return kExitAccepted;
}

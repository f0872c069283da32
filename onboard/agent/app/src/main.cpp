// pingpose-agent: the onboard agent. By default it flies the built-in simulator.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <atomic>
#include <csignal>

#include "pingpose/agent/link_server.hpp"
#include "pingpose/agent/onboard_log.hpp"
#include "pingpose/agent/realtime.hpp"
#include "pingpose/agent/runtime.hpp"
#include "pingpose/agent/scenario.hpp"

namespace {

constexpr const char* kUsage = R"(usage: pingpose-agent [options]
  --config FILE        agent configuration (default: resources/config/default.yaml)
  --set KEY=VALUE      override one configuration key (repeatable), e.g. control.roll.kp=0.8
  --sim                fly the built-in simulator (the default)
  --fast               lockstep: simulate as fast as the CPU allows (scenarios' default)
  --realtime           pace the loop to the wall clock (the default without --scenario)
  --listen HOST:PORT   ground-station link address (default 0.0.0.0:14650; with no
                       --scenario only)
  --key FILE           link key (default $XDG_CONFIG_HOME/pingpose/link.key, created 0600)
  --no-link            run without the ground-station link
  --log FILE           onboard log (session file; default
                       $XDG_STATE_HOME/pingpose/logs/agent-UTC.ppsession, without --scenario)
  --no-log             no onboard log
  --seconds N          stop after N seconds of agent time (no scenario)
  --scenario NAME      paper-hover | paper-manual | pattern-loss | link-loss
  --flights N          flights of the scenario (default 10, link/pattern-loss 1)
  --seed S             scenario seed (default 1)
  --hover S            hover length of the scenario, seconds (default 60; loss scenarios 20)
  --report FILE.json   write the scenario report as JSON
  --dump-config        print the effective configuration (after --config and --set) and exit
)";

int fail(const std::string& msg) {
  std::cerr << "pingpose-agent: " << msg << "\n";
  return 2;
}

// agent.realtime (docs/realtime.md) in real time only: lockstep runs use the whole CPU.
// Settings that cannot be applied are reported once each; false when a required one failed.
class LoopRealtime {
 public:
  explicit LoopRealtime(const pingpose::agent::AgentConfig& config)
      : options_(config.realtime), on_(config.clock == pingpose::agent::ClockMode::kRealtime) {
    if (!on_ && options_.any())
      std::cout << "pingpose-agent: agent.realtime not applied: lockstep clock" << std::endl;
  }
  // Before the parts are built.
  bool lockMemory() {
    return !on_ || check(pingpose::agent::lockProcessMemory(options_, &report_));
  }
  // On the loop thread, just before the loop.
  bool applyToThisThread() {
    if (!on_) return true;
    if (!check(pingpose::agent::applyLoopThreadSettings(options_, &report_))) return false;
    std::string what = report_.fifo ? "" : "normal scheduling";
    for (const auto& a : report_.applied) what += (what.empty() ? "" : ", ") + a;
    std::cout << "pingpose-agent: loop thread: " << what << std::endl;
    return true;
  }

 private:
  bool check(const std::optional<std::string>& error) {
    for (; reported_ < report_.failed.size(); ++reported_)
      if (!error) std::cerr << "pingpose-agent: " << report_.failed[reported_] << std::endl;
    if (error) fail(*error);
    return !error;
  }
  pingpose::agent::RealtimeOptions options_;
  bool on_;
  pingpose::agent::RealtimeReport report_;
  std::size_t reported_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  using namespace pingpose;
  using namespace pingpose::agent;
  std::string config_path = defaultConfigPath(), scenario, report_path;
  std::vector<std::string> overrides;
  std::vector<std::string> origins;  // the option each override came from, for errors
  auto add = [&](std::string assignment, std::string origin) {
    overrides.push_back(std::move(assignment));
    origins.push_back(std::move(origin));
  };
  ScenarioOptions options;
  bool flights_given = false, hover_given = false, dump = false, no_link = false, no_log = false;
  std::string log_path;
  std::optional<bool> realtime;
  double seconds = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "pingpose-agent: " << a << " needs " << what << "\n" << kUsage;
        std::exit(2);
      }
      return argv[++i];
    };
    auto number = [&](const char* what) {
      const std::string v = value(what);
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0') {
        std::cerr << "pingpose-agent: " << a << ": '" << v << "' is not a number\n";
        std::exit(2);
      }
      return d;
    };
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--config") {
      config_path = value("a file");
    } else if (a == "--set") {
      const std::string kv = value("KEY=VALUE");
      add(kv, "--set " + kv);
    } else if (a == "--sim") {
      add("camera.source=sim", "--sim");
      add("vehicle=sim", "--sim");
    } else if (a == "--fast") {
      realtime = false;
    } else if (a == "--listen") {
      const std::string address = value("HOST:PORT");
      add("link.listen=" + address, "--listen " + address);
    } else if (a == "--key") {
      const std::string key = value("a file");
      add("link.key_file=" + key, "--key " + key);
    } else if (a == "--no-link") {
      no_link = true;
    } else if (a == "--log") {
      log_path = value("a file");
    } else if (a == "--no-log") {
      no_log = true;
    } else if (a == "--realtime") {
      realtime = true;
    } else if (a == "--seconds") {
      seconds = number("a duration");
    } else if (a == "--scenario") {
      scenario = value("a name");
    } else if (a == "--flights") {
      options.flights = static_cast<int>(number("a count"));
      flights_given = true;
    } else if (a == "--seed") {
      options.seed = static_cast<std::uint64_t>(number("a seed"));
    } else if (a == "--hover") {
      options.hover_s = number("seconds");
      hover_given = true;
    } else if (a == "--dump-config") {
      dump = true;
    } else if (a == "--report") {
      report_path = value("a file");
    } else {
      std::cerr << "pingpose-agent: unknown option " << a << "\n" << kUsage;
      return 2;
    }
  }
  const bool run_realtime = realtime.value_or(scenario.empty());
  add(std::string("agent.clock=") + (run_realtime ? "realtime" : "lockstep"),
      run_realtime ? "--realtime" : "--fast");
  auto config = loadAgentConfig(config_path, overrides, origins);
  if (!config) return fail(config.error());
  if (dump) {
    std::cout << dumpAgentConfig(config.value());
    return 0;
  }

  if (!scenario.empty()) {
    const auto parsed = scenarioFromString(scenario);
    if (!parsed) return fail("unknown scenario '" + scenario + "' (" + scenarioNames() + ")");
    options.scenario = *parsed;
    options.realtime = run_realtime;
    if (*parsed != Scenario::kPaperHover && *parsed != Scenario::kPaperManual) {
      if (!flights_given) options.flights = 1;
      if (!hover_given) options.hover_s = 20.0;
    }
    std::cout << "pingpose-agent: scenario " << scenario << ", " << options.flights
              << " flight(s), seed " << options.seed
              << (run_realtime ? ", real time" : ", lockstep") << std::endl;
    // The scenario builds and flies its flights on this thread.
    LoopRealtime loop_rt(config.value());
    if (!loop_rt.lockMemory() || !loop_rt.applyToThisThread()) return 2;
    auto report = runScenario(config.value(), options);
    if (!report) return fail(report.error());
    std::cout << formatTables(report.value());
    if (!report_path.empty()) {
      std::ofstream out(report_path);
      out << toJson(report.value(), config.value()) << "\n";
      if (!out) return fail(report_path + ": cannot write the report");
      std::cout << "report written to " << report_path << "\n";
    }
    return report->crashes == 0 && report->completed == options.flights ? 0 : 1;
  }

  LoopRealtime loop_rt(config.value());
  if (!loop_rt.lockMemory()) return 2;
  auto runtime = AgentRuntime::create(config.value());
  if (!runtime) return fail(runtime.error());
  AgentRuntime& rt = *runtime.value();
  const LinkOptions& lo = config->link;
  TelemetryBuilder telemetry(&rt.agent(), rt.sim(), lo.thumbnail_rate_hz, lo.thumbnail_width_px,
                             lo.thumbnail_height_px, lo.jpeg_quality);
  std::unique_ptr<OnboardLog> log;
  if (!no_log) {
    auto made = OnboardLog::create(log_path.empty() ? defaultLogPath() : log_path, config.value());
    if (!made) return fail(made.error());
    log = std::move(made.value());
    std::cout << "pingpose-agent: onboard log " << log->path() << std::endl;
  }
  std::unique_ptr<LinkServer> link;
  if (!no_link) {
    auto started = LinkServer::start(config.value(), &rt.agent(), &rt.clock(), &telemetry);
    if (!started) return fail(started.error());
    link = std::move(started.value());
    if (log)
      link->setCommandObserver([l = log.get()](const protocol::Command& c, const protocol::Ack&) {
        l->writeCommand(c);
      });
    std::cout << "pingpose-agent: link on " << config->link.listen << " (port " << link->port()
              << "), key " << (config->link.key_file.empty() ? "default" : config->link.key_file)
              << std::endl;
  }
  std::cout << "pingpose-agent: " << rt.describe() << std::endl;
  // After the link's and the log's threads started: they keep normal scheduling.
  if (!loop_rt.applyToThisThread()) return 2;
  static std::atomic<bool> stop{false};
  std::signal(SIGINT, [](int) { stop = true; });
  std::signal(SIGTERM, [](int) { stop = true; });
  const double period = 1.0 / config->camera.rate_hz;
  for (double t = 0; (seconds <= 0 || t < seconds) && !stop; t += period) {
    if (!rt.step(link ? link->linkAlive() : true)) {
      std::cerr << "pingpose-agent: camera stopped" << std::endl;
      break;
    }
    const TelemetryOutput& out = telemetry.build(rt.agent().last());
    if (link) link->afterTick(rt.agent().last(), out);
    if (log) {
      log->write(out);
      if (link && link->sentLinkStats()) log->writeLinkStats(*link->sentLinkStats());
    }
  }
  link.reset();
  if (log)
    std::cout << "pingpose-agent: onboard log " << log->path() << ": " << log->stats().records
              << " records" << std::endl;
  log.reset();
  const AgentTiming& tm = rt.agent().timing();
  std::printf(
      "timing (us): detect median %.1f p99 %.1f; pose median %.2f; latency median %.1f p99 "
      "%.1f; jitter p99 %.1f; tick lateness p99 %.1f max %.1f\n",
      tm.detect.quantile(0.5), tm.detect.quantile(0.99), tm.pose.quantile(0.5),
      tm.latency.quantile(0.5), tm.latency.quantile(0.99), tm.period_jitter.quantile(0.99),
      tm.lateness.quantile(0.99), tm.lateness.max());
  return 0;
}

#include "pingpose/agent/scenario.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "pingpose/agent/runtime.hpp"
#include "pingpose/common/json.hpp"

namespace pingpose::agent {

namespace {

using Accumulator = MeanStdAccumulator;

const Eigen::Vector3d kHoverPoint(1.6, 0.0, 0.8);
constexpr double kHoverYaw = kPi;
constexpr double kSettle_s = 2.0;  // after reaching hovering, before the hover window

struct FlightAccumulators {
  std::array<Accumulator, 4> hover;
  std::array<Accumulator, 6> estimate;
  int frames = 0, found = 0;
};

void addEstimateError(const TickRecord& r, const FrameTruth& truth, FlightAccumulators* acc) {
  ++acc->frames;
  if (!r.pose_found) return;
  ++acc->found;
  const Eigen::Vector3d dp = r.T_world_body_est.translation() - truth.T_world_body.translation();
  const Eigen::Vector3d rpy_e = rollPitchYaw(r.T_world_body_est.linear());
  const Eigen::Vector3d rpy_t = rollPitchYaw(truth.T_world_body.linear());
  for (int k = 0; k < 3; ++k) acc->estimate[k].add(std::abs(dp[k]));
  for (int k = 0; k < 3; ++k) acc->estimate[3 + k].add(std::abs(wrapAngle(rpy_e[k] - rpy_t[k])));
}

void mergeTiming(const AgentTiming& t, ScenarioReport* rep) {
  rep->detect_us.merge(t.detect);
  rep->pose_us.merge(t.pose);
  rep->control_us.merge(t.control);
  rep->latency_us.merge(t.latency);
  rep->jitter_us.merge(t.period_jitter);
  rep->lateness_us.merge(t.lateness);
  rep->ticks_late_over_one_frame += t.ticks_late_over_one_frame;
}

std::string stateEvent(double t, const std::string& what) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f s: ", t);
  return buf + what;
}

AgentConfig flightConfig(const AgentConfig& base, const ScenarioOptions& o, int index,
                         std::mt19937_64* rng) {
  AgentConfig c = base;
  c.sim.seed = o.seed * 7919 + index;
  c.clock = o.realtime ? ClockMode::kRealtime : ClockMode::kLockstep;
  std::uniform_real_distribution<double> off(-0.05, 0.05), yaw_off(-0.05, 0.05);
  c.sim.start_position_world_m =
      Eigen::Vector3d(kHoverPoint.x() + off(*rng), kHoverPoint.y() + off(*rng), 0.0);
  c.sim.start_yaw_rad = kHoverYaw + yaw_off(*rng);
  return c;
}

// Runs one autonomous flight: arm, take off, hover, land. Hooks for the failure scenarios.
FlightReport autonomousFlight(const AgentConfig& c, const ScenarioOptions& o, int index,
                              ScenarioReport* rep) {
  FlightReport f;
  f.index = index;
  f.seed = c.sim.seed;
  auto made = AgentRuntime::create(c);
  if (!made) {
    f.events.push_back("runtime: " + made.error());
    return f;
  }
  AgentRuntime& rt = *made.value();
  SimWorld& world = *rt.sim();
  Agent& agent = rt.agent();
  FlightAccumulators acc;
  const auto wall0 = std::chrono::steady_clock::now();
  std::uint64_t transitions_seen = 0, vehicle_events_seen = 0;
  double hover_start = -1, landing_started = -1, landed_at = -1;
  const double hover_end_rel = kSettle_s + o.hover_s;
  const double period = 1.0 / c.camera.rate_hz;
  bool armed = false, took_off = false, link_alive = true;
  const double max_time = 1.0 + 30.0 + hover_end_rel + 40.0;
  for (double t = 0; t < max_time; t += period) {
    if (!armed && t >= 0.5) {
      const auto res = agent.flight().arm();
      f.events.push_back(stateEvent(t, res.accepted ? std::string("arm accepted") : res.reason));
      armed = true;
    }
    if (armed && !took_off && t >= 1.0) {
      const auto res = agent.flight().takeOff(kHoverPoint.z());
      // An autopilot over MAVLink takes a few seconds to hand over (stream, mode, arm).
      if (res.accepted || t > (c.vehicle == "mavlink" ? 8.0 : 3.0)) {
        f.events.push_back(
            stateEvent(t, res.accepted ? std::string("take_off accepted") : res.reason));
        took_off = true;
      }
    }
    if (hover_start >= 0 && landing_started < 0) {
      const double rel = t - hover_start;
      if (o.scenario == Scenario::kPatternLoss) world.setPatternHidden(rel >= 5.0 && rel < 7.0);
      if (o.scenario == Scenario::kLinkLoss && rel >= 5.0) link_alive = false;
      if (rel >= hover_end_rel && agent.flight().state() == FlightState::kHovering) {
        const auto res = agent.flight().land();
        f.events.push_back(stateEvent(t, res.accepted ? std::string("land accepted") : res.reason));
        landing_started = t;
      }
    }
    if (!rt.step(link_alive)) break;
    const TickRecord& r = agent.last();
    addEstimateError(r, world.deliveredTruth(), &acc);
    // Every state change of the tick (and of the commands before it), from the flight
    // manager's log, as the telemetry reports them.
    bool hover_reached = false;
    agent.forEachTransitionSince(&transitions_seen, [&](const FlightManager::Transition& tr) {
      f.events.push_back(stateEvent(t, toString(tr).c_str()));
      const FlightState s = tr.to;
      if (s == FlightState::kFailsafe)
        f.failsafe = agent.flight().failsafeReason() == FailsafeReason::kPoseLoss ? "pose_loss"
                                                                                  : "link_loss";
      hover_reached = hover_reached || s == FlightState::kHovering;
      if ((s == FlightState::kLanded || s == FlightState::kIdle) && took_off && landed_at < 0)
        landed_at = t;
    });
    agent.forEachVehicleEventSince(&vehicle_events_seen, [&](std::uint64_t, const VehicleEvent& e) {
      f.events.push_back(stateEvent(t, ("vehicle: " + e.text).c_str()));
    });
    if (hover_reached && hover_start < 0) {  // (outside the walk: it holds the command lock)
      hover_start = t;
      agent.flight().setSetpoint(kHoverPoint.x(), kHoverPoint.y(), kHoverPoint.z(), kHoverYaw);
    }
    const auto& truth = world.vehicle().state();
    if (hover_start >= 0 && landing_started < 0 && o.scenario == Scenario::kPaperHover) {
      const double rel = t - hover_start;
      if (rel >= kSettle_s && rel < hover_end_rel) {
        const Eigen::Vector3d e = truth.position_world_m - kHoverPoint;
        for (int k = 0; k < 3; ++k) acc.hover[k].add(std::abs(e[k]));
        const double yaw = rollPitchYaw(truth.q_world_body.toRotationMatrix())[2];
        acc.hover[3].add(std::abs(wrapAngle(yaw - kHoverYaw)));
      }
    }
    if (truth.crashed) break;
    if (landed_at >= 0 && t > landed_at + 1.0) break;
  }
  const auto& truth = world.vehicle().state();
  f.crashed = truth.crashed;
  if (truth.crashed) f.crash_reason = truth.crash_reason;
  f.completed = landed_at >= 0 && !truth.crashed && truth.on_ground;
  f.sim_time_s = truth.time_s;
  f.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  for (int k = 0; k < 4; ++k) f.hover[k] = acc.hover[k].result();
  for (int k = 0; k < 6; ++k) f.estimate[k] = acc.estimate[k].result();
  f.pose_found_fraction = acc.frames ? static_cast<double>(acc.found) / acc.frames : 0.0;
  f.landing[0] = std::abs(truth.position_world_m.x() - kHoverPoint.x());
  f.landing[1] = std::abs(truth.position_world_m.y() - kHoverPoint.y());
  f.landing[2] =
      std::abs(wrapAngle(rollPitchYaw(truth.q_world_body.toRotationMatrix())[2] - kHoverYaw));
  mergeTiming(agent.timing(), rep);
  rep->sim_time_s += f.sim_time_s;
  rep->wall_time_s += f.wall_time_s;
  return f;
}

// paper-manual: a pilot who sees the vehicle (the simulator's truth) flies it over the
// operating range with his own position loop; the agent only estimates.
FlightReport manualFlight(const AgentConfig& c, const ScenarioOptions& o, int index,
                          ScenarioReport* rep, std::mt19937_64* rng) {
  (void)o;
  FlightReport f;
  f.index = index;
  f.seed = c.sim.seed;
  AgentConfig ec = c;
  ec.vehicle = "none";  // the agent estimates; the pilot's commands go to the simulator
  auto made = AgentRuntime::create(ec);
  if (!made) {
    f.events.push_back("runtime: " + made.error());
    return f;
  }
  AgentRuntime& rt = *made.value();
  SimWorld& world = *rt.sim();
  Agent& agent = rt.agent();
  PositionController pilot(c.control);
  FlightAccumulators acc;
  // Waypoints over the operating range (x forward of the pattern, y lateral, z height); the
  // pilot keeps the camera pointed at the pattern and swings the yaw +-15 deg about that.
  std::uniform_real_distribution<double> jitter(-0.1, 0.1);
  const std::vector<Eigen::Vector3d> waypoints = {
      {1.6, 0.0, 0.8},  {1.0, 0.3, 0.9},  {0.9, -0.4, 1.2}, {1.8, -0.9, 1.3},
      {2.6, -0.8, 0.5}, {3.3, 0.0, 0.3},  {3.2, 0.9, 1.2},  {2.2, 0.9, 0.2},
      {1.4, 0.5, 0.5},  {2.0, -0.3, 1.0}, {2.9, -0.9, 0.9}, {1.6, 0.0, 0.8}};
  const auto wall0 = std::chrono::steady_clock::now();
  const double period = 1.0 / c.camera.rate_hz;
  const double speed = 0.45;  // m/s along the path
  Eigen::Vector3d sp = world.vehicle().state().position_world_m;
  sp.z() = 0.8;
  std::size_t wp = 0;
  Eigen::Vector3d target = waypoints[0] + Eigen::Vector3d(jitter(*rng), jitter(*rng), 0);
  bool done = false;
  for (double t = 0; t < 240.0 && !done; t += period) {
    const Eigen::Vector3d d = target - sp;
    if (d.norm() < speed * period) {
      sp = target;
      if (++wp >= waypoints.size())
        done = true;
      else
        target = waypoints[wp] + Eigen::Vector3d(jitter(*rng), jitter(*rng), 0.5 * jitter(*rng));
    } else {
      sp += d.normalized() * speed * period;
    }
    const Eigen::Vector3d p = world.vehicle().state().position_world_m;
    const double to_pattern = std::atan2(-p.y(), -p.x());
    PositionSetpoint setpoint{sp, to_pattern + 0.26 * std::sin(0.4 * t)};
    const VehicleCommand cmd = pilot.update(world.vehicle().state().T_world_body(), setpoint,
                                            period, world.vehicle().state().velocity_world_m_s);
    world.setCommand(cmd);
    if (!rt.step(true)) break;
    if (t > 3.0) addEstimateError(agent.last(), world.deliveredTruth(), &acc);
    if (world.vehicle().state().crashed) break;
  }
  mergeTiming(agent.timing(), rep);
  const auto& truth = world.vehicle().state();
  f.crashed = truth.crashed;
  if (truth.crashed) f.crash_reason = truth.crash_reason;
  f.completed = done && !truth.crashed;
  f.sim_time_s = truth.time_s;
  f.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  for (int k = 0; k < 6; ++k) f.estimate[k] = acc.estimate[k].result();
  f.pose_found_fraction = acc.frames ? static_cast<double>(acc.found) / acc.frames : 0.0;
  rep->sim_time_s += f.sim_time_s;
  rep->wall_time_s += f.wall_time_s;
  return f;
}

void pool(const std::array<MeanStd, 6>& src, int n, std::array<MeanStd, 6>* dst,
          std::array<std::array<double, 3>, 6>* sums) {
  // Pools means and variances exactly from per-flight (mean, std, count).
  for (int k = 0; k < n; ++k) {
    const MeanStd& m = src[k];
    if (m.count == 0) continue;
    (*sums)[k][0] += m.count;
    (*sums)[k][1] += m.mean * m.count;
    (*sums)[k][2] += (m.count - 1) * m.stddev * m.stddev + m.count * m.mean * m.mean;
  }
  for (int k = 0; k < n; ++k) {
    const double N = (*sums)[k][0];
    if (N < 1) continue;
    const double mean = (*sums)[k][1] / N;
    const double var = N > 1 ? ((*sums)[k][2] - N * mean * mean) / (N - 1) : 0.0;
    (*dst)[k] = {mean, std::sqrt(std::max(0.0, var)), static_cast<int>(N)};
  }
}

}  // namespace

namespace {
constexpr std::pair<Scenario, const char*> kScenarioNames[] = {
    {Scenario::kPaperHover, "paper-hover"},
    {Scenario::kPaperManual, "paper-manual"},
    {Scenario::kPatternLoss, "pattern-loss"},
    {Scenario::kLinkLoss, "link-loss"}};
}  // namespace

const char* toString(Scenario scenario) {
  for (const auto& [s, n] : kScenarioNames)
    if (s == scenario) return n;
  return "?";
}

std::optional<Scenario> scenarioFromString(std::string_view name) {
  for (const auto& [s, n] : kScenarioNames)
    if (name == n) return s;
  return std::nullopt;
}

std::string scenarioNames() {
  std::string out;
  for (const auto& [s, n] : kScenarioNames) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

Result<ScenarioReport> runScenario(const AgentConfig& config, const ScenarioOptions& o) {
  using R = Result<ScenarioReport>;
  if (o.flights < 1 || o.flights > 1000) return R::failure("--flights must be in 1..1000");
  if (!(o.hover_s > 0 && o.hover_s <= 3600)) return R::failure("--hover must be in (0, 3600] s");
  const bool sim_vehicle = config.vehicle == "sim" ||
                           (config.vehicle == "mavlink" && config.sim.autopilot.type != "none" &&
                            o.scenario != Scenario::kPaperManual);
  if (config.camera.source != "sim" || !sim_vehicle)
    return R::failure(
        "scenarios need camera.source sim and vehicle sim (or vehicle mavlink with "
        "sim.autopilot.type px4 or ardupilot; not paper-manual)");
  ScenarioReport rep;
  rep.options = o;
  {
    char buf[256];
    const auto& w = config.sim.wind;
    std::snprintf(buf, sizeof buf,
                  "turbulence sigma %.2f/%.2f/%.2f m/s tau %.1f s; gusts up to %.1f m/s, %.1f-%.1f "
                  "s, rate %.2f Hz; mean wind %.2f/%.2f/%.2f m/s",
                  w.turbulence_sigma_m_s.x(), w.turbulence_sigma_m_s.y(),
                  w.turbulence_sigma_m_s.z(), w.turbulence_tau_s, w.gust_max_m_s,
                  w.gust_min_duration_s, w.gust_max_duration_s, w.gust_rate_hz,
                  w.mean_world_m_s.x(), w.mean_world_m_s.y(), w.mean_world_m_s.z());
    rep.disturbances = buf;
  }
  std::mt19937_64 rng(o.seed);
  std::array<std::array<double, 3>, 6> est_sums{}, hover_sums{};
  std::array<MeanStd, 6> hover6{};
  std::array<Accumulator, 3> landing;
  for (int i = 0; i < o.flights; ++i) {
    const AgentConfig fc = flightConfig(config, o, i, &rng);
    FlightReport f = o.scenario == Scenario::kPaperManual ? manualFlight(fc, o, i, &rep, &rng)
                                                          : autonomousFlight(fc, o, i, &rep);
    if (f.crashed) ++rep.crashes;
    if (f.completed) ++rep.completed;
    pool(f.estimate, 6, &rep.estimate, &est_sums);
    std::array<MeanStd, 6> h{};
    for (int k = 0; k < 4; ++k) h[k] = f.hover[k];
    pool(h, 4, &hover6, &hover_sums);
    if (o.scenario != Scenario::kPaperManual)
      for (int k = 0; k < 3; ++k) landing[k].add(f.landing[k]);
    rep.flights.push_back(std::move(f));
  }
  for (int k = 0; k < 4; ++k) rep.hover[k] = hover6[k];
  for (int k = 0; k < 3; ++k) rep.landing[k] = landing[k].result();
  return rep;
}

std::string formatTables(const ScenarioReport& r) {
  std::string out;
  char buf[512];
  auto line = [&](const char* fmt, auto... args) {
    std::snprintf(buf, sizeof buf, fmt, args...);
    out += buf;
  };
  line(
      "Scenario %s: %d flight(s), seed %llu; %d completed, %d crashed; %.1f s simulated in %.1f s "
      "(%.1fx real time)\nDisturbances: %s\n\n",
      toString(r.options.scenario), static_cast<int>(r.flights.size()),
      static_cast<unsigned long long>(r.options.seed), r.completed, r.crashes, r.sim_time_s,
      r.wall_time_s, r.wall_time_s > 0 ? r.sim_time_s / r.wall_time_s : 0.0,
      r.disturbances.c_str());
  if (r.options.scenario == Scenario::kPaperManual || r.estimate[0].count > 0) {
    line(
        "Table 1: Error statistics of the estimate against truth. X, Y and Z in cm, roll, pitch "
        "and yaw in degrees\n");
    line("%-16s %8s %8s %8s %8s %8s %8s\n", "", "X", "Y", "Z", "roll", "pitch", "yaw");
    line("%-16s %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f\n", "mean", 100 * r.estimate[0].mean,
         100 * r.estimate[1].mean, 100 * r.estimate[2].mean, radToDeg(r.estimate[3].mean),
         radToDeg(r.estimate[4].mean), radToDeg(r.estimate[5].mean));
    line("%-16s %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f\n", "std. deviation",
         100 * r.estimate[0].stddev, 100 * r.estimate[1].stddev, 100 * r.estimate[2].stddev,
         radToDeg(r.estimate[3].stddev), radToDeg(r.estimate[4].stddev),
         radToDeg(r.estimate[5].stddev));
    line("(paper, manual flights: mean 1.21 2.34 1.84 cm, 1.20 1.65 1.40 deg)\n\n");
  }
  if (r.options.scenario == Scenario::kPaperHover) {
    line("Table 2: Error statistics during the hovering phase. X, Y and Z in cm, yaw in degrees\n");
    line("%-16s %8s %8s %8s %8s\n", "", "X", "Y", "Z", "yaw");
    line("%-16s %8.2f %8.2f %8.2f %8.2f\n", "mean", 100 * r.hover[0].mean, 100 * r.hover[1].mean,
         100 * r.hover[2].mean, radToDeg(r.hover[3].mean));
    line("%-16s %8.2f %8.2f %8.2f %8.2f\n", "std. deviation", 100 * r.hover[0].stddev,
         100 * r.hover[1].stddev, 100 * r.hover[2].stddev, radToDeg(r.hover[3].stddev));
    line("(paper: mean 12.39 10.27 4.02 cm, 4.87 deg)\n\n");
  }
  if (r.options.scenario != Scenario::kPaperManual) {
    line("Table 3: Error statistics after landing. X and Y in cm, yaw in degrees\n");
    line("%-16s %8s %8s %8s\n", "", "X", "Y", "yaw");
    line("%-16s %8.2f %8.2f %8.2f\n", "mean", 100 * r.landing[0].mean, 100 * r.landing[1].mean,
         radToDeg(r.landing[2].mean));
    line("%-16s %8.2f %8.2f %8.2f\n", "std. deviation", 100 * r.landing[0].stddev,
         100 * r.landing[1].stddev, radToDeg(r.landing[2].stddev));
    line("(paper: mean 12.25 11.63 cm, 7.62 deg)\n\n");
  }
  line(
      "Timing per frame (us): detection median %.1f p99 %.1f; pose median %.2f p99 %.2f; control "
      "median %.2f; frame-to-command latency median %.1f p99 %.1f",
      r.detect_us.quantile(0.5), r.detect_us.quantile(0.99), r.pose_us.quantile(0.5),
      r.pose_us.quantile(0.99), r.control_us.quantile(0.5), r.latency_us.quantile(0.5),
      r.latency_us.quantile(0.99));
  if (r.jitter_us.count() > 0)
    line("; loop period jitter median %.1f p99 %.1f max %.1f", r.jitter_us.quantile(0.5),
         r.jitter_us.quantile(0.99), r.jitter_us.max());
  if (r.lateness_us.count() > 0)
    line("; tick start after its frame time p99 %.1f max %.1f (%llu ticks a frame or more late)",
         r.lateness_us.quantile(0.99), r.lateness_us.max(),
         static_cast<unsigned long long>(r.ticks_late_over_one_frame));
  line("\n\n");
  line("Per flight:\n");
  for (const auto& f : r.flights) {
    line("  #%d seed %llu: %s%s%s, %.1f s sim in %.2f s wall, pose found %.1f %%", f.index,
         static_cast<unsigned long long>(f.seed), f.completed ? "completed" : "NOT completed",
         f.crashed ? ", CRASH: " : "", f.crashed ? f.crash_reason.c_str() : "", f.sim_time_s,
         f.wall_time_s, 100 * f.pose_found_fraction);
    if (r.options.scenario == Scenario::kPaperHover)
      line(", hover |e| %.1f %.1f %.1f cm %.2f deg", 100 * f.hover[0].mean, 100 * f.hover[1].mean,
           100 * f.hover[2].mean, radToDeg(f.hover[3].mean));
    if (r.options.scenario != Scenario::kPaperManual)
      line(", landed %.1f %.1f cm %.1f deg", 100 * f.landing[0], 100 * f.landing[1],
           radToDeg(f.landing[2]));
    if (!f.failsafe.empty()) line(", failsafe %s", f.failsafe.c_str());
    line("\n");
  }
  return out;
}

std::string toJson(const ScenarioReport& r, const AgentConfig& config) {
  JsonWriter w;
  auto meanStd = [&](const char* key, const MeanStd& m, double scale) {
    w.key(key).beginObject().key("mean").value(m.mean * scale).key("std").value(m.stddev * scale);
    w.key("samples").value(m.count).endObject();
  };
  auto table1 = [&](const std::array<MeanStd, 6>& e) {
    w.beginObject();
    meanStd("x_m", e[0], 1);
    meanStd("y_m", e[1], 1);
    meanStd("z_m", e[2], 1);
    meanStd("roll_rad", e[3], 1);
    meanStd("pitch_rad", e[4], 1);
    meanStd("yaw_rad", e[5], 1);
    w.endObject();
  };
  w.beginObject();
  w.key("scenario")
      .value(toString(r.options.scenario))
      .key("seed")
      .value(static_cast<unsigned long long>(r.options.seed));
  w.key("flights_requested").value(r.options.flights).key("hover_s").value(r.options.hover_s);
  w.key("completed").value(r.completed).key("crashes").value(r.crashes);
  w.key("sim_time_s").value(r.sim_time_s).key("wall_time_s").value(r.wall_time_s);
  w.key("disturbances").beginObject();
  const auto& wind = config.sim.wind;
  w.key("turbulence_sigma_m_s")
      .numberArray(wind.turbulence_sigma_m_s.data(), wind.turbulence_sigma_m_s.data() + 3);
  w.key("turbulence_tau_s").value(wind.turbulence_tau_s);
  w.key("gust_rate_hz").value(wind.gust_rate_hz).key("gust_max_m_s").value(wind.gust_max_m_s);
  w.key("gust_duration_s")
      .beginArray()
      .value(wind.gust_min_duration_s)
      .value(wind.gust_max_duration_s)
      .endArray();
  w.key("mean_world_m_s").numberArray(wind.mean_world_m_s.data(), wind.mean_world_m_s.data() + 3);
  w.key("camera_noise").value(config.sim.render.noise);
  w.key("read_noise_dn").value(config.sim.render.read_noise_dn);
  w.key("motion_blur_samples").value(config.sim.render.motion_blur_samples);
  w.key("latency_frames").value(config.sim.latency_frames);
  w.endObject();
  w.key("timing_us").beginObject();
  auto timing = [&](const char* key, const RunningStats& st) {
    w.key(key)
        .beginObject()
        .key("median")
        .value(st.quantile(0.5))
        .key("p99")
        .value(st.quantile(0.99));
    w.key("max").value(st.max()).key("samples").value(static_cast<unsigned long long>(st.count()));
    w.endObject();
  };
  timing("detect", r.detect_us);
  timing("pose", r.pose_us);
  timing("control", r.control_us);
  timing("frame_to_command_latency", r.latency_us);
  timing("loop_period_jitter", r.jitter_us);
  timing("tick_lateness", r.lateness_us);
  w.endObject();
  w.key("ticks_late_over_one_frame")
      .value(static_cast<unsigned long long>(r.ticks_late_over_one_frame));
  w.key("table1_estimate_error");
  table1(r.estimate);
  w.key("table2_hover_error").beginObject();
  meanStd("x_m", r.hover[0], 1);
  meanStd("y_m", r.hover[1], 1);
  meanStd("z_m", r.hover[2], 1);
  meanStd("yaw_rad", r.hover[3], 1);
  w.endObject();
  w.key("table3_landing_error").beginObject();
  meanStd("x_m", r.landing[0], 1);
  meanStd("y_m", r.landing[1], 1);
  meanStd("yaw_rad", r.landing[2], 1);
  w.endObject();
  w.key("flights").beginArray();
  for (const auto& f : r.flights) {
    w.beginObject().key("index").value(f.index).key("seed").value(
        static_cast<unsigned long long>(f.seed));
    w.key("completed").value(f.completed).key("crashed").value(f.crashed);
    w.key("crash_reason").value(f.crash_reason).key("failsafe").value(f.failsafe);
    w.key("sim_time_s").value(f.sim_time_s).key("wall_time_s").value(f.wall_time_s);
    w.key("pose_found_fraction").value(f.pose_found_fraction);
    w.key("hover").beginObject();
    meanStd("x_m", f.hover[0], 1);
    meanStd("y_m", f.hover[1], 1);
    meanStd("z_m", f.hover[2], 1);
    meanStd("yaw_rad", f.hover[3], 1);
    w.endObject();
    w.key("landing").beginObject().key("x_m").value(f.landing[0]).key("y_m").value(f.landing[1]);
    w.key("yaw_rad").value(f.landing[2]).endObject();
    w.key("estimate");
    table1(f.estimate);
    w.key("events").beginArray();
    for (const auto& e : f.events) w.value(e);
    w.endArray().endObject();
  }
  w.endArray();
  w.endObject();
  return w.str();
}

}  // namespace pingpose::agent

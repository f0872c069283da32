// The paper's statistics tables for one session:
//  Table 1: |estimate - sim truth| over every state with a valid pose and truth (all phases;
//           the paper used manual flights), x, y, z (cm), roll, pitch, yaw (deg).
//  Table 2: |pose - setpoint| over the hovering phase(s): x, y, z (cm), yaw (deg); the pose is
//           the sim truth when every hovering sample has it, else the estimate (said in the
//           table caption).
//  Table 3: |pose - setpoint| while landed after a landing: x, y (cm), yaw (deg), same source
//           rule.
// mean and sample standard deviation (n - 1, common/mean_std.hpp, as the scenario report and
// the ground station) of the absolute errors; angle errors wrapped to (-pi, pi] first.
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <vector>

#include "pingpose/common/mean_std.hpp"
#include "pingpose/session/export.hpp"

namespace pingpose::session {

namespace pp = pingpose::protocol;

namespace {

double wrap(double a) {
  a = std::remainder(a, 2 * M_PI);
  return a <= -M_PI ? a + 2 * M_PI : a;
}

// |error| samples of one table column; n/a below one sample (mean) or two (deviation).
struct Column {
  MeanStdAccumulator acc;
  void add(double x) { acc.add(std::abs(x)); }
  double mean() const { return acc.count() > 0 ? acc.result().mean : NAN; }
  double stddev() const { return acc.count() > 1 ? acc.result().stddev : NAN; }
};

std::string fmt(double v) {
  if (!std::isfinite(v)) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

std::string table(const std::vector<std::string>& names, const std::vector<Column>& cols) {
  std::string s = "| |";
  for (const auto& n : names) {
    s += ' ';
    s += n;
    s += " |";
  }
  s += "\n|---|";
  for (std::size_t i = 0; i < names.size(); ++i) s += "---:|";
  s += "\n| mean |";
  for (const auto& c : cols) {
    s += ' ';
    s += fmt(c.mean());
    s += " |";
  }
  s += "\n| std. deviation |";
  for (const auto& c : cols) {
    s += ' ';
    s += fmt(c.stddev());
    s += " |";
  }
  return s + "\n";
}

struct Sample {
  std::uint64_t t_us;
  pp::StateMessage s;
};

}  // namespace

std::string makeReport(const SessionReader& session, const std::string& title) {
  std::vector<Sample> states;
  for (std::size_t i : session.itemsOf(ItemKind::kState))
    if (auto it = session.item(i))
      states.push_back({it->time_us, std::get<pp::StateMessage>(it->value)});

  std::string out = "# Session report" + (title.empty() ? std::string() : ": " + title) + "\n\n";
  {
    char created[64] = "unknown";
    const std::time_t secs = static_cast<std::time_t>(session.header().created_unix_us / 1000000);
    std::tm tm{};
    if (gmtime_r(&secs, &tm)) std::strftime(created, sizeof created, "%Y-%m-%d %H:%M:%S UTC", &tm);
    out += "- recorded by: " + session.header().writer_name + " " +
           session.header().writer_version + "\n";
    out += std::string("- started: ") + created + "\n";
    out += "- duration: " + fmt(static_cast<double>(session.endUs() - session.startUs()) * 1e-6) +
           " s\n";
    out += "- states: " + std::to_string(states.size()) +
           ", events: " + std::to_string(session.countOf(ItemKind::kEvent)) +
           ", thumbnails: " + std::to_string(session.countOf(ItemKind::kThumbnail)) + "\n";
    if (!session.clean()) {
      out += "- file damage: " + std::to_string(session.issues().size()) + " issue(s):";
      for (const auto& is : session.issues()) out += " " + is.message + ";";
      out += "\n";
    }
  }

  // Phases: runs of equal flight state.
  out +=
      "\n## Phases\n\n| phase | from (s) | to (s) | duration (s) | states "
      "|\n|---|---:|---:|---:|---:|\n";
  for (std::size_t a = 0; a < states.size();) {
    std::size_t b = a;
    while (b + 1 < states.size() && states[b + 1].s.flight_state == states[a].s.flight_state) ++b;
    const double t0 = static_cast<double>(states[a].t_us) * 1e-6,
                 t1 = static_cast<double>(states[b].t_us) * 1e-6;
    out += std::string("| ") + pp::toString(states[a].s.flight_state) + " | " + fmt(t0) + " | " +
           fmt(t1) + " | " + fmt(t1 - t0) + " | " + std::to_string(b - a + 1) + " |\n";
    a = b + 1;
  }

  constexpr double kCm = 100.0, kDeg = 180.0 / M_PI;
  // Table 1.
  {
    std::vector<Column> c(6);
    for (const auto& x : states) {
      const auto& s = x.s;
      if (!s.pose_valid || !s.truth) continue;
      for (int i = 0; i < 3; ++i) c[i].add((s.position_m[i] - s.truth->position_m[i]) * kCm);
      for (int i = 0; i < 3; ++i) c[3 + i].add(wrap(s.rpy_rad[i] - s.truth->rpy_rad[i]) * kDeg);
    }
    out += "\n## Table 1: estimate error against sim truth\n\n";
    if (c[0].acc.count() == 0) {
      out += "Not available: the session has no sim truth (recorded on hardware).\n";
    } else {
      out += "All " + std::to_string(c[0].acc.count()) +
             " states with a valid estimate and truth, all phases. X, Y and Z in cm, roll, pitch "
             "and yaw in degrees.\n\n";
      out += table({"X", "Y", "Z", "roll", "pitch", "yaw"}, c);
    }
  }

  // Pose source per phase: truth only if every sample of the phase has it.
  auto phaseTable = [&](const std::vector<const Sample*>& phase, bool with_z) {
    bool truth = !phase.empty();
    for (const auto* x : phase) truth = truth && x->s.truth.has_value();
    std::vector<Column> c(with_z ? 4 : 3);
    for (const auto* x : phase) {
      const auto& s = x->s;
      if (!truth && !s.pose_valid) continue;
      const auto& p = truth ? s.truth->position_m : s.position_m;
      const double yaw = truth ? s.truth->rpy_rad[2] : s.rpy_rad[2];
      c[0].add((p[0] - s.setpoint_position_m[0]) * kCm);
      c[1].add((p[1] - s.setpoint_position_m[1]) * kCm);
      if (with_z) c[2].add((p[2] - s.setpoint_position_m[2]) * kCm);
      c.back().add(wrap(yaw - s.setpoint_yaw_rad) * kDeg);
    }
    std::string s = std::string("Pose source: ") +
                    (truth ? "sim truth" : "the estimate (no sim truth)") + "; " +
                    std::to_string(c[0].acc.count()) + " states.\n\n";
    return s + (with_z ? table({"X", "Y", "Z", "yaw"}, c) : table({"X", "Y", "yaw"}, c));
  };

  {
    std::vector<const Sample*> hover;
    for (const auto& x : states)
      if (x.s.flight_state == pp::FlightState::kHovering) hover.push_back(&x);
    out += "\n## Table 2: error against the setpoint while hovering\n\n";
    if (hover.empty())
      out += "Not available: the session has no hovering phase.\n";
    else
      out += "X, Y and Z in cm, yaw in degrees. " + phaseTable(hover, true);
  }
  {
    std::vector<const Sample*> landed;
    bool after_landing = false;
    int landings = 0;
    // Landing phases (as in the phase table) and what followed each one that did not end
    // landed, so that "not available" never contradicts the phase table.
    int landing_phases = 0;
    std::string unfinished;
    for (std::size_t i = 0; i < states.size(); ++i) {
      const auto& x = states[i];
      const auto f = x.s.flight_state;
      if (f == pp::FlightState::kLanding) {
        after_landing = true;
        const bool starts = i == 0 || states[i - 1].s.flight_state != pp::FlightState::kLanding;
        if (starts) ++landing_phases;
        const bool ends =
            i + 1 == states.size() || states[i + 1].s.flight_state != pp::FlightState::kLanding;
        if (ends &&
            (i + 1 == states.size() || states[i + 1].s.flight_state != pp::FlightState::kLanded))
          unfinished += std::string(unfinished.empty() ? "" : "; ") + "at " +
                        fmt(static_cast<double>(x.t_us) * 1e-6) + " s " +
                        (i + 1 == states.size() ? std::string("the recording ends during it")
                                                : std::string("it ended ") +
                                                      pp::toString(states[i + 1].s.flight_state));
      }
      if (f == pp::FlightState::kLanded && after_landing) {
        if (landed.empty() || landed.back()->s.flight_state != pp::FlightState::kLanded ||
            &x != landed.back() + 1)
          ++landings;
        landed.push_back(&x);
      } else if (f != pp::FlightState::kLanding) {
        after_landing = false;
      }
    }
    out += "\n## Table 3: error against the setpoint after landing\n\n";
    if (landed.empty() && landing_phases == 0)
      out += "Not available: the session has no landing.\n";
    else if (landed.empty())
      out += "Not available: " + std::to_string(landing_phases) +
             " landing phase(s), none ended landed (" + unfinished + ").\n";
    else
      out += "X and Y in cm, yaw in degrees; " + std::to_string(landings) + " landing(s)" +
             (unfinished.empty()
                  ? std::string()
                  : " and " + std::to_string(landing_phases - landings) +
                        " landing phase(s) that did not end landed (" + unfinished + ")") +
             ". " + phaseTable(landed, false);
  }
  return out;
}

Result<ExportStats> exportReport(const SessionReader& session, const std::string& path,
                                 const ExportControl& control) {
  if (auto refused = refuseExisting(path, control.overwrite))
    return Result<ExportStats>::failure(*refused);
  if (control.on_progress) control.on_progress(0.0);
  const std::string text = makeReport(session);
  std::ofstream f(path, std::ios::binary);
  f << text;
  f.close();
  if (!f) return Result<ExportStats>::failure("cannot write " + path);
  if (control.on_progress) control.on_progress(1.0);
  ExportStats s;
  s.counts["states"] = session.countOf(ItemKind::kState);
  s.bytes = text.size();
  return s;
}

}  // namespace pingpose::session

#include "pingpose/agent/onboard_log.hpp"

#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pingpose/session/format.hpp"

namespace pingpose::agent {

namespace {
std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

std::string defaultLogPath() {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
  return (std::filesystem::path(session::defaultOnboardLogFolder()) /
          (std::string("agent-") + stamp + ".ppsession"))
      .string();
}

Result<std::unique_ptr<OnboardLog>> OnboardLog::create(const std::string& path,
                                                       const AgentConfig& config) {
  using R = Result<std::unique_ptr<OnboardLog>>;
  std::error_code ec;
  const auto dir = std::filesystem::path(path).parent_path();
  if (!dir.empty()) std::filesystem::create_directories(dir, ec);
  session::SessionWriterConfig wc;
  wc.writer_name = "pingpose-agent";
  auto w = session::SessionWriter::create(path, wc);
  if (!w) {
    std::string msg = "log ";
    msg.append(path).append(": ").append(w.error());
    return R::failure(msg);
  }
  session::Metadata meta;
  meta["writer"] = "pingpose-agent (onboard log)";
  meta["agent_version"] = "0.1.0";
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &tm);
  meta["date_utc"] = stamp;
  meta["config"] = dumpAgentConfig(config);
  meta["camera_file"] = config.camera.calibration_file.empty() ? std::string("(default rig)")
                                                               : config.camera.calibration_file;
  if (!config.camera.calibration_file.empty())
    meta["camera"] = readFile(config.camera.calibration_file);
  const std::string pattern_file =
      config.pattern_file.empty() ? defaultPatternPath() : config.pattern_file;
  meta["pattern_file"] = pattern_file;
  meta["pattern"] = readFile(pattern_file);
  meta["simulated"] = config.camera.source == "sim" ? "true" : "false";
  w.value()->writeMetadata(w.value()->nowUs(), meta);
  return R(std::unique_ptr<OnboardLog>(new OnboardLog(std::move(w.value()))));
}

void OnboardLog::write(const TelemetryOutput& t) {
  const std::uint64_t now = writer_->nowUs();
  writer_->writeMessage(now, t.state);
  if (t.heartbeat) writer_->writeMessage(now, *t.heartbeat);
  if (t.autopilot) writer_->writeMessage(now, *t.autopilot);
  if (t.thumbnail) writer_->writeThumbnail(now, *t.thumbnail);
  for (const auto& e : t.events) writer_->writeMessage(now, e);
}

void OnboardLog::writeLinkStats(const protocol::LinkStats& stats) {
  writer_->writeMessage(writer_->nowUs(), stats);
}

void OnboardLog::writeCommand(const protocol::Command& command) {
  writer_->writeCommand(writer_->nowUs(), command);
}

}  // namespace pingpose::agent

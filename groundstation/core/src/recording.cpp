#include "pingpose/gs/recording.hpp"

#include <unistd.h>

#include <ctime>

namespace pingpose::gs {

session::SourceAddress toSourceAddress(const protocol::Endpoint& endpoint) {
  session::SourceAddress a;
  a.port = endpoint.port();
  const auto address = endpoint.address();
  if (address.is_v4()) {
    a.family = 4;
    const auto b = address.to_v4().to_bytes();
    for (std::size_t i = 0; i < b.size(); ++i) a.ip[i] = b[i];
  } else {
    a.family = 6;
    const auto b = address.to_v6().to_bytes();
    for (std::size_t i = 0; i < b.size(); ++i) a.ip[i] = b[i];
  }
  return a;
}

namespace {
std::string utcText(std::chrono::system_clock::time_point utc, const char* format) {
  const std::time_t t = std::chrono::system_clock::to_time_t(utc);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  const std::size_t n = std::strftime(buf, sizeof buf, format, &tm);
  return std::string(buf, n);
}
}  // namespace

std::string defaultSessionFileName(std::chrono::system_clock::time_point utc) {
  return "gs-" + utcText(utc, "%Y%m%dT%H%M%SZ") + ".ppsession";
}

session::Metadata groundStationMetadata(const std::string& agent_address,
                                        std::chrono::system_clock::time_point utc) {
  session::Metadata m;
  m["role"] = "ground_station";
  m["started_utc"] = utcText(utc, "%Y-%m-%dT%H:%M:%SZ");
  m["agent_address"] = agent_address;
  m["gs_version"] = kGroundStationVersion;
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) == 0) m["host"] = host;
  return m;
}

Result<std::shared_ptr<session::SessionWriter>> startRecording(const std::string& path,
                                                               const session::Metadata& metadata) {
  session::SessionWriterConfig config;
  config.writer_name = "pingpose-gs";
  config.writer_version = kGroundStationVersion;
  auto writer = session::SessionWriter::create(path, config);
  if (!writer) return Result<std::shared_ptr<session::SessionWriter>>::failure(writer.error());
  std::shared_ptr<session::SessionWriter> shared = std::move(writer).value();
  if (!shared->writeMetadata(shared->nowUs(), metadata))
    return Result<std::shared_ptr<session::SessionWriter>>::failure(
        "cannot write the metadata of " + path + ": " + shared->lastError().value_or("?"));
  return shared;
}

}  // namespace pingpose::gs

#pragma once
// Session recording for the ground station (docs/groundstation.md, "Recording"): helpers that
// turn what the link sees into session records (docs/session-format.md). The writer itself is
// session::SessionWriter (thread-safe); LinkClient::setRecorder hands it to the link thread.
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "pingpose/common/result.hpp"
#include "pingpose/protocol/link.hpp"
#include "pingpose/session/records.hpp"
#include "pingpose/session/writer.hpp"

namespace pingpose::gs {

inline constexpr const char* kGroundStationVersion = "0.1.0";

// The socket's endpoint as a session source address (IPv4 or IPv6).
session::SourceAddress toSourceAddress(const protocol::Endpoint& endpoint);

// "gs-YYYYMMDDTHHMMSSZ.ppsession" for the UTC time given.
std::string defaultSessionFileName(std::chrono::system_clock::time_point utc);

// Metadata a ground-station recording starts with: role, started_utc, host, agent_address,
// gs_version (writer_version of the file header is the same).
session::Metadata groundStationMetadata(const std::string& agent_address,
                                        std::chrono::system_clock::time_point utc);

// Creates the session file at path (never replacing an existing one) and writes the
// metadata record; the writer is shared between the GUI thread and the link thread.
Result<std::shared_ptr<session::SessionWriter>> startRecording(const std::string& path,
                                                               const session::Metadata& metadata);

}  // namespace pingpose::gs

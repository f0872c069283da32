#pragma once
// A synthetic flight session (idle, arm, take-off, hover, land, landed) with seeded noise:
// test data for the session tests, the export measurements and GUI development. It is not
// a simulation: poses are the setpoint plus noise, the truth a second noise draw.
#include <cstdint>
#include <string>

#include "pingpose/common/result.hpp"
#include "pingpose/session/writer.hpp"

namespace pingpose::session {

struct SyntheticSessionConfig {
  double duration_s = 60;
  double state_rate_hz = 60;
  double thumbnail_rate_hz = 10;
  std::size_t thumbnail_bytes = 4000;  // pseudo-JPEG bytes (starts FF D8, ends FF D9)
  bool with_truth = true;
  // true: states, events, acks and thumbnail fragments as signed datagrams (writeDatagram),
  // as a ground station with a raw datagram hook records them; false: decoded messages
  // (writeMessage, writeThumbnail), as the onboard log does.
  bool as_datagrams = true;
  // true: a vehicle with an autopilot (a simulated PX4 over MAVLink): its status at 1 Hz and
  // at each change, and its events ("vehicle: ...").
  bool with_autopilot = false;
  std::uint64_t seed = 1;
  std::optional<std::string> validate() const;
};

// What was written, for tests to compare against.
struct SyntheticSessionCounts {
  std::uint64_t states = 0, events = 0, heartbeats = 0, thumbnails = 0, commands = 0, acks = 0,
                timeouts = 0, gains = 0, notes = 0, metadata = 0, config = 0, autopilot = 0;
};

// Writes the session through writer with record times 0 .. duration (it does not sleep).
Result<SyntheticSessionCounts> writeSyntheticSession(SessionWriter& writer,
                                                     const SyntheticSessionConfig& config);

}  // namespace pingpose::session

// The recorder process of the kill -9 test: writes a session like the agent's onboard log
// (states, thumbnails, events as decoded messages, default flush policy) as fast as it can,
// with synthetic record times of a 60 Hz camera (state i at i * 16667 us), and reports each
// state on stdout ("i\n") after writeMessage returned. Usage: session_crash_writer FILE
#include <unistd.h>

#include <cstdio>
#include <string>

#include "pingpose/session/writer.hpp"

namespace ps = pingpose::session;
namespace pp = pingpose::protocol;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: session_crash_writer FILE\n");
    return 2;
  }
  ps::SessionWriterConfig config;
  config.writer_name = "session_crash_writer";
  auto w = ps::SessionWriter::create(argv[1], config);
  if (!w) {
    std::fprintf(stderr, "%s\n", w.error().c_str());
    return 1;
  }
  auto& writer = *w.value();
  writer.writeMetadata(0, {{"role", "onboard"}});
  pp::Thumbnail thumbnail{0, 160, 120, std::vector<std::uint8_t>(2500, 0x5A)};
  for (std::uint64_t i = 0; i < 2'000'000; ++i) {
    const std::uint64_t t_us = i * 16667;
    pp::StateMessage s;
    s.time_us = i;  // the index, so the test can check for holes
    s.flight_state = pp::FlightState::kHovering;
    s.pose_valid = true;
    s.position_m = {1.6, 0.0, 0.8};
    if (!writer.writeMessage(t_us, s)) return 1;
    if (i % 6 == 0) {
      thumbnail.time_us = i;
      writer.writeThumbnail(t_us + 100, thumbnail);
    }
    if (i % 60 == 0) writer.writeMessage(t_us + 200, pp::Event{i, pp::Severity::kInfo, "tick"});
    char line[32];
    const int n = std::snprintf(line, sizeof line, "%llu\n", static_cast<unsigned long long>(i));
    if (::write(1, line, static_cast<std::size_t>(n)) != n) return 1;
  }
  return 0;
}

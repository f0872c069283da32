#include "pingpose/gs/link_health.hpp"

#include <sstream>

#include "pingpose/protocol/codec.hpp"

namespace pingpose::gs {

std::string describeDrops(const protocol::LinkStats& stats) {
  std::ostringstream os;
  os << "dropped: ";
  bool any = false;
  for (std::size_t i = 0; i < stats.dropped.size(); ++i) {
    if (stats.dropped[i] == 0) continue;
    const int code = static_cast<int>(i) + 1;  // index 0 is reason code 1
    if (any) os << ", ";
    any = true;
    if (code < protocol::kDropReasonCount)
      os << protocol::toString(static_cast<protocol::DropReason>(code));
    else
      os << "reason " << code;
    os << ' ' << stats.dropped[i];
  }
  if (!any) os << "none";
  return os.str();
}

std::string describeAgentCounters(const protocol::LinkStats& stats) {
  std::ostringstream os;
  const int stations = stats.ground_stations;
  os << "agent link: received " << stats.received << ", accepted " << stats.accepted
     << ", duplicate commands " << stats.duplicate_commands << ", " << stations
     << (stations == 1 ? " ground station" : " ground stations");
  return os.str();
}

bool resetAllowed(std::optional<protocol::FlightState> state) {
  return state && acceptsReset(*state);
}

}  // namespace pingpose::gs

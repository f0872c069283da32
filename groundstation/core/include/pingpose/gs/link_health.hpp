#pragma once
// Texts and rules the window shows about the link and the agent's state, kept Qt-free so the
// core tests check them: the agent's drop counters by reason, and which flight states are
// latched (emergency_stopped, crashed: nothing but reset leaves them).
#include <optional>
#include <string>

#include "pingpose/protocol/messages.hpp"

namespace pingpose::gs {

// The agent's dropped datagrams by reason (DropReason names, codec.hpp), only the non-zero
// ones, in code order: "dropped: bad_tag 12, replayed 1"; "dropped: none" when all are zero.
std::string describeDrops(const protocol::LinkStats& stats);
// One line of the agent's totals, e.g. "agent link: received 120, accepted 107, duplicate
// commands 0, 2 ground stations".
std::string describeAgentCounters(const protocol::LinkStats& stats);

// The agent's rules (common/flight_state.hpp): isLatched, acceptsReset.
using pingpose::isLatched;
// A known state the agent accepts reset in.
bool resetAllowed(std::optional<protocol::FlightState> state);

}  // namespace pingpose::gs

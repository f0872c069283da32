#pragma once
// The exports' encodings of the messages with a field list (pingpose/protocol/messages.hpp,
// "Field lists"): StateMessage, Heartbeat, Event, LinkStats, Ack and AutopilotStatus. exportCsv
// and exportMcap
// write these; they are public so that tests can check that every listed field appears
// in every output.
#include <cstdint>
#include <string>

#include "pingpose/protocol/codec.hpp"
#include "pingpose/protocol/messages.hpp"

namespace pingpose::session {

// A CSV file's header row (no line break): t_s, then the message's listed fields; and one row
// appended to row (no line break), t_us being the record's session time. Defined for
// StateMessage, Heartbeat, Event, LinkStats, Ack (acks.csv appends since_command_s) and
// AutopilotStatus.
template <class M>
std::string csvHeader();
template <class M>
void appendCsvRow(std::string& row, std::uint64_t t_us, const M& message);

// An MCAP channel's JSON Schema (description may be null) and one message appended to out;
// ns is the log time in nanoseconds since the Unix epoch. Defined for StateMessage,
// Heartbeat, LinkStats and AutopilotStatus (events go out as foxglove.Log, acks share their
// channel with command timeouts).
template <class M>
std::string jsonSchema(const char* title, const char* description);
template <class M>
void appendJson(std::string& out, std::uint64_t ns, const M& message);

}  // namespace pingpose::session

#pragma once
// The exports' encodings of a state message, generated from its field list
// (pingpose/protocol/messages.hpp, "Field lists"). exportCsv and exportMcap write these; they
// are public so that tests can check that every listed field appears in every output.
#include <cstdint>
#include <string>

#include "pingpose/protocol/messages.hpp"

namespace pingpose::session {

// state.csv: the header row (no line break) and one row appended to row (no line break);
// t_us is the record's session time.
std::string stateCsvHeader();
void appendStateCsvRow(std::string& row, std::uint64_t t_us, const protocol::StateMessage& state);

// The MCAP channel /pingpose/state: its JSON Schema and one message appended to out; ns is
// the log time in nanoseconds since the Unix epoch.
std::string stateJsonSchema();
void appendStateJson(std::string& out, std::uint64_t ns, const protocol::StateMessage& state);

}  // namespace pingpose::session

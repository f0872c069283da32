#pragma once
// JSON rendering of telemetry for pingpose-ctl and scripts (keys listed in PROTOCOL.md,
// "JSON output"). SI units; flight state as its lower-case name.
#include <string>

#include "pingpose/protocol/messages.hpp"

namespace pingpose::protocol {

std::string stateToJson(const StateMessage& state);
std::string ackToJson(const Ack& ack);

}  // namespace pingpose::protocol

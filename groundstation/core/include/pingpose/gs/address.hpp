#pragma once
// The agent address as typed in the ground station: the common HOST:PORT rules
// (pingpose/common/host_port.hpp), with surrounding blanks ignored and a default port.
#include <cstdint>
#include <optional>
#include <string>

#include "pingpose/common/host_port.hpp"

namespace pingpose::gs {

using pingpose::formatHostPort;
using pingpose::HostPort;

// "host:port", "[v6]:port" (brackets stripped) or "host" alone (default_port), after
// trimming blanks at both ends. Empty on a missing host, a port not in [1, 65535], or
// anything parseHostPort() refuses.
std::optional<HostPort> parseHostPort(const std::string& text, std::uint16_t default_port);

}  // namespace pingpose::gs
